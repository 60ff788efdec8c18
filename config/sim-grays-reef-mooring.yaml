# GENIoS experiment 1, simulated: a virtual mooring at 31.3000 N 80.1333 W (3118.0N -8008.0E)
# on the Georgia shelf off Gray's Reef, March 2023, glider usf-sam.
#
# `genios simulate` flies the simulated glider (`simulation:`) with the real engine
# (`gliders:`) on one virtual clock; `genios sim run` flies the glider alone. Every key:
# config/README.md (`genios config keys`). Paths are relative to this file.

state_dir: ../state/sim-grays-reef-mooring   # `genios simulate` uses a fresh folder of its own
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: usf-sam
    dockserver: {path: ../state/sim-grays-reef-mooring/dockserver}
    mission: {type: virtual_mooring, target: [31.3000, -80.1333], radius_m: 500, planner: track}
    mode: autonomous
    coast_angle_deg: 30           # the shelf runs NNE (along-shore toward 30 deg; cross-shore + toward 120, offshore)
    glider:                       # the engine's model of usf-sam (the simulator's truth is below)
      speed_mps: 0.28
      surfacing_interval_h: 4
      surface_time_min: 12
      waypoint_radius_m: 100
      current_correction: true    # usf-sam aims off by its own depth-averaged current estimate
    # The engine's FORECAST: GliADCIRC, the demo ADCIRC forecast (a fort.64.nc on a mesh of
    # the shelf, written into ../state/demo-ocean/ on first use) corrected by what the glider
    # measures at each surfacing. This ADCIRC knows the M2 tide, but 30 min early, and not the
    # along-shelf residual: the true ocean (simulation: below) adds both. For the raw forecast
    # write `flow: *adcirc`; for a perfect one, copy the true ocean's `flow:` from below.
    flow:
      type: gliadcirc
      model: &adcirc
        type: adcirc
        files: [../state/demo-ocean/fort.64.nc]
        demo:                     # `genios flow demo` writes the same kind of file on request
          start: 2023-03-10T00:00:00Z
          hours: 264              # one forecast for a 240 h mission and a day to plan ahead
          flow:                   # what this ADCIRC knows: an M2 ellipse across the shelf (toward
            type: tide            # 300/120 deg), 0.2 m/s at the start, -0.5 %/km toward ESE (about
            major_mps: 0.2        # 0.13 m/s at the mooring 70 km out), turning clockwise
            minor_mps: -0.05
            major_axis_deg: 300
            epoch: 2023-03-10T00:00:00Z
            reference: [31.40, -80.87]
            amplitude_gradient_per_km: [-0.00433, 0.0025]
    safety:
      max_forecast_age_h: 264     # the demo is one forecast, issued at the start, for the whole mission
      max_first_waypoint_km: 30
      max_leg_km: 30
      operating_area: [[30.8, -81.2], [31.8, -81.2], [31.8, -79.6], [30.8, -79.6]]

simulation:
  seed: 2023                      # the same seed gives the same run, byte for byte
  start_time: 2023-03-10T00:00:00Z  # ISO-8601 with a time zone; the glider is at `start` then
  speedup: 240                    # live (`genios engine run`, `genios tui`, `make run`): a surfacing a minute

  gliders:
    - name: usf-sam               # dockserver folder <root>/usf-sam/ and the log's Vehicle Name
      start: [31.40, -80.87]      # [lat, lon] decimal degrees: deployed just east of Gray's Reef
      mission_name: genios.mi     # printed as MissionName in the surface dialog

      dive:                       # saw-tooth yos on a ~35 m deep shelf
        vertical_speed_mps: 0.15  # dive and climb rate
        pitch_deg: 26             # glide angle below horizontal ...
        angle_of_attack_deg: 2.5  # ... plus this: through-water speed = 0.15 / tan(28.5) = 0.28 m/s
        min_depth_m: 3            # top inflection
        max_depth_m: 30           # bottom inflection
        # water_depth_m: 35       # optional flat bottom: max depth becomes water_depth - altitude
        # altitude_m: 5

      surfacing:
        every_min: 240            # climb to the surface 4 h after diving (or every_yos: N)
        surface_time_min: 12      # surface to dive: GPS, Iridium call, file transfer
        gps_fix_delay_s: 30       # surface -> GPS fix
        call_delay_s: 40          # fix -> carrier detect (the log file's time stamp)
        printout_cycle_s: 60      # the surface dialog repeats this often
        pickup_before_dive_s: 180 # to-glider is emptied (and goto_l10.ma read) 3 min before diving
        resume_before_dive_s: 60  # Control-R and hang-up 1 min before diving
        start_with_surfacing: true  # call in at start_time before the first dive

      gps_noise_m: 5              # 1-sigma error of each GPS fix, per axis

      # How the simulated usf-sam differs from the engine's model of it (gliders[].glider above),
      # drawn per dive from the seed. Without this section it is the model's exact twin, which
      # only shows that the engine agrees with itself; these are a real Slocum's imperfections
      # (sunfish, Labrador Sea 2022), scaled to usf-sam. `genios simulate --twin` turns them off.
      imperfections:
        speed_spread_mps: 0.032   # 1 sigma about 0.276 m/s: p10-p90 0.235-0.317, +-15 % (sunfish: 0.19-0.27 about 0.24)
        compass_bias_deg: 3       # it flies 3 deg clockwise of its compass heading, every dive ...
        compass_spread_deg: 1     # ... give or take 1 deg (1 sigma) from dive to dive
        underwater_time_spread: 0.065  # dive length 1 sigma 6.5 % (4 h +- 16 min), as sunfish's 10.5 h
        missed_surfacing_probability: 0.05  # one call in 20 fails: no log, the next one a dive later
      current_correction: 1       # u_use_current_correction: aim off by its own current estimate

      goto:                       # the list it flies until a goto_l10.ma replaces it
        waypoints:
          - [31.3000, -80.1333]   # straight at the GENIoS target (journey 1)
        num_legs_to_run: -1       # -1 loop, -2 traverse once, N legs
        initial_wpt: 0
        list_when_wpt_dist_m: 100

      battery:                    # health lines of the dialog (slow trends, no physics)
        voltage_v: 15.0           # m_battery
        coulomb_amphr_total: 12.0 # m_coulomb_amphr_total at deployment
        relative_charge_pct: 98.5 # m_lithium_battery_relative_charge at deployment
        capacity_amphr: 780
        dive_current_a: 0.1
        surface_current_a: 0.6
        vacuum_inhg: 8.0          # m_vacuum

      # The TRUE ocean (engine/flow/spec.py format): the demo ADCIRC forecast plus what it does
      # not know. Illustrative numbers for this shelf, not a fitted model: an along-shelf
      # residual of 0.1 m/s toward NNE (30 deg), the wind-driven flow a tidal model lacks, and
      # the tide 30 min later than ADCIRC has it (14.5 deg of M2: the difference of the two
      # ellipses is an ellipse, amplitude x 2 sin(7.25 deg) = 0.252, phase 7.25 + 90 deg).
      flow:
        type: sum
        fields:
          - *adcirc
          - type: uniform
            speed_mps: 0.10
            toward_deg: 30
          - type: tide
            major_mps: 0.05045
            minor_mps: -0.01261
            major_axis_deg: 300
            phase_deg: 97.246
            epoch: 2023-03-10T00:00:00Z
            reference: [31.40, -80.87]
            amplitude_gradient_per_km: [-0.00433, 0.0025]
