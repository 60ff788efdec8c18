# Path-planning benchmark (issue 13): the same 360 km transit at 0.3 m/s as bench-jet-crossing.yaml,
# across a steady 0.75 m/s Gaussian jet (40 km wide, no tide): a cross-current 2.5 x the glider's
# speed. Inside it the glider can hold a line only within asin(0.3/0.75) = 23.6 deg of straight
# downstream, so 16-heading A* has no edge across it; the planner uses 32 headings.
#
#   genios route --config config/bench-strong-jet.yaml --json
#   genios simulate --config config/bench-strong-jet.yaml --hours 400
#
# Every key: config/README.md (`genios config keys`). Paths are relative to this file.

state_dir: ../state/bench-strong-jet
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: bench-strong
    dockserver: {path: ../state/bench-strong-jet/dockserver}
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
    flow: &strong_jet
      type: jet
      center: [32.0, -65.0]
      toward_deg: 0
      peak_mps: 0.75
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
    - name: bench-strong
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
      flow: *strong_jet
