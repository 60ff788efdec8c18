"""A simulated Slocum glider and its dockserver folders, stepped by whoever owns the clock.

    glider = SimulatedGlider(cfg.gliders[0], start_time_s=cfg.start_time_s, seed=cfg.seed,
                             dockserver_root="ds")
    while glider.next_event_time_s() <= end_s:
        events = glider.advance(glider.next_event_time_s())

`advance(t)` plays everything due up to `t`, in time order: diving, surfacing,
GPS fixes, the Iridium call (the dialog log grows as it happens), the to-glider
pickup and the next dive. `next_event_time_s()` is the next moment anything
happens, so a driver can jump over quiet underwater hours. The run depends only
on the configuration, the seed and what is in to-glider at each pickup, never
on how finely the driver steps.

A surfacing, from reaching the surface at t_a to diving at t_d:
  t_a + fix/3        a first GPS fix, rejected (printed as `GPS Invalid`)
  t_a + fix          the GPS fix; the depth-averaged current estimate is made
  + call             carrier detect: the log file opens (its stamp)
  + 20 s, every cycle   a surface dialog, until Control-R
  t_d - pickup       every file in to-glider is taken and archived (SFMC's dockzr block);
                     goto_l10.ma is flown, echoed as a real goto_list echoes reading it
  t_d - resume       Control-R, carrier lost
  t_d - resume / 2   the final GPS fix: dead reckoning for the next dive starts here
  t_d                dive

The dive itself is flown by the one glider model (`engine.glider.dive`: dead
reckoning from the dive-start fix, the goto_list, the steering) and integrated by
`engine.glider.integrate` through the true flow; what is gsim's own is the truth
around it: the yo depths that end a dive, GPS noise, and the firmware's current
estimate, which at the next fix it sets
    m_water_vx/vy = (fix - (dive-start fix + through-water motion)) / (time between the fixes)
which, in a uniform current, is that current exactly (to GPS noise).

Its imperfections (`engine.gsim.imperfections`, all off by default: then it is the
model's exact twin) are drawn when each dive begins: the dive is flown by the
same model at the dive's own speed for the dive's own length, and the
through-water velocity it commands is then turned by the compass error before
the flow moves it. The through-water motion in the estimate above stays the
believed one (the compass heading), so the estimate absorbs the compass error
as a real glider's does. A surfacing whose call fails gets its fix and estimate
but no connection, log or pickup (`missed_calls`); the glider dives again at its
usual time, or waits at the surface for the next call if it has nothing to fly.

When the goto list is done (num_legs_to_run reached), the glider climbs to the
surface and stays there, drifting; it calls in every surfacing interval (a new
connection, fix and log each time) and dives again as soon as a goto file
gives it something to fly. That is this simulator's reading of "the mission
ends the list"; a real mission would do whatever its .mi says next.
"""
from __future__ import annotations

import bisect
import heapq
import math
import random
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from engine.geo import LocalFrame, bearing_deg, distance_m
from engine.glider.dive import fly_dive
from engine.glider.flow_frame import FlowInFrame
from engine.glider.goto_list import GotoList, WaypointList, WaypointListError
from engine.glider.integrate import rk4_path, step_times
from engine.gsim import dialog_writer as dw
from engine.gsim.config import GliderSim
from engine.gsim.dockserver_tree import DockserverTree
from engine.gsim.imperfections import DiveDraw, Draws
from engine.slocum.goto import GOTO_FILE_NAME, GotoFileError, parse_goto
MAX_STEP_S = 60.0
INVALID_FIX_NOISE_M = 150.0       # the rejected first fix is this far off (1 sigma)
_UNSEEN = frozenset({"achieved"})  # actions nothing outside the glider can observe


@dataclass(frozen=True)
class SimEvent:
    """Something the simulated glider did. kinds: surfaced, gps_fix, connected, call_failed, dialog,
    file_received, goto_loaded, goto_rejected, resumed, hung_up, dived, waypoint_achieved,
    list_completed, flow_missing."""

    time_s: float
    glider: str
    kind: str
    detail: str = ""


