# Path-planning benchmark (issue 13): a 360 km transit at 0.3 m/s across a 500 km box,
# through a rotary M2 tide (0.2 / 0.15 m/s) and a 0.2 m/s Gaussian jet 40 km wide (e-folding
# 20 km either side of its axis) flowing north across the route, halfway along it.
# The engine plans a time-optimal route through the whole forecast (planner: astar) at each
# surfacing and tracks it; the simulated glider flies in the same flow the planner sees.
#
#   genios route --config config/bench-jet-crossing.yaml --json
#   genios simulate --config config/bench-jet-crossing.yaml --hours 400
#   genios route --config config/bench-jet-crossing.yaml --planner track --json
#
# Every key: config/README.md (`genios config keys`). Paths are relative to this file.

state_dir: ../state/bench-jet-crossing
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: bench-jet
    dockserver: {path: ../state/bench-jet-crossing/dockserver}
    mission:
      type: virtual_mooring
      target: [32.0, -63.0914]     # 180 km east of the jet's axis
      radius_m: 500
      planner: astar
      astar: {cells: 100, refine: 1, neighbourhood: 3, objective: time, horizon_days: 20}   # then headings optimised
    mode: autonomous
    glider:
      speed_mps: 0.3
      surfacing_interval_h: 4
      surface_time_min: 12
      waypoint_radius_m: 100
      current_correction: false
    flow: &jet_crossing
      type: sum
      fields:
        - type: tide
          major_mps: 0.2
          minor_mps: 0.15
          major_axis_deg: 0
          epoch: 2024-06-01T00:00:00Z
        - type: jet
          center: [32.0, -65.0]
          toward_deg: 0
          peak_mps: 0.2
          width_m: 20000
          profile: gaussian
    safety:
      max_first_waypoint_km: 30
      max_leg_km: 30
      max_fix_age_h: 6
      operating_area: [[29.7517, -67.6506], [34.2483, -67.6506], [34.2483, -62.3494], [29.7517, -62.3494]]

simulation:
  seed: 13
  start_time: 2024-06-01T00:00:00Z
  speedup: 240
  gliders:
    - name: bench-jet
      start: [32.0, -66.9086]      # 180 km west of the jet's axis
      mission_name: transit.mi
      dive:
        vertical_speed_mps: 0.15
        pitch_deg: 24.0
        angle_of_attack_deg: 2.56505   # through-water speed 0.15 / tan(26.565) = 0.300 m/s
        min_depth_m: 3
        max_depth_m: 100
      surfacing:
        every_min: 240
        surface_time_min: 12
        gps_fix_delay_s: 30
        call_delay_s: 40
        printout_cycle_s: 60
        pickup_before_dive_s: 180
        resume_before_dive_s: 60
        start_with_surfacing: true
      gps_noise_m: 5
      current_correction: 0
      goto:
        waypoints:
          - [32.0, -63.0914]
        num_legs_to_run: -1
        initial_wpt: 0
        list_when_wpt_dist_m: 100
      battery:
        voltage_v: 15.0
        coulomb_amphr_total: 0.0
        relative_charge_pct: 100
        capacity_amphr: 780
        dive_current_a: 0.1
        surface_current_a: 0.6
        vacuum_inhg: 8.0
      flow: *jet_crossing
