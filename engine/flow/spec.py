"""The flow types of a configuration file (`flow:` sections), one pydantic model per type.

`flow_from_spec(spec, where="flow")` returns the FlowField a mapping describes; anything
wrong raises `engine.errors.ConfigError` listing every problem, one line each, naming
the setting, e.g. `flow.fields[1].major_mps: expected a number, got 'abc'`.

Every mapping has a `type` and only the keys of its model (each key is documented at
its field below, and in the generated table of config/README.md). Positions are
`[lat, lon]` in signed decimal degrees. Bearings are degrees clockwise from true north,
and name the direction the water flows TOWARD. Times (`epoch`) are POSIX seconds or an
ISO-8601 timestamp with a time zone (`2023-03-01T00:00:00Z`).

Adding a flow type: write a `FlowModel` subclass below with `type: Literal["name"]`,
its fields (`Field(default, bounds, description=...)`) and `build()`, and decorate it
with `@flow_type`; the union `FlowSpec`, the key table and the loader pick it up. A
field holding another flow is typed `"FlowSpec"`; a file is `ConfigPath` (resolved
from the configuration file's folder).

Example: the Gray's Reef shelf (31.4 N, 80.9 W; the shelf runs NNE-SSW, along-
shelf bearing ~30/210 degrees; offshore is ESE, bearing ~120). Illustrative
numbers, not a fitted model. An M2 ellipse across the shelf, turning clockwise:
0.2 m/s at the reef, 0.3 m/s 50 km inshore and 0.1 m/s 50 km offshore (scale
+0.01 per km toward bearing 300 = [-0.00866, 0.005]), its phase lag growing
0.2 degree per km offshore ([0.173, -0.1]); plus an along-shelf residual toward
30 degrees: 0.05 m/s everywhere and a 0.10 m/s jet on an axis 30 km offshore,
so 0.15 m/s offshore, about 0.11 m/s at the reef, 0.05 m/s far inshore:

    flow:
      type: sum
      fields:
        - type: tide
          major_mps: 0.2
          minor_mps: -0.05
          major_axis_deg: 300
          epoch: 2023-03-01T00:00:00Z
          reference: [31.4, -80.9]
          amplitude_gradient_per_km: [-0.00866, 0.005]
          phase_gradient_deg_per_km: [0.173, -0.1]
        - type: uniform
          speed_mps: 0.05
          toward_deg: 30
        - type: jet
          center: [31.265, -80.627]
          toward_deg: 30
          peak_mps: 0.10
          width_m: 40000
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, Mapping

from pydantic import Field, PrivateAttr, model_validator

from engine.flow.base import MAX_CURRENT_MPS, FlowField
from engine.flow.tide import M2_PERIOD_S
from engine.schema import (
    ConfigPath, DepthBand, Epoch, Number, Pair, Position, SchemaModel, Text, Whole, check, problem, problems, tagged_union,
)

FLOW_MODELS: dict[str, type["FlowModel"]] = {}

# Bounds every configured current and period shares: a current is at most MAX_CURRENT_MPS
# (a signed one, a component or a signed speed, as fast either way); no tide or flow cycles in
# less than an hour (the shortest overtide, M8, takes 3.1 h): a period of 1e-300 s would turn
# a tide into nothing at all.
_VELOCITY = dict(ge=-MAX_CURRENT_MPS, le=MAX_CURRENT_MPS)
_SPEED = dict(ge=0, le=MAX_CURRENT_MPS)
SHORTEST_PERIOD_S = 3600.0


class FlowModel(SchemaModel):
    """A flow mapping: its `type` picks the model; `build()` makes the FlowField."""

    def build(self) -> FlowField:
        raise NotImplementedError


def flow_type(model: type[FlowModel]) -> type[FlowModel]:
    """Register a flow model under the name in its `type: Literal[...]`."""
    (name,) = model.model_fields["type"].annotation.__args__
    FLOW_MODELS[name] = model
    return model


@flow_type
class UniformFlow(FlowModel):
    """The same current everywhere: give u_mps and v_mps (or u and v), or speed_mps and toward_deg."""

    type: Literal["uniform"]
    u_mps: Number | None = Field(None, **_VELOCITY, description="east component (m/s)")
    v_mps: Number | None = Field(None, **_VELOCITY, description="north component (m/s)")
    u: Number | None = Field(None, **_VELOCITY, description="short form of u_mps")
    v: Number | None = Field(None, **_VELOCITY, description="short form of v_mps")
    speed_mps: Number | None = Field(None, **_SPEED, description="speed (m/s), with toward_deg instead of u/v")
    toward_deg: Number | None = Field(None, description="bearing the water flows toward (degrees true), with speed_mps")

    @model_validator(mode="after")
    def _one_way_of_saying_it(self) -> "UniformFlow":
        found = [((short,), f"the same setting as {long}; give one of them")
                 for long, short in (("u_mps", "u"), ("v_mps", "v"))
                 if getattr(self, long) is not None and getattr(self, short) is not None]
        if found:
            raise problems(found)
        east, north = self._components()
        polar = self.speed_mps is not None or self.toward_deg is not None
        if polar and (east is not None or north is not None):
            raise problem("give either u_mps and v_mps or speed_mps and toward_deg, not both")
        given = {"speed_mps": self.speed_mps, "toward_deg": self.toward_deg} if polar else {"u_mps": east, "v_mps": north}
        missing = [key for key, value in given.items() if value is None]
        if missing:
            raise problems([((key,), "missing (give u_mps and v_mps, or speed_mps and toward_deg)") for key in missing])
        return self

    def _components(self) -> tuple[float | None, float | None]:
        return (self.u_mps if self.u_mps is not None else self.u, self.v_mps if self.v_mps is not None else self.v)

    def build(self) -> FlowField:
        from engine.flow.analytic import Uniform

        if self.speed_mps is not None:
            return Uniform.toward(self.speed_mps, self.toward_deg)
        return Uniform(*self._components())


@flow_type
class TideFlow(FlowModel):
    """A tidal ellipse (engine.flow.tide has the formula)."""

    type: Literal["tide"]
    major_mps: Number = Field(**_SPEED, description="semi-major axis: the peak current (m/s)")
    minor_mps: Number = Field(0.0, description="semi-minor axis (m/s), |minor| <= major_mps: > 0 turns "
                                               "counterclockwise, < 0 clockwise, 0 rectilinear")
    major_axis_deg: Number = Field(0.0, description="bearing of the major axis: where the current flows at phase 0")
    phase_deg: Number = Field(0.0, description="phase lag (degrees) at reference")
    period_s: Number = Field(M2_PERIOD_S, ge=SHORTEST_PERIOD_S, description="tidal period (s); the default is M2 "
                                                                             "(12.42 h)")
    epoch: Epoch = Field(0.0, description="when the phase angle is zero, before the lag (default 1970-01-01)")
    reference: Position | None = Field(None, description="the point the gradients are measured from; "
                                                         "required with gradients")
    amplitude_gradient_per_km: Pair = Field((0.0, 0.0), description="fractional change of both axes per km east "
                                                                    "and north of reference (scale never below 0)")
    phase_gradient_deg_per_km: Pair = Field((0.0, 0.0), description="change of the phase lag (degrees) per km "
                                                                    "east and north of reference")

    @model_validator(mode="after")
    def _consistent(self) -> "TideFlow":
        found = []
        if abs(self.minor_mps) > self.major_mps:
            found.append((("minor_mps",), f"|minor| must not exceed major_mps ({self.major_mps:g}), got {self.minor_mps:g}"))
        if self.reference is None and (any(self.amplitude_gradient_per_km) or any(self.phase_gradient_deg_per_km)):
            found.append((("reference",), "missing (the tide's gradients are measured from it)"))
        if found:
            raise problems(found)
        return self

    def build(self) -> FlowField:
        from engine.flow.tide import Tide

        return Tide(
            major_mps=self.major_mps, minor_mps=self.minor_mps, major_axis_deg=self.major_axis_deg,
            phase_deg=self.phase_deg, period_s=self.period_s, epoch_s=self.epoch, reference=self.reference,
            amplitude_gradient_per_km=self.amplitude_gradient_per_km,
            phase_gradient_deg_per_km=self.phase_gradient_deg_per_km,
        )


@flow_type
class JetFlow(FlowModel):
    """A straight jet: speed peak·sech²(d/width) or peak·exp(-(d/width)²) at d metres from its axis."""

    type: Literal["jet"]
    center: Position = Field(description="a point on the jet's axis")
    toward_deg: Number = Field(description="bearing the jet flows toward (degrees true)")
    peak_mps: Number = Field(**_VELOCITY, description="speed on the axis (m/s); < 0 flows the other way")
    width_m: Number = Field(gt=0, description="width scale of the profile (m)")
    profile: Literal["sech2", "gaussian"] = Field("sech2", description="shape across the jet")

    def build(self) -> FlowField:
        from engine.flow.analytic import Jet

        return Jet(center=self.center, toward_deg=self.toward_deg, peak_mps=self.peak_mps, width_m=self.width_m,
                   profile=self.profile)


@flow_type
class RankineVortexFlow(FlowModel):
    """An eddy: solid-body rotation in the core, speed falling as 1/r outside."""

    type: Literal["rankine_vortex"]
    center: Position = Field(description="the eddy's centre")
    core_radius_m: Number = Field(gt=0, description="radius of the core, where the speed peaks (m)")
    max_speed_mps: Number = Field(**_SPEED, description="speed at core_radius_m (m/s)")
    rotation: Literal["counterclockwise", "clockwise"] = Field("counterclockwise", description="sense of rotation")

    def build(self) -> FlowField:
        from engine.flow.analytic import RankineVortex

        return RankineVortex(center=self.center, core_radius_m=self.core_radius_m, max_speed_mps=self.max_speed_mps,
                             clockwise=self.rotation == "clockwise")


class BoxFields(SchemaModel):
    """A lat/lon box: a bounded flow's domain, a forecast's deployment region."""

    lat_min: Number = Field(ge=-90, le=90, description="south edge of the box (degrees)")
    lat_max: Number = Field(ge=-90, le=90, description="north edge of the box, > lat_min")
    lon_min: Number = Field(ge=-180, le=180, description="west edge of the box (degrees)")
    lon_max: Number = Field(ge=-180, le=180, description="east edge of the box, > lon_min")

    @model_validator(mode="after")
    def _box_not_empty(self):
        found = [((top,), f"must be greater than {low} ({getattr(self, low):g}), got {getattr(self, top):g}")
                 for low, top in (("lat_min", "lat_max"), ("lon_min", "lon_max"))
                 if not getattr(self, low) < getattr(self, top)]
        if found:
            raise problems(found)
        return self

    @property
    def box(self) -> tuple[float, float, float, float]:
        return self.lat_min, self.lat_max, self.lon_min, self.lon_max


class _Box(BoxFields, FlowModel):
    pass


@flow_type
class DoubleGyreFlow(_Box):
    """The classic time-periodic double gyre in a lat/lon box; OUTSIDE beyond it."""

    type: Literal["double_gyre"]
    speed_mps: Number = Field(**_VELOCITY, description="peak east-west speed (m/s)")
    epsilon: Number = Field(0.25, ge=0, le=0.5, description="wobble of the dividing line")
    period_s: Number = Field(M2_PERIOD_S, ge=SHORTEST_PERIOD_S, description="period of the wobble (s); the "
                                                                             "default is M2")
    epoch: Epoch = Field(0.0, description="when the wobble's phase is zero (default 1970-01-01)")

    def build(self) -> FlowField:
        from engine.flow.analytic import DoubleGyre

        return DoubleGyre(*self.box, speed_mps=self.speed_mps, epsilon=self.epsilon, period_s=self.period_s,
                          epoch_s=self.epoch)


@flow_type
class SumFlow(FlowModel):
    """The sum of the velocities of `fields`; a point's status is the worst of its parts."""

    type: Literal["sum"]
    fields: list["FlowSpec"] = Field(min_length=1, description="the flows to add (a list of flow mappings)")

    def build(self) -> FlowField:
        from engine.flow.analytic import Sum

        return Sum(tuple(f.build() for f in self.fields))