@dataclass(frozen=True)
class SurfacingRecord:
    """The truth about one surfacing, beside what the glider reported."""

    number: int
    time_s: float                   # GPS fix time (POSIX s)
    surfaced_s: float               # reached the surface
    true_lat: float
    true_lon: float
    fix_lat: float                  # what the log says (before DDMM rounding)
    fix_lon: float
    water_vx: float | None          # m_water_vx/vy as the log shows them (None before the first dive)
    water_vy: float | None
    true_water_vx: float | None     # the true flow averaged along the path between the dive-start
    true_water_vy: float | None     # fix and this fix, as noiseless fixes would measure it in the glider's
                                    # frame (east: its start parallel's metres, 0.2 % short 20 km south of a
                                    # 31 N start, of the current's motion and of the glider's own);
                                    # None when no dive came before this fix
    log_file: str                   # "" when the call failed
    connection_start_s: float       # when the call was (or would have been) connected
    called: bool = True             # False: the Iridium call failed, no log was written

    @property
    def time(self) -> datetime:
        return datetime.fromtimestamp(self.time_s, tz=timezone.utc)


@dataclass(frozen=True)
class DiveRecord:
    """The truth about one dive: what gsim drew for it beside what the engine's model assumes."""

    segment: int                    # MissionNum segment
    start_s: float                  # left the surface
    end_s: float                    # reached it again
    speed_mps: float                # through-water speed flown (and measured by the glider)
    compass_error_deg: float        # true heading minus compass heading
    climb_from_s: float             # seconds into the dive the final climb began
    yos: int | None                 # the yo count that ended it (every_yos), else None

    @property
    def underwater_s(self) -> float:
        return self.end_s - self.start_s


@dataclass
class _Segment:
    """A stretch of precomputed true positions (a dive or a surface drift)."""

    times: np.ndarray
    xs: np.ndarray
    ys: np.ndarray

    def at(self, t: float) -> tuple[float, float]:
        return float(np.interp(t, self.times, self.xs)), float(np.interp(t, self.times, self.ys))


