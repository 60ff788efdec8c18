"""Which plan the engine flies with `planner: astar`: the route only when its own prediction says it pays.

A route planner is worth its plan only if it beats what a pilot would do without it. At
every plan the A* route's predicted arrival (the glider model flying it, surfacings
included: `engine.gplan.route.predict_arrival`) is set beside the two baselines flown the
same way from the same fix through the same forecast:

- naive: the pilot without flow information, the target as the waypoint at every dive
  (`engine.gplan.naive`);
- track: straight-line flow-cancelling tracking toward the target (`engine.gplan.tracking`).

The earliest predicted arrival is flown; a tie (within TIE_S) goes to the route. The
baselines are flown only as long as they could still beat the route (to its predicted
arrival), or, when the route is not predicted to arrive, for its horizon. Where nothing
arrives the route is kept (it says where its reachable set ends). The choice is one line,
`Choice.reason`, which the engine journals with the plan, `genios route` prints, and the TUI
shows. This is the one place the choice is made.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from engine.gplan.model import Plan

TIE_S = 60.0
BASELINES = ("naive", "track")
NAMES = {"astar": "the A* route", "naive": "the naive pilot", "track": "flow-cancelling tracking"}


@dataclass(frozen=True)
class Choice:
    chosen: str                          # "astar" | "naive" | "track"
    reason: str                          # one line: which, and why
    arrivals_h: dict = field(default_factory=dict)   # planner -> predicted hours from the fix (None: not within)
    flown_to_h: dict = field(default_factory=dict)   # planner -> how far it was flown looking for an arrival
    compute_s: dict = field(default_factory=dict)    # planner -> seconds to plan or predict it

    def as_json(self) -> dict:
        return {"chosen": self.chosen, "reason": self.reason,
                "arrival_time_h": {k: None if v is None else round(v, 3) for k, v in self.arrivals_h.items()},
                "flown_to_h": {k: round(v, 3) for k, v in self.flown_to_h.items()},
                "compute_s": {k: round(v, 3) for k, v in self.compute_s.items()}}


def choose(arrivals_h: dict, flown_to_h: dict | None = None, compute_s: dict | None = None) -> Choice:
    """The earliest predicted arrival among {"astar", "naive", "track"}: hours from the fix, None if none."""
    flown_to_h = flown_to_h or {}
    arriving = {m: h for m, h in arrivals_h.items() if h is not None}

    def said(m):
        h = arrivals_h.get(m)
        return f"{m} {h:.2f} h" if h is not None else f"{m} not within {flown_to_h.get(m, 0):.2f} h"

    others = "; ".join(said(m) for m in arrivals_h if m != "astar")
    if not arriving:
        return Choice("astar", f"flying the A* route: nothing is predicted to arrive ({said('astar')}; {others})",
                      dict(arrivals_h), dict(flown_to_h), dict(compute_s or {}))
    best = min(arriving, key=lambda m: (arriving[m], m != "astar"))
    if "astar" in arriving and arriving["astar"] * 3600.0 <= arriving[best] * 3600.0 + TIE_S:
        best = "astar"
    if best == "astar":
        gain = [arriving[m] - arriving["astar"] for m in arriving if m != "astar"]
        how = (f", {min(gain):.2f} h sooner than the best baseline" if gain else
               ", no baseline is predicted to arrive by then")
        reason = f"flying the A* route: predicted {arriving['astar']:.2f} h{how} ({others})"
    else:
        reason = (f"flying {NAMES[best]}, not the A* route: its own prediction says {NAMES[best]} arrives sooner "
                  f"({said('astar')}; {others})")
    return Choice(best, reason, dict(arrivals_h), dict(flown_to_h), dict(compute_s or {}))


def plan_fastest(fix, fix_time_s, mission, target_index, glider, flow, horizon_s, glider_current, *, rules,
                 settings=None, previous_route=None) -> Plan:
    """The A* plan, or the baseline its own prediction says arrives sooner, with the `Choice` in `Plan.choice`.

    `previous_route`: the last plan's route to the same target (`engine.gplan.route.plan_astar`).
    """
    import dataclasses

    from engine.gplan.naive import plan_naive
    from engine.gplan.route import plan_astar, predict_arrival
    from engine.gplan.tracking import plan_genios

    clock = time.perf_counter()
    astar = plan_astar(fix, fix_time_s, mission, target_index, glider, flow, horizon_s=horizon_s,
                       glider_current=glider_current, rules=rules, settings=settings, previous_route=previous_route)
    spent = {"astar": time.perf_counter() - clock}
    route = astar.route
    if route.feasible and set(route.leg_speeds_mps) - {glider.speed_mps}:
        return dataclasses.replace(astar, choice=Choice(
            "astar", "a route over several speeds is a what-if the engine cannot fly: not set beside the baselines",
            {"astar": None}, {}, spent))
    days = (settings or mission.astar).horizon_days if (settings or mission.astar) is not None else 14.0

    def hours(t):
        return None if t is None else (t - fix_time_s) / 3600.0

    arrivals = {"astar": hours(astar.arrival_s)}
    # a baseline matters only if it arrives before the route: fly it that long (a minute more), else the horizon
    reach_h = arrivals["astar"] + TIE_S / 3600.0 if arrivals["astar"] is not None else days * 24.0
    flown = {"astar": arrivals["astar"] if arrivals["astar"] is not None else days * 24.0}
    for planner in BASELINES:
        clock = time.perf_counter()
        arrival, _ = predict_arrival(fix, fix_time_s, mission, target_index, glider, flow, glider_current,
                                     rules=rules, route=None, planner=planner, max_hours=reach_h)
        spent[planner] = time.perf_counter() - clock
        arrivals[planner] = hours(arrival)
        flown[planner] = reach_h
    choice = choose(arrivals, flown, spent)
    if choice.chosen == "naive":
        plan = plan_naive(fix, fix_time_s, mission, target_index, glider, horizon_s=horizon_s, flow=flow,
                          glider_current=glider_current, rules=rules)
    elif choice.chosen == "track":
        plan = plan_genios(fix, fix_time_s, mission, target_index, glider, flow, horizon_s=horizon_s,
                           glider_current=glider_current, rules=rules)
    else:
        plan = astar
    chosen_h = arrivals[choice.chosen]
    return dataclasses.replace(plan, route=route, choice=choice,
                               arrival_s=None if chosen_h is None else fix_time_s + chosen_h * 3600.0)