@flow_type
class LateFlow(FlowModel):
    """`field` running `hours` late (its value at t is the field's at t - hours): a forecast whose timing is off,
    for a simulated mission's forecast built from its true ocean."""

    type: Literal["late"]
    field: "FlowSpec" = Field(description="the flow that runs late (a flow mapping)")
    hours: Number = Field(ge=-24 * 30, le=24 * 30, description="how late (h; negative: early)")

    def build(self) -> FlowField:
        from engine.flow.analytic import Late

        return Late(self.field.build(), self.hours * 3600.0)


@flow_type
class TidalStreamFlow(FlowModel):
    """`field`'s current flooding and ebbing with the tide: its value times cos(2π(t − epoch)/period − phase)
    (a jet through a strait that turns with the tide, slack where `field` is still)."""

    type: Literal["tidal_stream"]
    field: "FlowSpec" = Field(description="the stream at full flood, phase 0 (a flow mapping, e.g. a jet)")
    period_s: Number = Field(M2_PERIOD_S, ge=SHORTEST_PERIOD_S, description="tidal period (s); the default is M2 "
                                                                             "(12.42 h)")
    epoch: Epoch = Field(0.0, description="when the phase angle is zero, before the lag (default 1970-01-01)")
    phase_deg: Number = Field(0.0, description="phase lag (degrees): full flood phase_deg / 360 periods after epoch")

    def build(self) -> FlowField:
        from engine.flow.tide import TidalStream

        return TidalStream(self.field.build(), self.period_s, self.epoch, self.phase_deg)


