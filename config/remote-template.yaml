# A starting point for a real deployment. Copy it, fill in the glider, the target
# and the dockserver folder, and start in manual mode: the engine proposes, the
# pilot approves (`genios plan approve`). Every key: config/README.md.
state_dir: /var/lib/genios
poll_interval_s: 10
horizon_h: 24
gliders:
  - name: usf-sam
    dockserver:
      path: /var/opt/sfmc-dockserver/stations/default/gliders
    mission:
      type: virtual_mooring
      target: [31.3000, -80.1333]
      radius_m: 500
    flow: {type: uniform, u: 0.0, v: 0.0}   # replace with the forecast current
    mode: manual
    controller: genios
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
