# The real deployment of Slocum sunfish, Labrador Sea, January-February 2022 (196 SFMC
# dialog logs in ../shared/data/slocum/deployments/sunfish_2022_01-02/), replayed:
#
#   genios replay --config config/replay-sunfish.yaml --logs ../shared/data/slocum/deployments/sunfish_2022_01-02
#
# `genios replay` runs the real engine in dry run over the logs on their own clock. This
# file is what GENIoS would have been given: the glider as its pilots knew it (the
# configured speed is only the prior: the engine learns the vehicle from its fixes), a
# line along the section sunfish flew, and no forecast of the Labrador Sea: GliADCIRC over
# no model at all is the glider's own last current estimate, carried forward (persistence).
# Every key: config/README.md.
state_dir: ../state/replay-sunfish
poll_interval_s: 10
horizon_h: 24

gliders:
  - name: sunfish
    dockserver: {path: ../state/replay-sunfish/dockserver}   # `genios replay` uses a folder of its own
    mission:                      # the section of its first goto_l20.ma, 50.6 N to 52.76 N along 47 W
      type: line_control
      targets: [[50.596, -46.7992], [52.7585, -47.6745]]
      radius_m: 5000
      planner: track
    mode: dry_run
    glider:                       # what a pilot would write before the first dive: the prior
      speed_mps: 0.25
      surfacing_interval_h: 10.3
      surface_time_min: 5
      waypoint_radius_m: 5000     # list_when_wpt_dist of its pilots' files
      current_correction: false
    flow:                         # no forecast: the glider's last estimate, carried forward
      type: gliadcirc
      model: {type: uniform, u: 0.0, v: 0.0}
      window_h: 1                 # the last dive's estimate alone
      tide_fit_h: null
      decay_h: 240
      outlier_mps: 5              # persistence believes every new estimate: no outliers
    safety:
      max_first_waypoint_km: 60
      max_leg_km: 120
      operating_area: [[49.5, -55.0], [56.0, -55.0], [56.0, -45.0], [49.5, -45.0]]
      max_fix_age_h: 12