@flow_type
class BoundedFlow(_Box):
    """`field` inside a lat/lon box, OUTSIDE beyond it."""

    type: Literal["bounded"]
    field: "FlowSpec" = Field(description="the flow inside the box (a flow mapping)")

    def build(self) -> FlowField:
        from engine.flow.analytic import Bounded

        return Bounded(self.field.build(), *self.box)


class Region(BoxFields):
    """The deployment region: a forecast is cropped to it before anything is indexed."""


class _ForecastFiles(FlowModel):
    """Forecast files, or a folder watched for new forecast cycles (engine.flow.folder)."""

    files: list[ConfigPath] | None = Field(None, min_length=1, description="the forecast files (cycles of "
                                           "one model on one mesh or grid, joined in time: the newest issued "
                                           "wins where they overlap); or give folder")
    folder: ConfigPath | None = Field(None, description="a folder the engine watches: each plan uses the newest "
                                                        "cycles in it, picked up without a restart")
    pattern: Text = Field("*.nc", description="which files of folder are forecasts (a glob)")
    max_cycles: Whole = Field(4, ge=1, le=100, description="how many of folder's newest files are joined")
    region: Region | None = Field(None, description="crop to this lat/lon box (lat_min, lat_max, lon_min, "
                                                    "lon_max) before indexing; default the whole file")
    max_frames_in_memory: Whole = Field(64, ge=2, le=100_000, description="time records kept in memory; the "
                                                                          "others are read when needed")
    _field: Any = PrivateAttr(None)
    _kind = "auto"

    @model_validator(mode="after")
    def _files_or_folder(self):
        demo = getattr(self, "demo", None)
        if demo is not None:
            if not self.files or len(self.files) != 1:
                raise problem("with demo, give files: [one file], the demo ocean written there", at=("files",))
            try:
                demo.write(self.files[0])
            except (OSError, ValueError) as exc:
                raise problem(f"{self.files[0]}: cannot write the demo ocean there ({exc})", at=("files",)) from None
        if (self.files is None) == (self.folder is None):
            raise problem("give either files (a list) or folder, not both" if self.files else
                          "missing: give files (a list of forecast files) or folder (watched for new cycles)")
        if self.folder is not None:
            if not self.folder.is_dir():
                raise problem(f"{self.folder}: no such folder", at=("folder",))
            return self
        missing = [(("files", i), f"{p}: no such file") for i, p in enumerate(self.files) if not p.is_file()]
        if missing:
            raise problems(missing)
        from engine.flow.forecast import ForecastError

        try:
            self._field = self._read(self.files)
        except ForecastError as exc:
            message = str(exc)
            at = next((("files", i) for i, p in enumerate(self.files) if message.startswith(f"{p}:")), ("files",))
            raise problem(message, at=("region",) if "the region" in message else at) from None
        return self

    def _read(self, paths: list[Path]):
        from engine.flow.ncfile_forecast import read_forecast

        region = self.region.box if self.region is not None else None
        return read_forecast(paths, region, kind=self._kind, max_frames=self.max_frames_in_memory)

    def build(self) -> FlowField:
        if self.folder is not None:
            from engine.flow.folder import ForecastFolder

            return ForecastFolder(self.folder, self.pattern, self._read, max_cycles=self.max_cycles)
        return self._field if self._field is not None else self._read(self.files)


