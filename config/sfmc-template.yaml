# A starting point for a deployment whose dockserver is reached only through SFMC's web API
# (SFMC 8.x/9.x, often hosted by Teledyne: no SSH). Copy it, fill in the glider, the target and
# the API client (ask SFMC's administrator for a client id and secret), check it
# (`genios config check`, then `genios dockserver check`), and start in manual mode.
# Every key: config/README.md; README: "The dockserver behind SFMC's web API".
state_dir: /var/lib/genios
poll_interval_s: 10
horizon_h: 24
gliders:
  - name: usf-sam
    dockserver:
      sfmc:
        url: https://sfmc.example.org/sfmc/api   # the API's base address (https; http only to this machine)
        client_id_env: SFMC_CLIENT_ID            # where the client id is (or client_id_file: a path)
        secret_file: /etc/genios/sfmc.secret     # where the secret is, alone on one line, mode 600 (or secret_env)
        # ca_file: /etc/genios/sfmc-ca.pem       # only when the certificate is not signed by a CA the system knows
        timeout_s: 15                            # the longest one API operation may take
    mission:
      type: virtual_mooring
      target: [31.3000, -80.1333]
      radius_m: 500
      planner: track              # naive | track | astar (config/README.md)
    flow: {type: uniform, u: 0.0, v: 0.0}   # replace with the forecast current
    mode: manual
    glider:
      speed_mps: 0.3
      surfacing_interval_h: 4
      surface_time_min: 12
      waypoint_radius_m: 100
      current_correction: false
    safety:
      max_first_waypoint_km: 30
      max_leg_km: 30
      operating_area: [[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]