class SimulatedGlider:
    """One glider: physics, onboard goto_list, and its folder tree on the dockserver."""

    def __init__(self, cfg: GliderSim, *, start_time_s: float, seed: int, dockserver_root: Path | str):
        self.cfg = cfg
        self.name = cfg.name
        self.tree = DockserverTree(dockserver_root, cfg.name)
        self.frame = LocalFrame(cfg.start_lat, cfg.start_lon)
        self.flow = FlowInFrame(cfg.flow, self.frame)
        self._flow_missing_steps = 0                # integration steps that met no flow value since the last fix
        self.rng = random.Random(f"gsim:{seed}:{cfg.name}")
        self.draws = Draws(cfg.imperfections, seed, cfg.name)   # never touches self.rng: off is the twin
        self.mission_start_s = float(start_time_s)
        self.now_s = float(start_time_s)
        self.surfacings: list[SurfacingRecord] = []  # every surfacing that called in (one log each)
        self.missed_calls: list[SurfacingRecord] = []  # the surfacings whose call failed
        self.dives: list[DiveRecord] = []
        self.events: list[SimEvent] = []            # everything so far, in order
        self.speed_mps = cfg.dive.horizontal_speed_mps

        self._t = float(start_time_s)               # time of the state below
        self._x, self._y = 0.0, 0.0                 # true position, frame metres
        self._segment: _Segment | None = None
        self._flown: list[_Segment] = []            # every stretch so far, trimmed where replaced
        self._queue: list[tuple[float, int, str, object]] = []
        self._seq = 0
        self.goto = GotoList(cfg.goto, self.frame, 0.0, 0.0, self._t)

        self.underwater = False
        self.segment_number = 0                     # MissionNum segment, one per dive
        self.inflections = 0
        self.amphr_used = 0.0
        self.estimate: tuple[float, float] | None = None     # m_water_vx/vy
        self.surf_drift: tuple[float, float] | None = None   # m_surf_water_vx/vy
        self._dr0: tuple[float, float, float] | None = None  # dive-start fix x, y, t
        self._true0: tuple[float, float] | None = None       # true position then
        self._tw = (0.0, 0.0)                       # through-water displacement since _dr0, as believed
        self._tw_true = (0.0, 0.0)                  # ... and as flown (the compass error turns it)
        self._fix: tuple[float, float, float] | None = None  # last good fix x, y, t
        self._invalid: tuple[float, float, float] | None = None
        self._surfaced_s = self._t
        self._dive_s = self._t
        self._call: dict | None = None              # the connection in progress
        self._call_fails = False                    # this surfacing's Iridium call will not connect
        self._because = "mission start [behavior surface_1 start_when = 0.0]"
        self.parked = False
        self._fixed_since_dive = False              # a fix after the last dive was already used
        self._pending_dive = None

        if cfg.surfacing.start_with_surfacing:
            self._schedule(self._t, "surfaced", None)
        else:
            self._dr0 = (0.0, 0.0, self._t)
            self._true0 = (0.0, 0.0)
            self._schedule(self._t, "dive", None)

    @classmethod
    def from_config(cls, sim, name: str, dockserver_root: Path | str) -> "SimulatedGlider":
        """Glider `name` of an `engine.gsim.config.SimConfig`, its folders under `dockserver_root`."""
        return cls(sim.glider(name), start_time_s=sim.start_time_s, seed=sim.seed, dockserver_root=dockserver_root)

    # ------------------------------------------------------------------ driving

    def next_event_time_s(self) -> float:
        """When the next thing happens (a log write, a pickup, a fix, surfacing, diving).

        Waypoints achieved underwater are not counted: no one ashore can see them,
        and a glider circling a single looped waypoint achieves one a minute.
        `advance` still reports them, in order, when it passes them.
        """
        return min((t for t, _, action, _ in self._queue if action not in _UNSEEN), default=math.inf)

    def advance(self, to_time_s: float) -> list[SimEvent]:
        """Play everything due up to `to_time_s` (inclusive); returns what happened."""
        out: list[SimEvent] = []
        while self._queue and self._queue[0][0] <= to_time_s:
            t, _, action, payload = heapq.heappop(self._queue)
            self._move_to(t)
            out.extend(getattr(self, "_on_" + action)(t, payload) or ())
        self.now_s = max(self.now_s, to_time_s)
        self.events.extend(out)
        return out

    def true_position(self, t_s: float | None = None) -> tuple[float, float]:
        """True (lat, lon) at `t_s` (default: now).

        Any time from the start to the end of the stretch being flown (the dive or
        the surface drift in progress, which is computed when it begins); later
        times give the stretch's last position, earlier ones the start.
        """
        t = self.now_s if t_s is None else t_s
        if not self._flown:
            return self._latlon(self._x, self._y)
        starts = [seg.times[0] for seg in self._flown]
        seg = self._flown[max(0, bisect.bisect_right(starts, t) - 1)]
        return self._latlon(*seg.at(t))

    def true_track(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, lats, lons) of the true path up to now, at the integrator's steps (<= 60 s)."""
        if not self._flown:
            lat, lon = self._latlon(self._x, self._y)
            return np.array([self._t]), np.array([lat]), np.array([lon])
        t = np.concatenate([seg.times for seg in self._flown])
        x = np.concatenate([seg.xs for seg in self._flown])
        y = np.concatenate([seg.ys for seg in self._flown])
        keep = t <= self.now_s
        keep[0] = True
        lat, lon = self.frame.to_latlon(x[keep], y[keep])
        return t[keep], lat, lon

    # ------------------------------------------------------------------ internals

    def _latlon(self, x: float, y: float) -> tuple[float, float]:
        lat, lon = self.frame.to_latlon(x, y)
        return float(lat), float(lon)

    def _schedule(self, t: float, action: str, payload) -> None:
        self._seq += 1
        heapq.heappush(self._queue, (float(t), self._seq, action, payload))

    def _event(self, t: float, kind: str, detail: str = "") -> SimEvent:
        return SimEvent(t, self.name, kind, detail)

    def _move_to(self, t: float) -> None:
        """State at action time t: position from the precomputed stretch, battery drawn."""
        if t <= self._t:
            return
        amps = self.cfg.battery.dive_current_a if self.underwater else self.cfg.battery.surface_current_a
        self.amphr_used += amps * (t - self._t) / 3600.0
        if self._segment is not None:
            self._x, self._y = self._segment.at(t)
        self._t = t

    def _drift_segment(self, t0: float, t1: float, marks) -> None:
        times = step_times(t0, t1, marks, MAX_STEP_S)
        n = len(times) - 1
        self._set_segment(self._integrate(times, np.zeros(n), np.zeros(n)))

    def _integrate(self, times, wx, wy) -> "_Segment":
        # the true ocean moves the glider over the sphere: the frame's east metres are its start parallel's,
        # and a glider 30 km south of a 32 N start covers 0.3 % more frame metres east than it flies
        path = rk4_path(self.flow, self._x, self._y, times, wx, wy, sphere=True)
        self._flow_missing_steps += path.not_ok_steps
        return _Segment(path.t, path.x, path.y)

    def _set_segment(self, seg: _Segment) -> None:
        if self._flown:
            last = self._flown[-1]
            keep = last.times < seg.times[0]
            if not keep.all():
                self._flown[-1] = _Segment(last.times[keep], last.xs[keep], last.ys[keep])
                if not keep.any():
                    self._flown.pop()
        self._flown.append(seg)
        self._segment = seg

    def _write(self, data: bytes) -> None:
        self.tree.append_log(self._call["log_file"], data)

    def _noisy(self, x: float, y: float, sigma: float) -> tuple[float, float]:
        return x + self.rng.gauss(0.0, sigma), y + self.rng.gauss(0.0, sigma)

    @property
    def _interval_s(self) -> float:
        sp = self.cfg.surfacing
        if sp.every_s is not None:
            return sp.every_s
        return self.cfg.dive.underwater_s(self.cfg.dive.climb_start_after_yos(sp.every_yos))

    # ------------------------------------------------------------------ the surface

    def _on_surfaced(self, t: float, _payload) -> list[SimEvent]:
        sp = self.cfg.surfacing
        self.underwater = False
        self._surfaced_s = t
        t_dive = t + sp.surface_time_s
        self._dive_s = t_dive
        t_fix = t + sp.gps_fix_delay_s
        t_conn = t_fix + sp.call_delay_s
        t_resume = t_dive - sp.resume_before_dive_s
        t_final = t_dive - sp.resume_before_dive_s / 2.0
        # the call at deployment is made with a pilot watching; any later one may fail
        self._call_fails = self.segment_number > 0 and self.draws.call_fails()
        # a failed call has no dialogs and no pickup: it tries until the usual Control-R time
        dialogs, pickup = [], []
        if not self._call_fails:
            td = t_conn + sp.FIRST_DIALOG_S
            while td < t_resume:
                dialogs.append(td)
                td += sp.printout_cycle_s
            pickup = [t_dive - sp.pickup_before_dive_s]
        marks = [t + sp.gps_fix_delay_s / 3.0, t_fix, t_conn, *dialogs, *pickup, t_resume, t_final]
        self._drift_segment(t, t_dive, marks)
        self._schedule(marks[0], "invalid_fix", None)
        self._schedule(t_fix, "fix", None)
        self._schedule(t_conn, "call_failed" if self._call_fails else "connect", None)
        for td in dialogs:
            self._schedule(td, "dialog", None)
        for tp in pickup:
            self._schedule(tp, "pickup", None)
        self._schedule(t_resume, "give_up" if self._call_fails else "resume", None)
        lat, lon = self._latlon(self._x, self._y)
        return [self._event(t, "surfaced", f"{lat:.5f} {lon:.5f}")]

    def _on_invalid_fix(self, t: float, _payload) -> None:
        x, y = self._noisy(self._x, self._y, max(INVALID_FIX_NOISE_M, 10 * self.cfg.gps_noise_m))
        self._invalid = (x, y, t)

    def _on_fix(self, t: float, _payload) -> list[SimEvent]:
        fx, fy = self._noisy(self._x, self._y, self.cfg.gps_noise_m)
        events = []
        true_water = None
        if self._dr0 is not None and not self._fixed_since_dive:
            x0, y0, t0 = self._dr0
            span = t - t0
            if span > 0:
                dx, dy = self._tw
                self.estimate = ((fx - (x0 + dx)) / span, (fy - (y0 + dy)) / span)
                tx0, ty0 = self._true0
                tdx, tdy = self._tw_true
                true_water = ((self._x - tx0 - tdx) / span, (self._y - ty0 - tdy) / span)
        self._fix = (fx, fy, t)
        self._fixed_since_dive = True
        achieved = self.goto.check(fx, fy, t)
        if achieved is not None:
            events += self._achieved_events(t, achieved)
        lat, lon = self._latlon(self._x, self._y)
        flat, flon = self._latlon(fx, fy)
        conn_s = t + self.cfg.surfacing.call_delay_s
        record = SurfacingRecord(
            number=len(self.surfacings) + len(self.missed_calls) + 1, time_s=t, surfaced_s=self._surfaced_s,
            true_lat=lat, true_lon=lon, fix_lat=flat, fix_lon=flon,
            water_vx=None if self.estimate is None else self.estimate[0],
            water_vy=None if self.estimate is None else self.estimate[1],
            true_water_vx=None if true_water is None else true_water[0],
            true_water_vy=None if true_water is None else true_water[1],
            log_file="" if self._call_fails else dw.log_file_name(self.name, conn_s), connection_start_s=conn_s,
            called=not self._call_fails,
        )
        (self.missed_calls if self._call_fails else self.surfacings).append(record)
        events.insert(0, self._event(t, "gps_fix", f"{flat:.5f} {flon:.5f}"))
        if self._flow_missing_steps:
            events.append(self._event(t, "flow_missing", f"{self._flow_missing_steps} integration steps met no "
                                                         "flow value (taken as still water)"))
            self._flow_missing_steps = 0
        return events

    def _achieved_events(self, t: float, a) -> list[SimEvent]:
        events = [self._event(t, "waypoint_achieved", f"{a.index} {a.lat:.5f} {a.lon:.5f}")]
        if a.completed:
            events.append(self._event(t, "list_completed", f"{a.index} {a.lat:.5f} {a.lon:.5f}"))
        return events

    def _on_connect(self, t: float, _payload) -> list[SimEvent]:
        name = dw.log_file_name(self.name, t)
        self._call = {"log_file": name, "start_s": t, "signal": self.rng.choice((3, 4, 5))}
        self._write(dw.connect_text(self._dialog_state(t)))
        return [self._event(t, "connected", name)]

    def _on_dialog(self, t: float, _payload) -> list[SimEvent]:
        self._write(dw.dialog_text(self._dialog_state(t)))
        return [self._event(t, "dialog", self._call["log_file"])]

    def _on_pickup(self, t: float, _payload) -> list[SimEvent]:
        received = self.tree.take_to_glider(t)
        if not received:
            return []
        mt = t - self.mission_start_s
        self._write(dw.transfer_text(self.name, mt, [(f.name, len(f.data), f.archived_as) for f in received]))
        events = [self._event(t, "file_received", f"{f.name} -> archive/{f.archived_as}") for f in received]
        lines = []
        for f in received:
            if f.name != GOTO_FILE_NAME:
                lines.append(dw.note_line(mt, f"{f.name}: stored; this simulated mission reads only {GOTO_FILE_NAME}"))
                continue
            try:
                goto_file = parse_goto(f.data.decode("ascii"), source=f.name)
                wlist = WaypointList.from_goto_file(goto_file)
            except UnicodeDecodeError:
                why = f"{f.name}: not plain ASCII text"
            except GotoFileError as exc:
                why = str(exc)
            except WaypointListError as exc:
                why = str(exc)
            else:
                fx, fy, _ = self._fix
                self.goto.load(wlist, fx, fy, t)
                # The echo a real goto_list prints reading its file: the engine learns from it what is flown.
                lines += dw.goto_echo_lines(mt, dw.GotoEcho(
                    f.name, tuple((a.name, a.unit, a.value) for a in goto_file.b_args), wlist.waypoints,
                    self.goto.waypoints_xy, self.goto.index, dw.picked_how(wlist.initial_wpt)))
                lat, lon = self.goto.current_latlon
                events.append(self._event(t, "goto_loaded", f"{f.archived_as} waypoint {self.goto.index} {lat:.5f} {lon:.5f}"))
                continue
            lines += dw.goto_refused_lines(mt, f.name, why)
            events.append(self._event(t, "goto_rejected", f"{f.archived_as}: {why}"))
        self._write(dw.reread_text(mt, lines))
        return events

    def _on_resume(self, t: float, _payload) -> list[SimEvent]:
        mt = t - self.mission_start_s
        name = self._call["log_file"]
        if self.goto.completed:
            self._write(dw.hangup_text(mt, self._interval_s / 60.0))
            self._call = None
            self._park(t)
            return [self._event(t, "hung_up", name)]
        self._write(dw.resume_text(mt))
        self._call = None
        self._leave_surface(t)
        return [self._event(t, "resumed", name)]

    def _on_call_failed(self, t: float, _payload) -> list[SimEvent]:
        return [self._event(t, "call_failed", "no Iridium connection: no log, nothing taken from to-glider")]

    def _on_give_up(self, t: float, _payload) -> None:
        """The call never came: leave the surface as after a call (nothing new to fly)."""
        if self.goto.completed:
            self._park(t)
        else:
            self._leave_surface(t)

    def _park(self, t: float) -> None:
        """Nothing to fly: drift, and call again one interval after this surfacing."""
        self.parked = True
        self._because = "waypoint list completed, holding at the surface [behavior surface_3 start_when = 7.0]"
        t_next = max(self._surfaced_s + self._interval_s, t + 1.0)
        self._drift_segment(t, t_next, ())
        self._schedule(t_next, "surfaced", None)

    def _leave_surface(self, t: float) -> None:
        self.parked = False
        self._schedule(t + self.cfg.surfacing.resume_before_dive_s / 2.0, "final_fix", None)
        self._schedule(self._dive_s, "dive", None)

    def _on_final_fix(self, t: float, _payload) -> None:
        fx, fy = self._noisy(self._x, self._y, self.cfg.gps_noise_m)
        if self._fix is not None:
            x1, y1, t1 = self._fix
            if t > t1:
                self.surf_drift = ((fx - x1) / (t - t1), (fy - y1) / (t - t1))
        self._fix = (fx, fy, t)
        self._dr0 = (fx, fy, t)
        self._true0 = (self._x, self._y)
        self._tw = (0.0, 0.0)
        self._tw_true = (0.0, 0.0)

    # ------------------------------------------------------------------ the dive

    def _on_dive(self, t0: float, _payload) -> list[SimEvent]:
        """Fly the whole dive now (it depends on nothing outside), then schedule its end."""
        dive, sp = self.cfg.dive, self.cfg.surfacing
        self.underwater = True
        self._fixed_since_dive = False
        self.segment_number += 1
        draw = self.draws.dive(dive.horizontal_speed_mps, sp.every_yos)
        # it measures its own speed (depth rate and pitch): dead reckoning and m_avg_speed use it
        self.speed_mps = draw.speed_mps
        climb_from = self._climb_from(draw)
        self._because = (f"every {sp.every_s / 60:.0f} minutes [behavior surface_2 start_when = 9.0]"
                         if sp.every_s is not None else
                         f"yo count {draw.yos} reached [behavior surface_2 start_when = 3.0]")
        planned_climb = climb_from
        # a list completed during the final climb changes nothing: it is climbing already
        flight = fly_dive(
            self.goto, self._dr0, self.estimate, correction=bool(self.cfg.current_correction),
            speed_mps=self.speed_mps, t0=t0, duration_s=dive.underwater_s(climb_from),
            end_after_completion=lambda elapsed: dive.underwater_s(min(elapsed, planned_climb)),
            max_dt_s=MAX_STEP_S, keep_states=True)
        if flight.completed_s is not None and flight.completed_s < climb_from:
            climb_from = flight.completed_s
            self._because = "waypoint list completed [behavior surface_3 start_when = 7.0]"
        # what it commands (and dead-reckons) is its compass heading; what it flies is turned by the error
        wu, wv = _turned(flight.water_u, flight.water_v, draw.compass_error_deg)
        self._set_segment(self._integrate(flight.times, wu, wv))
        twx, twy = self._tw
        flown = _turned(flight.water_dx, flight.water_dy, draw.compass_error_deg)
        ttx, tty = self._tw_true
        self._pending_dive = (flight.goto, (twx + flight.water_dx, twy + flight.water_dy),
                              dive.inflections(flight.duration_s, climb_from),
                              (ttx + flown[0], tty + flown[1]))
        self.dives.append(DiveRecord(
            segment=self.segment_number, start_s=t0, end_s=float(flight.times[-1]), speed_mps=draw.speed_mps,
            compass_error_deg=draw.compass_error_deg, climb_from_s=climb_from, yos=draw.yos))
        for (tm, achieved), snapshot in zip(flight.achieved, flight.states):
            self._schedule(tm, "achieved", (achieved, snapshot))
        self._schedule(float(flight.times[-1]), "surfaced_from_dive", None)
        return [self._event(t0, "dived", f"segment {self.segment_number}")]

    def _on_achieved(self, t: float, payload) -> list[SimEvent]:
        achieved, snapshot = payload
        self.goto = snapshot.copy()
        return self._achieved_events(t, achieved)

    def _climb_from(self, draw: DiveDraw) -> float:
        """Seconds into the dive the final climb starts: the timer or the yo count, as drawn."""
        sp, dive = self.cfg.surfacing, self.cfg.dive
        if sp.every_s is not None:
            return sp.every_s if draw.length_factor == 1.0 else sp.every_s * draw.length_factor
        return dive.climb_start_after_yos(draw.yos)

    def _on_surfaced_from_dive(self, t: float, _payload) -> list[SimEvent]:
        goto, tw, inflections, tw_true = self._pending_dive
        self.goto = goto
        self._tw = tw
        self._tw_true = tw_true
        self.inflections += inflections
        return self._on_surfaced(t, None)

    # ------------------------------------------------------------------ what it prints

    def _dialog_state(self, t: float) -> dw.DialogState:
        b = self.cfg.battery
        fx, fy, tf = self._fix
        flat, flon = self._latlon(fx, fy)
        gps = dw.Fix(flat, flon, tf)
        invalid = None
        if self._invalid is not None:
            ilat, ilon = self._latlon(self._invalid[0], self._invalid[1])
            invalid = dw.Fix(ilat, ilon, self._invalid[2])
        used_frac = self.amphr_used / b.capacity_amphr
        shown = math.floor(t)
        since_fix = shown - tf
        conn = shown - self._call["start_s"]
        sensors = [
            dw.SensorReading("m_avg_speed", "m/s", round(self.speed_mps, 15), round(since_fix + 12.3, 3)),
            dw.SensorReading("m_battery", "volts",
                             b.voltage_v - 1.5 * used_frac - 0.02 + self.rng.gauss(0.0, 0.004), round(1.0 + conn % 13.0, 3)),
            dw.SensorReading("m_coulomb_amphr_total", "amp-hrs", b.coulomb_amphr_total + self.amphr_used, 3.852),
            dw.SensorReading("m_iridium_signal_strength", "nodim", self._call["signal"], round(conn + 4.1, 3)),
            dw.SensorReading("m_leakdetect_voltage", "volts", 2.49996947496948, round(8.0 + conn % 20.0, 3)),
            dw.SensorReading("m_lithium_battery_relative_charge", "%", max(0.0, b.relative_charge_pct - 100.0 * used_frac), 3.886),
            dw.SensorReading("m_tot_num_inflections", "nodim", self.inflections, round(shown - self._surfaced_s, 3)),
            dw.SensorReading("m_vacuum", "inHg", b.vacuum_inhg + self.rng.gauss(0.0, 0.05), round(2.0 + conn % 17.0, 3)),
            dw.SensorReading("u_use_current_correction", "nodim", self.cfg.current_correction, None),
        ]
        lat, lon = self.goto.current_latlon
        sensors += [
            dw.SensorReading("c_wpt_lat", "lat", dw.ddmm_value(lat), round(shown - self.goto.current_since_s, 3)),
            dw.SensorReading("c_wpt_lon", "lon", dw.ddmm_value(lon), round(shown - self.goto.current_since_s, 3)),
        ]
        if self.goto.last_achieved_latlon is not None:
            alat, alon = self.goto.last_achieved_latlon
            age = round(shown - self.goto.last_achieved_s, 3)
            sensors += [dw.SensorReading("x_last_wpt_lat", "lat", dw.ddmm_value(alat), age),
                        dw.SensorReading("x_last_wpt_lon", "lon", dw.ddmm_value(alon), age)]
        if self.estimate is not None:
            vx, vy = self.estimate
            age = round(since_fix + 4.0, 3)
            sensors += [dw.SensorReading(n, "m/s", v, age) for n, v in (
                ("m_water_vx", vx), ("m_water_vy", vy), ("m_final_water_vx", vx), ("m_final_water_vy", vy))]
        if self.surf_drift is not None:
            age = round(since_fix + 4.0, 3)
            sensors += [dw.SensorReading("m_surf_water_vx", "m/s", self.surf_drift[0], age),
                        dw.SensorReading("m_surf_water_vy", "m/s", self.surf_drift[1], age)]
        start = datetime.fromtimestamp(self.mission_start_s, tz=timezone.utc)
        seg = self.segment_number
        return dw.DialogState(
            vehicle=self.name, t_s=t, mission_time_s=t - self.mission_start_s,
            mission_name=self.cfg.mission_name,
            mission_num=f"{self.name}-{start.year}-{start.timetuple().tm_yday:03d}-0-{seg} (0001.{seg:04d})",
            because=self._because, gps=gps, dr=dw.Fix(flat, flon, tf + 0.108), gps_invalid=invalid,
            sensors=tuple(sensors), waypoint=(lat, lon),
            waypoint_range_m=float(distance_m(flat, flon, lat, lon)),
            waypoint_bearing_deg=float(bearing_deg(flat, flon, lat, lon)),
            waypoint_age_s=shown - self.goto.current_since_s,
            time_until_dive_s=self._dive_s - t,
        )


