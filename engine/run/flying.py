"""What the glider is flying, and who sent it: the list its next fix is predicted with.

GENIoS cannot assume the glider flies GENIoS's plan: a pilot uploads a file of their own,
another tool does, a plan is withdrawn or sent too late, the glider re-reads a list it
already had. What it really flies is, best first:

- `echo`: the list it said it read (`behavior goto_list_N: Reading b_args from ...`, its
  waypoints and the one it picked: `engine.slocum.dialog_loads`) after this fix;
- `genios`: GENIoS's plan made from this fix, in to-glider or delivered (it takes it at
  this surfacing: the list is the plan's);
- `continued`: the list it was flying before, heading for the waypoint it reports
  (c_wpt_lat/lon), when that is one of the list's (when it is not, the glider loaded a
  list GENIoS never saw);
- `c_wpt`: only its active waypoint, when nothing else is known (as a pilot reads it off
  the dialog): flown to, and the prediction stops there.

Who sent a list it echoed: GENIoS when it is one of GENIoS's plans (same waypoints); the
dockserver when SFMC reports sending that file in the connection (a pilot's upload, or a
tool's: not GENIoS); else the glider read its own copy.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from engine.geo import distance_m
from engine.glider.goto_list import WaypointList
from engine.slocum.goto import GOTO_FILE_NAME, parse_goto

ECHO, GENIOS, CONTINUED, C_WPT = "echo", "genios", "continued", "c_wpt"
SAME_WAYPOINT_DEG = 1e-4      # goto files print 1e-4 minutes; echoes 1e-2: the same point within ~10 m
NEAR_M = 100.0                # c_wpt (printed to 1e-2 minutes, ~20 m) is this list waypoint


@dataclass(frozen=True)
class Flying:
    source: str                                   # ECHO | GENIOS | CONTINUED | C_WPT
    waypoints: tuple[tuple[float, float], ...]    # (lat, lon)
    index: int                                    # the waypoint it heads for
    num_legs_to_run: int
    list_when_wpt_dist_m: float
    sent_by: str                                  # one line: who put the list on the glider
    surfacing_id: int                             # the surfacing it dives from with this list
    file: str | None = None
    plan_id: int | None = None                    # GENIoS's plan it is, if it is one

    def waypoint_list(self) -> WaypointList:
        return WaypointList(self.waypoints, num_legs_to_run=self.num_legs_to_run, initial_wpt=self.index,
                            list_when_wpt_dist_m=self.list_when_wpt_dist_m, source=self.file or self.source)

    def line(self) -> str:
        lat, lon = self.waypoints[self.index]
        what = {ECHO: f"{self.file or 'a goto list'} (the glider echoed reading it)",
                GENIOS: f"GENIoS plan #{self.plan_id}", CONTINUED: f"{self.file or 'its list'}, still",
                C_WPT: "its active waypoint (c_wpt) only"}[self.source]
        count = f"{len(self.waypoints)} waypoint{'s' if len(self.waypoints) != 1 else ''}"
        return (f"{what}: {count}, heading for #{self.index} ({abs(lat):.4f} {'N' if lat >= 0 else 'S'} "
                f"{abs(lon):.4f} {'E' if lon >= 0 else 'W'}); {self.sent_by}")

    def to_json(self) -> dict:
        out = asdict(self)
        out["waypoints"] = [list(w) for w in self.waypoints]
        out["line"] = self.line()
        return out

    @classmethod
    def from_json(cls, data: dict) -> "Flying":
        fields = {k: v for k, v in data.items() if k in cls.__dataclass_fields__}
        fields["waypoints"] = tuple(tuple(w) for w in fields["waypoints"])
        return cls(**fields)


def same_waypoints(a, b) -> bool:
    return len(a) == len(b) and all(abs(p[0] - q[0]) <= SAME_WAYPOINT_DEG and abs(p[1] - q[1]) <= SAME_WAYPOINT_DEG
                                    for p, q in zip(a, b))


def from_echo(load: dict, surfacing_id: int, *, plans, transfers: list[dict], default_radius_m: float) -> Flying:
    """The list a `goto loaded` record (engine.slocum.dialog_loads.goto_loaded_to_json) says the glider read.

    `plans`: GENIoS's plans (PlanRow) that could be it; `transfers`: the files SFMC reported sending in
    the same connection (transfer_to_json).
    """
    waypoints = tuple((w["lat"], w["lon"]) for w in load["waypoints"])
    args = load.get("b_args") or {}

    def arg(name, default):
        value = (args.get(name) or {}).get("value")
        return default if value is None else value

    index = load.get("initial_wpt")
    if index is None or not 0 <= int(index) < len(waypoints):
        index = 0
    file = load.get("file_name")
    ours = next((p for p in reversed(list(plans)) if same_waypoints(waypoints, p.details.get("waypoints") or ())),
                None)
    if ours is not None:
        sent_by = f"sent by GENIoS (plan #{ours.id})"
    else:
        sent = [t for t in transfers if t.get("name") == file and t.get("sent")]
        if sent:
            archived = sent[-1].get("archived_as")
            sent_by = ("sent by the dockserver, not by GENIoS (a pilot's or another tool's upload"
                       + (f"; archived as {archived})" if archived else ")"))
        else:
            sent_by = "the glider's own copy (no transfer of it in this connection)"
    legs = int(arg("num_legs_to_run", -1))
    return Flying(ECHO, waypoints, int(index), legs if legs in (-1, -2) or legs > 0 else -1,
                  float(arg("list_when_wpt_dist", default_radius_m)), sent_by, surfacing_id, file,
                  None if ours is None else ours.id)


def from_plan(plan, surfacing_id: int) -> Flying:
    """GENIoS's plan (PlanRow), which the glider takes at this surfacing: the goto file as sent."""
    wlist = WaypointList.from_goto_file(parse_goto(plan.goto_text, source=f"plan {plan.id}"))
    return Flying(GENIOS, wlist.waypoints, max(wlist.initial_wpt, 0), wlist.num_legs_to_run,
                  wlist.list_when_wpt_dist_m, f"sent by GENIoS (plan #{plan.id}, {plan.state})", surfacing_id,
                  GOTO_FILE_NAME, plan.id)


