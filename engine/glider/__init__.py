"""The one glider model: what a Slocum does underwater, used by the planner (gplan) and the simulator (gsim).

Modules, one idea each (import from them, not from this package):

    steering    the heading that makes good the direction to the waypoint (current correction on or off)
    goto_list   the onboard goto_list behaviour: load, achieve, advance, wrap, complete
    dive        flying a dive by dead reckoning: headings per step, achievements, completion
    flow_frame  a flow field seen in a local frame's metres, with its statuses
    integrate   the true motion: RK4 of through-water velocity plus flow, by sweeps or stepwise

gplan predicts with these and gsim flies with them; gsim adds only the ocean's and
the firmware's truth (yo depths, GPS noise, its own current estimate from fixes).
"""
