"""The simulator's runtime objects, built from the `simulation:` section (engine.settings.simulation).

`load_sim_config(path)` reads only `simulation:` (other top-level keys belong to the
engine); `parse_simulation(mapping)` validates a mapping built in code. Every problem
is listed, one line each: `config/x.yaml:52: simulation.gliders[0].dive.vertical_speed_mps: must be > 0, got 0`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from datetime import datetime
from pathlib import Path
from typing import Any

from engine.errors import ConfigError
from engine.glider.goto_list import WaypointList
from engine.gsim.imperfections import Imperfections
from engine.gsim.kinematics import DiveProfile
from engine.schema import check, read_yaml
from engine.settings.bounds import FIRST_DIALOG_S
from engine.settings.simulation import SimulationSettings


# ---------------------------------------------------------------------------- runtime objects


@dataclass(frozen=True)
class SurfacingPlan:
    """When the glider surfaces and what it does up there (seconds)."""

    every_s: float | None
    every_yos: int | None
    surface_time_s: float = 720.0
    gps_fix_delay_s: float = 30.0
    call_delay_s: float = 40.0
    printout_cycle_s: float = 60.0
    pickup_before_dive_s: float = 180.0
    resume_before_dive_s: float = 60.0
    start_with_surfacing: bool = True

    FIRST_DIALOG_S = FIRST_DIALOG_S


@dataclass(frozen=True)
class Battery:
    voltage_v: float = 15.0
    coulomb_amphr_total: float = 0.0
    relative_charge_pct: float = 100.0
    capacity_amphr: float = 780.0
    dive_current_a: float = 0.1
    surface_current_a: float = 0.6
    vacuum_inhg: float = 8.0


@dataclass(frozen=True)
class GliderSim:
    """One simulated glider, validated."""

    name: str
    start_lat: float
    start_lon: float
    dive: DiveProfile
    surfacing: SurfacingPlan
    goto: WaypointList
    flow: Any                       # engine.flow.base.FlowField: the truth
    flow_spec: Any = None
    gps_noise_m: float = 5.0
    current_correction: int = 1     # u_use_current_correction
    battery: Battery = Battery()
    mission_name: str = "genios.mi"
    imperfections: Imperfections = Imperfections()   # all zero: the engine model's exact twin


@dataclass(frozen=True)
class SimConfig:
    seed: int
    start_time: datetime            # aware UTC
    gliders: tuple[GliderSim, ...]
    speedup: float = 1.0            # simulated seconds per wall second when flown beside a live engine

    @property
    def start_time_s(self) -> float:
        return self.start_time.timestamp()

    def glider(self, name: str) -> GliderSim:
        for g in self.gliders:
            if g.name == name:
                return g
        raise KeyError(name)

    def twin(self) -> "SimConfig":
        """The same simulation with every glider the engine model's exact twin (imperfections off)."""
        return replace(self, gliders=tuple(replace(g, imperfections=Imperfections()) for g in self.gliders))


# ---------------------------------------------------------------------------- entry points


def load_sim_config(path: Path | str) -> SimConfig:
    """Read the `simulation:` section of a YAML file (other top-level keys are ignored)."""
    doc = read_yaml(path)
    if "simulation" not in doc.data:
        raise ConfigError(f"{path}: simulation: missing (the file has no simulation section)")
    section = doc.data["simulation"]
    model = check(SimulationSettings, section, doc=doc, at=("simulation",),
                  context={"base_dir": Path(path).resolve().parent})
    return model.build(section)


def parse_simulation(section: Any, where: str = "simulation", source: str = "", *, base_dir=None) -> SimConfig:
    """Validate a `simulation:` mapping built in code; ConfigError lists every problem, one line each."""
    model = check(SimulationSettings, section, source=source, where=where,
                  context={"base_dir": base_dir} if base_dir is not None else None)
    return model.build(section, where)