class DemoOcean(SchemaModel):
    """The Gray's Reef demo ocean (engine.flow.demo_ocean): an ADCIRC fort.64.nc written from a known flow."""

    flow: "FlowSpec" = Field(description="the flow sampled at the mesh nodes (what this demo ADCIRC knows)")
    start: Epoch = Field(description="the first record (and the forecast's issue time)")
    hours: Number = Field(264.0, gt=0, le=24 * 60, description="hours of records")
    step_min: Number = Field(30.0, ge=1, le=180, description="minutes between records")
    coast_spacing_km: Number = Field(1.0, ge=0.05, le=50, description="mesh node spacing at the coast (km)")

    def write(self, path: Path) -> bool:
        from engine.utc import from_epoch_s
        from engine.flow.demo_ocean import ensure_demo_file

        key = self.model_dump(mode="json", warnings=False)
        return ensure_demo_file(path, key, self.flow.build(), from_epoch_s(self.start), self.hours,
                                self.step_min * 60.0, self.coast_spacing_km)


@flow_type
class AdcircFlow(_ForecastFiles):
    """ADCIRC depth-averaged currents (fort.64.nc, a hotstart fort.67/68.nc, or UGRID post-processed
    files); geographic meshes only. Outside the forecast's time span there is no value."""

    type: Literal["adcirc"]
    demo: DemoOcean | None = Field(None, description="write the demo ocean into files[0] first, unless it is "
                                   "there already from the same settings (the shipped simulations use it)")
    _kind = "adcirc"


