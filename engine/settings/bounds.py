"""The limits both the settings and the code that runs them read, each written once."""

# The through-water speeds a glider flies: a Slocum 0.2 to 0.4 m/s, a thruster 1 m/s or so. Below
# SLOWEST it drifts rather than flies (at 1e-9 m/s every waypoint of a plan is the fix itself).
SLOWEST_SPEED_MPS = 0.1
FASTEST_SPEED_MPS = 2.0

# The planner keeps every waypoint and leg this far from an exclusion area and from the operating
# area's edge (wider when the glider lands farther from its predictions: engine.gplan.rules).
CLEARANCE_M = 300.0

# A simulated glider's imperfections are normal draws clipped at this many sigma (engine.gsim.imperfections).
CLIP_SIGMA = 3.0

# The simulated glider's first surface dialog comes this long after carrier detect (s).
FIRST_DIALOG_S = 20.0
