# Path-planning benchmark (issue 24): a transit where waiting for the tide pays. A 10 km crossing at
# 0.3 m/s of a tidal channel 6 km wide (Gaussian, width 3 km) that floods north at up to 1.5 m/s,
# five times the glider's speed, and ebbs south at most 0.3 m/s (a 0.6 m/s residual plus a 0.9 m/s
# M2 stream), with slack water either side. The glider sets off as the flood rises: crossing at once,
# the flood carries it kilometres north of its target. The time optimum loiters in the slack water
# west of the channel for the first 3 h (0.9 km made good toward the target, edging 1.9 km south,
# up-stream of it), enters as the flood eases and crosses on the turn of the tide.
#
#   genios route --config config/bench-tidal-gate.yaml --json
#   genios route --config config/bench-tidal-gate.yaml --planner naive --json
#   genios simulate --config config/bench-tidal-gate.yaml --hours 16 --json
#
# Every key: config/README.md (`genios config keys`). Paths are relative to this file.

state_dir: ../state/bench-tidal-gate
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: bench-tide
    dockserver: {path: ../state/bench-tidal-gate/dockserver}
    mission:
      type: virtual_mooring
      target: [32.0, -64.9470]     # 5 km east of the channel's axis
      radius_m: 500
      planner: astar
      astar: {cells: 200, refine: 1, neighbourhood: 4, objective: time, horizon_days: 2}   # then headings optimised
    mode: autonomous
    glider:
      speed_mps: 0.3
      surfacing_interval_h: 4
      surface_time_min: 12
      waypoint_radius_m: 100
      current_correction: false
    flow: &tidal_gate
      type: sum
      fields:
        - type: jet                # the channel's residual: 0.6 m/s north on its axis
          center: [32.0, -65.0]
          toward_deg: 0
          peak_mps: 0.6
          width_m: 3000
          profile: gaussian
        - type: tidal_stream       # its tide: 0.9 m/s north at full flood, 3.1 h after the start
          epoch: 2024-06-01T00:00:00Z
          phase_deg: 90
          field:
            type: jet
            center: [32.0, -65.0]
            toward_deg: 0
            peak_mps: 0.9
            width_m: 3000
            profile: gaussian
    safety:
      max_first_waypoint_km: 30
      max_leg_km: 30
      max_fix_age_h: 6
      operating_area: [[31.75, -65.3], [32.25, -65.3], [32.25, -64.7], [31.75, -64.7]]   # room for far waypoints

simulation:
  seed: 13
  start_time: 2024-06-01T00:00:00Z
  speedup: 240
  gliders:
    - name: bench-tide
      start: [32.0, -65.0530]      # 5 km west of the channel's axis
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
          - [32.0, -64.9470]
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
      flow: *tidal_gate
