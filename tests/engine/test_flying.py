"""What the glider flies, best evidence first, and who sent it."""
from __future__ import annotations

from dataclasses import dataclass, field

from engine.run import flying as f
from engine.slocum.goto import format_goto, make_goto

LIST = [(50.596, -46.7992), (51.3397, -46.8992), (51.977, -47.0268)]


def echo(**over) -> dict:
    out = {"file_name": "goto_l20.ma", "complete": True, "initial_wpt": 1, "log_file": "sunfish_x.log", "line": 3,
           "b_args": {"num_legs_to_run": {"value": -2}, "list_when_wpt_dist": {"value": 5000}},
           "waypoints": [{"lat": a, "lon": b} for a, b in LIST]}
    out.update(over)
    return out


@dataclass
class Plan:
    id: int
    state: str
    goto_text: str
    details: dict = field(default_factory=dict)


def plan(pid=4, state="delivered", waypoints=LIST) -> Plan:
    text = format_goto(make_goto(list(waypoints), num_legs_to_run=-2, initial_wpt=0, list_when_wpt_dist_m=100))
    return Plan(pid, state, text, {"waypoints": [list(w) for w in waypoints]})


def test_an_echo_of_a_file_the_dockserver_sent_is_a_pilots_upload():
    got = f.resolve(surfacing_id=7, echo=echo(), plan=None, before=None, c_wpt=None, plans=[],
                    transfers=[{"name": "goto_l20.ma", "sent": True, "archived_as": "20220101T145129_goto_l20.ma"}],
                    radius_m=100)
    assert got.source == f.ECHO and got.index == 1 and got.list_when_wpt_dist_m == 5000 and got.num_legs_to_run == -2
    assert "not by GENIoS" in got.sent_by and "20220101T145129_goto_l20.ma" in got.sent_by
    assert got.line().startswith("goto_l20.ma (the glider echoed reading it): 3 waypoints, heading for #1 (51.3397 N")


def test_an_echo_of_genios_plan_is_genios_and_an_echo_without_a_transfer_the_gliders_own():
    mine = f.resolve(surfacing_id=7, echo=echo(file_name="goto_l10.ma"), plan=None, before=None, c_wpt=None,
                     plans=[plan()], transfers=[], radius_m=100)
    assert mine.plan_id == 4 and mine.sent_by == "sent by GENIoS (plan #4)"
    own = f.resolve(surfacing_id=7, echo=echo(), plan=None, before=None, c_wpt=None, plans=[], transfers=[],
                    radius_m=100)
    assert "the glider's own copy" in own.sent_by


def test_without_an_echo_genios_plan_then_the_list_flown_before_then_c_wpt():
    taken = f.resolve(surfacing_id=7, echo=None, plan=plan(state="verified"), before=None, c_wpt=None, plans=[],
                      transfers=[], radius_m=100)
    assert taken.source == f.GENIOS and f.same_waypoints(taken.waypoints, LIST) and taken.num_legs_to_run == -2
    held = f.resolve(surfacing_id=7, echo=None, plan=plan(state="withheld"), before=taken, c_wpt=LIST[2], plans=[],
                     transfers=[], radius_m=100)
    assert held.source == f.CONTINUED and held.index == 2               # heading where the glider says
    alone = f.resolve(surfacing_id=8, echo=None, plan=None, before=None, c_wpt=(52.5, -47.5), plans=[],
                      transfers=[], radius_m=100)
    assert alone.source == f.C_WPT and alone.waypoints == ((52.5, -47.5),)
    assert f.resolve(surfacing_id=8, echo=None, plan=None, before=None, c_wpt=None, plans=[], transfers=[],
                     radius_m=100) is None


def test_a_waypoint_the_list_does_not_hold_means_a_list_genios_never_saw():
    before = f.resolve(surfacing_id=7, echo=echo(), plan=None, before=None, c_wpt=None, plans=[], transfers=[],
                       radius_m=100)
    got = f.resolve(surfacing_id=8, echo=None, plan=None, before=before, c_wpt=(54.06, -49.94), plans=[],
                    transfers=[], radius_m=100)
    assert got.source == f.C_WPT and got.waypoints == ((54.06, -49.94),)


def test_a_flying_record_reads_back_from_the_journal_as_it_was():
    got = f.resolve(surfacing_id=7, echo=echo(), plan=None, before=None, c_wpt=None, plans=[], transfers=[],
                    radius_m=100)
    assert f.Flying.from_json(got.to_json()) == got
