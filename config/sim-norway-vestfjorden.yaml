# A simulated mission off Norway on a real 3-D ocean model: line control across
# Vestfjorden (Lofoten), 67.5600 N 13.4500 E <-> 67.5090 N 13.5830 E (8 km, across the
# 0.1 m/s south-westward flow there, 250-290 m deep), 3-4 February 2016.
#
# The TRUE ocean is met.no's Nordic-4km ROMS (35 s-levels, a rotated grid, packed int16:
# ../shared/data/ocean3d/opendrift_Nordic_subset.nc, daily means 2016-02-02..04 12:00)
# averaged over the glider's yos, 0-100 m. The engine's FORECAST is that file degraded the
# way forecasts are wrong: a day late (its 3 Feb is the ocean's 2 Feb) and missing a
# 0.08 m/s residual toward 60 deg (up the fjord, as the coastal current runs), corrected
# by GliADCIRC from what the glider measures at each surfacing. The file spans two days
# and the late forecast starts a day in, so the mission flies the one day both cover:
#
#     genios simulate --config config/sim-norway-vestfjorden.yaml --hours 24
#
# (`--planner naive` to fly it aiming straight at each end; `genios config keys` for every key).
# Paths are relative to this file: the ocean model is read from ../shared/data beside the
# project, never copied into it.

state_dir: ../state/sim-norway-vestfjorden   # `genios simulate` uses a fresh folder of its own
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: usf-sam
    dockserver: {path: ../state/sim-norway-vestfjorden/dockserver}
    mission: {type: line_control, targets: [[67.5600, 13.4500], [67.5090, 13.5830]], radius_m: 500, planner: track}
    mode: autonomous
    glider:                       # the engine's model of the glider (the simulator's truth is below)
      speed_mps: 0.28
      surfacing_interval_h: 2     # 2-hour dives: a day is 11 surfacings for GliADCIRC to learn from
      surface_time_min: 12
      waypoint_radius_m: 100
      dive_depths_m: [0, 100]     # the band the forecast is averaged over: the yos below
      current_correction: true
    flow:
      type: gliadcirc
      model:
        type: sum
        fields:
          - type: late            # a day late: its value at t is the model's at t - 24 h
            hours: 24
            field: &nordic
              type: ocean_model
              files: [../../shared/data/ocean3d/opendrift_Nordic_subset.nc]
          - type: uniform         # the residual it lacks: 0.08 m/s toward 60 deg, taken away
            speed_mps: 0.08
            toward_deg: 240
    safety:
      max_first_waypoint_km: 30
      max_leg_km: 30
      operating_area: [[67.40, 13.20], [67.55, 13.20], [67.74, 13.90], [67.44, 13.90]]

simulation:
  seed: 2016                      # the same seed gives the same run, byte for byte
  start_time: 2016-02-03T12:00:00Z  # the late forecast's first record; the ocean model's last is 24 h later
  speedup: 240

  gliders:
    - name: usf-sam
      start: [67.5600, 13.4500]   # [lat, lon]: at the first end of the line
      mission_name: genios.mi

      dive:                       # yos 3-100 m in 250-290 m of water
        vertical_speed_mps: 0.15
        pitch_deg: 26
        angle_of_attack_deg: 2.5  # through-water speed 0.15 / tan(28.5) = 0.28 m/s
        min_depth_m: 3
        max_depth_m: 100

      surfacing:
        every_min: 120
        surface_time_min: 12
        gps_fix_delay_s: 30
        call_delay_s: 40
        printout_cycle_s: 60
        pickup_before_dive_s: 180
        resume_before_dive_s: 60
        start_with_surfacing: true

      gps_noise_m: 5

      imperfections:              # as config/sim-grays-reef-line.yaml: a real Slocum's (sunfish, 2022)
        speed_spread_mps: 0.032
        compass_bias_deg: 3
        compass_spread_deg: 1
        underwater_time_spread: 0.065
        missed_surfacing_probability: 0.05
      current_correction: 1

      goto:
        waypoints:
          - [67.5090, 13.5830]    # straight at the second end
        num_legs_to_run: -1
        initial_wpt: 0
        list_when_wpt_dist_m: 100

      battery:
        voltage_v: 15.0
        coulomb_amphr_total: 12.0
        relative_charge_pct: 98.5
        capacity_amphr: 780
        dive_current_a: 0.1
        surface_current_a: 0.6
        vacuum_inhg: 8.0

      # The TRUE ocean: the Nordic-4km ROMS file itself, averaged over 0 to dive.max_depth_m.
      flow: *nordic