@flow_type
class GridFlow(_ForecastFiles):
    """Currents on a regular lon/lat grid: HF-radar totals or gridded model output (CF conventions)."""

    type: Literal["grid"]
    _kind = "grid"


class ErddapSource(SchemaModel):
    """An ERDDAP griddap dataset (served over OPeNDAP at <server>/griddap/<dataset_id>)."""

    server: Text = Field(description="the ERDDAP server's address, e.g. https://example.org/erddap")
    dataset_id: Text = Field(description="the griddap dataset's id")


class OceanSource(SchemaModel):
    """Where the model is fetched from: an OPeNDAP address or an ERDDAP dataset (give one)."""

    opendap: Text | None = Field(None, description="the dataset's OPeNDAP address (THREDDS, Hyrax, ...)")
    erddap: ErddapSource | None = Field(None, description="an ERDDAP griddap dataset: server and dataset_id")

    @model_validator(mode="after")
    def _one(self):
        if (self.opendap is None) == (self.erddap is None):
            raise problem("give either opendap (an address) or erddap (server and dataset_id)")
        return self

    @property
    def url(self) -> str:
        from engine.flow.fetch import erddap_url

        return self.opendap if self.opendap is not None else erddap_url(self.erddap.server, self.erddap.dataset_id)


@flow_type
class OceanModelFlow(_ForecastFiles):
    """A 3-D ocean model (CMEMS, HYCOM/GOFS, RTOFS, MOM6 on z-levels; ROMS on s-levels; FVCOM on sigma
    layers: engine.flow.ocean_model) averaged over the depths the glider flies: the mean of the profile
    between depth_m's top and the smaller of its bottom and the local water depth."""

    type: Literal["ocean_model"]
    depth_m: DepthBand | None = Field(None, description="[top, bottom]: the depths averaged over (m below the "
                                      "surface); default the glider's dive depths (glider.dive_depths_m; a "
                                      "simulated glider's true ocean: 0 to its dive.max_depth_m), else 0-1000 m")
    source: OceanSource | None = Field(None, description="fetch the model into folder on a schedule (the region "
                                       "and the next forecast_days), one local file per cycle: planning reads "
                                       "only the local files; needs folder and region")
    refresh_h: Number = Field(6.0, gt=0, le=24 * 7, description="how often source is fetched (h)")
    forecast_days: Number = Field(2.0, gt=0, le=16, description="how many days ahead of now each fetch takes")
    _kind = "ocean_model"

    @model_validator(mode="after")
    def _fetch_needs_a_folder_and_region(self):
        if self.source is not None:
            missing = [((key,), "missing (a fetched model is written into folder, cropped to region)")
                       for key in ("folder", "region") if getattr(self, key) is None]
            if missing:
                raise problems(missing)
        return self

    def build(self) -> FlowField:
        if self.source is None:
            return super().build()
        from engine.flow.fetch import FetchedForecastFolder

        return FetchedForecastFolder(self.folder, self.pattern, self._read, max_cycles=self.max_cycles,
                                     url=self.source.url, region=self.region.box, days=self.forecast_days,
                                     refresh_s=self.refresh_h * 3600.0)

    def _read(self, paths: list[Path]):
        from engine.flow.ocean_model import DEFAULT_BAND_M, read_ocean_model

        region = self.region.box if self.region is not None else None
        return read_ocean_model(paths, region, depth_m=self.depth_m or DEFAULT_BAND_M,
                                max_frames=self.max_frames_in_memory)


