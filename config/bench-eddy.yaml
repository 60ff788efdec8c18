# Path-planning benchmark (issue 24): an eddy faster to go around than through. A 200 km transit
# at 0.3 m/s straight through the middle of a 0.5 m/s counterclockwise eddy (Rankine vortex, core
# 25 km in radius): on the straight line the eddy's current crosses the route at up to 0.5 m/s, north
# on the near side and south on the far side, so the naive pilot is swept round it; the optimum
# goes round the eddy's south side, where its current runs east with the glider.
#
#   genios route --config config/bench-eddy.yaml --json
#   genios route --config config/bench-eddy.yaml --planner naive --json
#   genios simulate --config config/bench-eddy.yaml --hours 250
#
# Every key: config/README.md (`genios config keys`). Paths are relative to this file.

state_dir: ../state/bench-eddy
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: bench-eddy
    dockserver: {path: ../state/bench-eddy/dockserver}
    mission:
      type: virtual_mooring
      target: [32.0, -63.9396]     # 100 km east of the eddy's centre
      radius_m: 500
      planner: astar
      astar: {cells: 100, refine: 1, neighbourhood: 3, objective: time, horizon_days: 14}   # then headings optimised
    mode: autonomous
    glider:
      speed_mps: 0.3
      surfacing_interval_h: 4
      surface_time_min: 12
      waypoint_radius_m: 100
      current_correction: false
    flow: &eddy
      type: rankine_vortex
      center: [32.0, -65.0]
      core_radius_m: 25000
      max_speed_mps: 0.5
      rotation: counterclockwise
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
    - name: bench-eddy
      start: [32.0, -66.0604]      # 100 km west of the eddy's centre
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
          - [32.0, -63.9396]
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
      flow: *eddy
