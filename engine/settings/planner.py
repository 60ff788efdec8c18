"""`mission.planner`: how the engine plans a glider's next waypoints, one word in the config, the CLI and the journal.

naive aims at the target ignoring the currents; track is GENIoS's flow-cancelling path tracking (a mooring's
transit, naive's until the forecast is measured or where naive is predicted sooner: engine/gplan/choice.py); astar plans a
route through the whole forecast and flies it, or a baseline its own prediction says arrives sooner
(engine/gplan/choice.py). Older files and journals said it another way: a glider's `controller: genios|naive`
(genios: whichever planner the mission names) and a plan row's "genios" (the tracker). Both are still read.
"""

PLANNERS = ("naive", "track", "astar")
DEFAULT_PLANNER = "track"
DESCRIPTION = ("naive: aim straight at the target, ignoring the currents; track: flow-cancelling path tracking "
               "toward the target (a mooring's transit flies naive until a surfacing has measured the forecast, and "
               "where its prediction says naive gets there sooner); astar: plan a time-optimal route through the whole forecast (settings in astar:) "
               "at each surfacing and track it, or the baseline predicted to arrive sooner. Older files said it as the "
               "glider's `controller:` (naive: naive; genios: this planner), still read with a note naming its line")

OLD_CONTROLLERS = ("genios", "naive")    # the glider key `controller:` and `genios simulate --controller`
OLD_PLAN_WORDS = {"genios": "track"}     # what a plan row written before the rename calls its planner


def from_old_controller(controller: str, planner: str | None) -> str:
    """The planner an old `controller:` means, beside the planner given with it (None: none given)."""
    if controller == "naive":
        return "naive"
    return planner if planner not in (None, "naive") else DEFAULT_PLANNER


def plan_word(written: str) -> str:
    """A journal plan row's planner as this engine says it (rows from before the rename said "genios")."""
    return OLD_PLAN_WORDS.get(written, written)
