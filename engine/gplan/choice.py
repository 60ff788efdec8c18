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

With `planner: track` a virtual mooring's transit, until the glider has kept station there, is
chosen here too (`plan_transit`): far from its mooring what counts is the time to get there.
Flow-cancelling tracking is flown once a surfacing has measured the forecast against the
glider's own current and found it no worse (`forecast_trust.measured`), and only while its own
prediction is no later than naive's through the same forecast (the time to the target: the
predicted arrival, or the end of the horizon and the distance left at the glider's speed);
otherwise the naive pilot: with a forecast tide four times the truth's, the first dives
tracked across a tide that was not there and fell kilometres behind naive, though the forecast
said tracking was sooner. On station the tracker's station keeping is flown as it is.
A line's first dive, before the glider has a current estimate of its own, is naive's too: on a
forecast nothing has measured, line control's first dive can end further off the line than
naive's, and winning that back costs time along it. Only the first: naive for two dives, as on
a mooring's transit, costs a perfect forecast's line far more (each dive off the line costs a
line, where a transit only pays in time). The figures: README, "Never worse than naive?".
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


def time_to_target_h(plan: Plan, fix, fix_time_s: float, target, speed_mps: float) -> float:
    """Hours from the fix to the target: the plan's predicted arrival, else its last predicted surfacing
    and the distance left from there at the glider's speed through the water."""
    from engine.geo import distance_m

    if plan.arrival_s is not None:
        return (plan.arrival_s - fix_time_s) / 3600.0
    if not plan.legs:
        return float(distance_m(*fix, *target)) / speed_mps / 3600.0
    last = plan.legs[-1]
    return (last.end_time_s - fix_time_s + float(distance_m(*last.end, *target)) / speed_mps) / 3600.0


def plan_transit(fix, fix_time_s, mission, target_index, glider, flow, horizon_s, glider_current, *, rules,
                 getting_there: bool = True, forecast_measured: bool = True) -> Plan:
    """Flow-cancelling tracking, or on a mooring's transit the naive pilot when its own prediction says naive
    gets there sooner (through the same forecast), with the `Choice` in `Plan.choice`.

    `getting_there`: the mooring is not yet kept (on station the tracker's station keeping is
    flown as it is). `forecast_measured`: the forecast has been measured against naive's belief
    and was no worse (`forecast_trust.measured`; on a line: the glider has a current estimate);
    until then the transit, and a line, are naive's: they bet hours on the forecast, and a forecast
    nothing has measured may be four times wrong.
    """
    import dataclasses

    from engine.gplan.naive import plan_naive
    from engine.gplan.planner import LOOP
    from engine.gplan.tracking import plan_genios

    if mission.kind == "line_control" and not forecast_measured:
        naive = plan_naive(fix, fix_time_s, mission, target_index, glider, horizon_s=horizon_s, flow=flow,
                           glider_current=glider_current, rules=rules)
        return dataclasses.replace(naive, choice=Choice(
            "naive", f"flying {NAMES['naive']} along the line: the glider has no current estimate yet to measure "
                     "the forecast by"))
    clock = time.perf_counter()
    track = plan_genios(fix, fix_time_s, mission, target_index, glider, flow, horizon_s=horizon_s,
                        glider_current=glider_current, rules=rules, getting_there=getting_there)
    spent = {"track": time.perf_counter() - clock}
    target = mission.targets[target_index]
    # a line holds its line once its forecast is measured; a list that loops is station keeping from the first dive
    if mission.kind != "virtual_mooring" or not getting_there or track.num_legs_to_run == LOOP:
        return track
    clock = time.perf_counter()
    naive = plan_naive(fix, fix_time_s, mission, target_index, glider, horizon_s=horizon_s, flow=flow,
                       glider_current=glider_current, rules=rules)
    spent["naive"] = time.perf_counter() - clock
    hours = {m: time_to_target_h(p, fix, fix_time_s, target, glider.speed_mps)
             for m, p in (("track", track), ("naive", naive))}
    flown = {m: (p.legs[-1].end_time_s - fix_time_s) / 3600.0 if p.legs else 0.0
             for m, p in (("track", track), ("naive", naive))}

    def said(m, p):
        return (f"{m} arrives in {hours[m]:.2f} h" if p.arrival_s is not None else
                f"{m} about {hours[m]:.1f} h (not within its {flown[m]:.0f} h)")

    both = f"{said('track', track)}; {said('naive', naive)}"
    if not forecast_measured:
        return dataclasses.replace(naive, choice=Choice(
            "naive", f"flying {NAMES['naive']} to the target: no surfacing has yet measured the forecast against "
                     f"the glider's own current ({both})", hours, flown, spent))
    if hours["naive"] * 3600.0 < hours["track"] * 3600.0 - TIE_S:
        return dataclasses.replace(naive, choice=Choice(
            "naive", f"flying {NAMES['naive']}, not {NAMES['track']}: its own prediction says {NAMES['naive']} "
                     f"gets to the target sooner ({both})", hours, flown, spent))
    return dataclasses.replace(track, choice=Choice(
        "track", f"flying {NAMES['track']}: predicted no later than {NAMES['naive']} ({both})", hours, flown, spent))