def with_dive_depths(spec: Any, band: tuple[float, float]) -> Any:
    """The flow mapping with `depth_m: band` in every ocean_model that gives none (the glider's dive depths)."""
    if isinstance(spec, Mapping):
        out = {k: with_dive_depths(v, band) for k, v in spec.items()}
        if spec.get("type") == "ocean_model" and spec.get("depth_m") is None:
            out["depth_m"] = list(band)
        return out
    if isinstance(spec, list):
        return [with_dive_depths(x, band) for x in spec]
    return spec


@flow_type
class GliADCIRCFlow(FlowModel):
    """GliADCIRC (engine.flow.gliadcirc): `model` plus the low-frequency part of (the glider's dive-averaged
    current estimate - `model` averaged over the same dive), and the M2 part once enough dives are in,
    learned at each surfacing by the engine."""

    type: Literal["gliadcirc"]
    model: "FlowSpec" = Field(description="the forecast to correct (any flow mapping: adcirc, an analytic field)")
    window_h: Number = Field(12.42, gt=0, le=24 * 30, description="the low-pass: the mean of the residuals of "
                             "the dives that ended within this many hours (default one M2 period: a tide's "
                             "phase error averages out rather than being chased)")
    decay_h: Number = Field(48.0, gt=0, le=24 * 365, description="how fast the correction fades ahead of the "
                            "last estimate (e-folding time, h)")
    tide_fit_h: Number | None = Field(37.26, gt=0, le=24 * 30, description="with 6 or more dives over this many "
                                      "hours (spanning an M2 period), the residuals are fitted as a steady part "
                                      "plus an M2 harmonic, which learns a tide's phase or amplitude error; null: "
                                      "the window's mean only")
    outlier_mps: Number = Field(0.25, gt=0, le=5, description="a dive's residual this far from the correction "
                                "so far is an outlier, not used (unless the next dive agrees with it)")
    max_estimate_mps: Number = Field(1.5, gt=0, le=10, description="a glider estimate faster than this is "
                                     "not used")
    local_km: Number | None = Field(2.5, gt=0, le=500, description="the correction's local part: what the fit "
                                    "leaves of the dives' residuals, mapped to a point by the dives that ran within "
                                    "about this distance of it (a jet or an eddy the forecast lacks), used as far as "
                                    "the dives of other passes foretell it; null: the correction is the same "
                                    "everywhere")
    local_window_h: Number = Field(72.0, gt=0, le=24 * 30, description="the local part uses the dives that ended "
                                   "within this many hours")

    def build(self) -> FlowField:
        from engine.flow.gliadcirc import GliADCIRC

        return GliADCIRC(self.model.build(), window_h=self.window_h, decay_h=self.decay_h,
                         outlier_mps=self.outlier_mps, max_estimate_mps=self.max_estimate_mps,
                         tide_fit_h=self.tide_fit_h, local_km=self.local_km, local_window_h=self.local_window_h)


# The union of every registered type, chosen by `type:`; built after the last @flow_type.
FlowSpec = tagged_union(tuple(FLOW_MODELS.values()), "flow")
for _model in (DemoOcean, *FLOW_MODELS.values()):
    _model.model_rebuild()
FLOW_TYPES = tuple(FLOW_MODELS)


def analytic_twin(spec: Any) -> Any:
    """The same flow spec with every demo ADCIRC file (`type: adcirc` with `demo:`) replaced by the flow it
    is written from: the shipped simulations' oceans without the file, for speed baselines and fast tests."""
    if isinstance(spec, Mapping):
        if spec.get("type") == "adcirc" and isinstance(spec.get("demo"), Mapping):
            return analytic_twin(spec["demo"]["flow"])
        return {k: analytic_twin(v) for k, v in spec.items()}
    if isinstance(spec, (list, tuple)):
        return [analytic_twin(x) for x in spec]
    return spec


def flow_from_spec(spec: Mapping[str, Any], where: str = "flow", *, base_dir=None) -> FlowField:
    """The flow field a mapping describes; ConfigError lists every problem, each prefixed by `where`."""
    model = check(FlowSpec, spec, where=where, context={"base_dir": base_dir} if base_dir is not None else None)
    return model.build()