def _in_list(c_wpt: tuple[float, float], f: Flying) -> bool:
    """Is the waypoint the glider reports one of the list's? (Not: it loaded a list unseen, a pilot's.)"""
    return any(float(distance_m(*w, *c_wpt)) < NEAR_M for w in f.waypoints)


def continued(before: Flying, surfacing_id: int, c_wpt: tuple[float, float] | None) -> Flying:
    """The list flown before, on from this surfacing, heading for the waypoint the glider reports."""
    index = before.index
    if c_wpt is not None:
        near = [i for i, w in enumerate(before.waypoints) if float(distance_m(*w, *c_wpt)) < NEAR_M]
        if near:
            index = near[0]
    return Flying(CONTINUED if before.source != C_WPT else C_WPT, before.waypoints, index, before.num_legs_to_run,
                  before.list_when_wpt_dist_m, before.sent_by, surfacing_id, before.file, before.plan_id)


def from_c_wpt(c_wpt: tuple[float, float], surfacing_id: int, radius_m: float) -> Flying:
    return Flying(C_WPT, (tuple(c_wpt),), 0, -2, radius_m, "what else it flies is unknown (no echo, no GENIoS plan)",
                  surfacing_id)


def resolve(*, surfacing_id: int, echo: dict | None, plan, before: Flying | None, c_wpt: tuple[float, float] | None,
            plans, transfers: list[dict], radius_m: float) -> Flying | None:
    """What the glider flies on the dive after surfacing `surfacing_id`, best evidence first (None: unknown)."""
    if echo is not None and echo.get("waypoints"):
        return from_echo(echo, surfacing_id, plans=plans, transfers=transfers, default_radius_m=radius_m)
    if plan is not None and plan.state in ("verified", "delivered"):
        return from_plan(plan, surfacing_id)
    if before is not None and (c_wpt is None or (before.source != C_WPT and _in_list(c_wpt, before))):
        return continued(before, surfacing_id, c_wpt)
    if c_wpt is not None:
        return from_c_wpt(c_wpt, surfacing_id, radius_m)
    return None
