# A starting point for a real deployment. Copy it, fill in the glider, the target
# and the dockserver, check it (`genios config check`, then `genios dockserver check`),
# and start in manual mode: the engine proposes, the pilot approves
# (`genios plan approve`). Every key: config/README.md.
state_dir: /var/lib/genios
poll_interval_s: 10
horizon_h: 24
gliders:
  - name: usf-sam
    dockserver:
      # The glider folders on the dockserver. Without `ssh:` this is a folder on this
      # machine (GENIoS runs on the dockserver itself); with it, a path on the dockserver.
      path: /var/opt/sfmc-dockserver/stations/default/gliders
      ssh:                                   # README: "The dockserver over SSH"
        host: dockserver.example.org
        port: 22
        user: genios                         # may write <path>/usf-sam/to-glider and create .genios-staging
        key_file: /etc/genios/genios_ed25519 # no passphrase, no agent: this key only
        known_hosts: /etc/genios/known_hosts # the pinned host key; an unknown or changed key is refused
        timeout_s: 15                        # the longest any dockserver call may take
        reconnect_max_s: 10                  # backoff cap after failures (<= poll_interval_s)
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