def _turned(u, v, degrees: float):
    """Velocity or displacement (east, north) turned `degrees` clockwise; unchanged (the same objects) at 0."""
    if degrees == 0.0:
        return u, v
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return u * c + v * s, v * c - u * s


class Simulation:
    """Several gliders on one clock."""

    def __init__(self, gliders: list[SimulatedGlider]):
        self.gliders = list(gliders)

    @classmethod
    def from_config(cls, sim, dockserver_root: Path | str) -> "Simulation":
        """From an `engine.gsim.config.SimConfig`; folders are made under `dockserver_root`."""
        return cls([SimulatedGlider(g, start_time_s=sim.start_time_s, seed=sim.seed,
                                    dockserver_root=dockserver_root) for g in sim.gliders])

    def glider(self, name: str) -> SimulatedGlider:
        for g in self.gliders:
            if g.name == name:
                return g
        raise KeyError(name)

    def next_event_time_s(self) -> float:
        return min((g.next_event_time_s() for g in self.gliders), default=math.inf)

    def advance(self, to_time_s: float) -> list[SimEvent]:
        events = []
        for g in self.gliders:
            events.extend(g.advance(to_time_s))
        events.sort(key=lambda e: e.time_s)
        return events

    def run(self, until_s: float, clock, on_events=None) -> None:
        """Play until `until_s` on `clock` (VirtualClock jumps, WallClock sleeps)."""
        while True:
            t = min(self.next_event_time_s(), until_s)
            clock.wait_until(t)
            events = self.advance(t)
            if on_events is not None and events:
                on_events(events)
            if t >= until_s:
                return
