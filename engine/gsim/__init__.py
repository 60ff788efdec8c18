"""gsim: the simulated Slocum glider and the dockserver it calls.

    from engine.gsim.config import load_sim_config      # or parse_simulation(section)
    from engine.gsim.glider import Simulation, SimulatedGlider

    sim = load_sim_config("config/sim-grays-reef-mooring.yaml")
    simulation = Simulation.from_config(sim, dockserver_root)
    simulation.advance(t_s)                 # -> [SimEvent]; logs written as things happen
    simulation.next_event_time_s()          # jump over quiet underwater hours
    simulation.gliders[0].surfacings        # [SurfacingRecord]: truth beside what was reported
    simulation.gliders[0].dives             # [DiveRecord]: the speed, compass error, length each dive really had

Modules: kinematics (yo depths), glider (the state machine around the one
glider model of `engine.glider`, which steers and moves it), imperfections (how
the simulated glider differs from that model, per dive: off by default, on in
the shipped simulations), dialog_writer (SFMC log text), dockserver_tree (logs/,
to-glider/, archive/), clock (virtual and wall clocks), config.
"""
