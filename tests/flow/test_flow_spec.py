"""Flow configuration: every documented key builds the field it says, and mistakes name the setting."""
import re
import textwrap
from datetime import datetime, timezone

import numpy as np
import pytest
import yaml

import engine.flow.spec as spec_module
from engine.errors import ConfigError
from engine.flow.tide import M2_PERIOD_S, Tide
from engine.flow.analytic import Bounded, DoubleGyre, Jet, RankineVortex, Sum, Uniform
from engine.flow.spec import flow_from_spec
from engine.geo import destination

REEF = (31.4, -80.9)
T0 = datetime(2023, 3, 1, tzinfo=timezone.utc).timestamp()


def load(text):
    return yaml.safe_load(textwrap.dedent(text))


def same_velocity(a, b):
    rng = np.random.default_rng(3)
    lat, lon = rng.uniform(31.0, 31.6, 25), rng.uniform(-81.0, -80.0, 25)
    t = T0 + rng.uniform(0, 86400.0, 25)
    sa, sb = a.velocity(lat, lon, t), b.velocity(lat, lon, t)
    return (np.array_equal(sa.status, sb.status)
            and np.allclose(sa.u, sb.u, equal_nan=True) and np.allclose(sa.v, sb.v, equal_nan=True))


@pytest.mark.parametrize("text, expected", [
    ("{type: uniform, u_mps: 0.1, v_mps: 0}", Uniform(0.1, 0.0)),
    ("{type: uniform, u: 0.1, v: -0.2}", Uniform(0.1, -0.2)),
    ("{type: uniform, speed_mps: 0.1, toward_deg: 30}", Uniform.toward(0.1, 30.0)),
    ("""
     type: tide
     major_mps: 0.25
     minor_mps: -0.05
     major_axis_deg: 300
     phase_deg: 20
     period_s: 43200
     epoch: 2023-03-01T00:00:00Z
     reference: [31.4, -80.9]
     amplitude_gradient_per_km: [-0.008, 0.005]
     phase_gradient_deg_per_km: [0.2, -0.1]
     """,
     Tide(0.25, -0.05, 300.0, 20.0, 43200.0, T0, REEF, (-0.008, 0.005), (0.2, -0.1))),
    ("{type: tide, major_mps: 0.2, epoch: '2023-03-01T00:00:00+00:00'}", Tide(0.2, epoch_s=T0)),
    (f"{{type: tide, major_mps: 0.2, epoch: {T0}}}", Tide(0.2, epoch_s=T0)),
    ("{type: jet, center: [31.4, -80.9], toward_deg: 30, peak_mps: 0.7, width_m: 6000, profile: gaussian}",
     Jet(REEF, 30.0, 0.7, 6000.0, "gaussian")),
    ("{type: rankine_vortex, center: [31.3, -80.5], core_radius_m: 4000, max_speed_mps: 0.4, rotation: clockwise}",
     RankineVortex((31.3, -80.5), 4000.0, 0.4, clockwise=True)),
    ("{type: double_gyre, lat_min: 31, lat_max: 31.5, lon_min: -81, lon_max: -80, speed_mps: 0.2,"
     " epsilon: 0.1, period_s: 36000, epoch: 2023-03-01T00:00:00Z}",
     DoubleGyre(31.0, 31.5, -81.0, -80.0, 0.2, 0.1, 36000.0, T0)),
    ("""
     type: sum
     fields:
       - {type: uniform, u_mps: 0.05, v_mps: 0.02}
       - type: bounded
         lat_min: 31.1
         lat_max: 31.4
         lon_min: -80.8
         lon_max: -80.2
         field: {type: rankine_vortex, center: [31.3, -80.5], core_radius_m: 4000, max_speed_mps: 0.4}
     """,
     Sum((Uniform(0.05, 0.02), Bounded(RankineVortex((31.3, -80.5), 4000.0, 0.4), 31.1, 31.4, -80.8, -80.2)))),
])
def test_spec_builds_the_field_it_describes(text, expected):
    built = flow_from_spec(load(text))
    assert built == expected
    assert same_velocity(built, expected)


def test_defaults_are_an_m2_rectilinear_tide_and_a_sech2_jet():
    tide = flow_from_spec({"type": "tide", "major_mps": 0.2})
    assert tide == Tide(0.2, 0.0, 0.0, 0.0, M2_PERIOD_S, 0.0)
    jet = flow_from_spec({"type": "jet", "center": [31.4, -80.9], "toward_deg": 30, "peak_mps": 0.7, "width_m": 6000})
    assert jet.profile == "sech2"


def docstring_example():
    block = spec_module.__doc__.split("    flow:\n", 1)[1]
    return yaml.safe_load(textwrap.dedent("    flow:\n" + block))["flow"]


def test_the_documented_grays_reef_example_has_the_numbers_it_claims():
    field = flow_from_spec(docstring_example())
    tide, uniform, jet = field.fields
    t = tide.epoch_s + np.linspace(0, M2_PERIOD_S, 721)

    def tide_peak(bearing, range_m):
        lat, lon = destination(*REEF, bearing, range_m)
        s = tide.velocity(lat, lon, t)
        return float(np.hypot(s.u, s.v).max())

    assert tide_peak(0.0, 0.0) == pytest.approx(0.2, abs=1e-3)
    assert tide_peak(300.0, 50_000.0) == pytest.approx(0.3, abs=3e-3)  # inshore
    assert tide_peak(120.0, 50_000.0) == pytest.approx(0.1, abs=3e-3)  # offshore
    s = tide.velocity(*REEF, t)
    assert np.all(s.u[:-1] * s.v[1:] - s.v[:-1] * s.u[1:] < 0)  # turning clockwise, as documented

    def residual(bearing, range_m):
        lat, lon = destination(*REEF, bearing, range_m)
        s = Sum((uniform, jet)).velocity(lat, lon, T0)
        return float(np.hypot(s.u, s.v)), float(np.degrees(np.arctan2(s.u, s.v)) % 360)

    offshore, reef, inshore = residual(120.0, 30_000.0), residual(0.0, 0.0), residual(300.0, 150_000.0)
    assert offshore[0] == pytest.approx(0.15, abs=2e-3)
    assert reef[0] == pytest.approx(0.11, abs=0.01)
    assert inshore[0] == pytest.approx(0.05, abs=2e-3)
    assert all(direction == pytest.approx(30.0, abs=0.5) for _, direction in (offshore, reef, inshore))


JET = {"type": "jet", "center": [31.4, -80.9], "toward_deg": 30, "peak_mps": 1, "width_m": 6000}
GYRE = {"type": "double_gyre", "lat_min": 31, "lat_max": 31.5, "lon_min": -81, "lon_max": -80, "speed_mps": 0.2}
TYPES = "uniform, tide, jet, rankine_vortex, double_gyre, sum, late, tidal_stream, bounded, adcirc, grid, ocean_model, gliadcirc"


@pytest.mark.parametrize("spec, expected", [
    ({"type": "sum", "fields": [{"type": "uniform", "u_mps": 0.1, "v_mps": 0},
                                {"type": "tide", "major_mps": "abc"}]},
     ["flow.fields[1].major_mps: expected a number, got 'abc'"]),
    ({"type": "tidal", "major_mps": 0.2}, [f"flow.type: unknown flow type 'tidal' (expected one of: {TYPES})"]),
    ({"major_mps": 0.2}, [f"flow.type: missing (one of: {TYPES})"]),
    ({"type": ["tide"]}, [f"flow.type: unknown flow type ['tide'] (expected one of: {TYPES})"]),
    ("tide", ["flow: expected a mapping with a 'type', got 'tide'"]),
    ({"type": "tide", "major_mps": 0.2, "amplitude_mps": 0.3}, ["flow.amplitude_mps: unknown setting (a typo?)"]),
    ({**JET, "peak_mps": None}, ["flow.peak_mps: expected a number, got nothing"]),
    ({k: v for k, v in JET.items() if k != "peak_mps"}, ["flow.peak_mps: missing (required)"]),
    ({**JET, "center": [31.4]}, ["flow.center: expected [lat, lon] in decimal degrees, got [31.4]"]),
    ({**JET, "center": [31.4, "x"]}, ["flow.center[1]: expected a number, got 'x'"]),
    ({**JET, "center": [95, -80.9]}, ["flow.center[0]: latitude must be within -90..90, got 95"]),
    ({**JET, "center": [95, 200]}, ["flow.center[0]: latitude must be within -90..90, got 95",
                                    "flow.center[1]: longitude must be within -180..180, got 200"]),
    ({**JET, "width_m": 0}, ["flow.width_m: must be > 0, got 0"]),
    ({**JET, "profile": "tanh"}, ["flow.profile: must be one of sech2, gaussian, got 'tanh'"]),
    ({"type": "uniform", "u_mps": True, "v_mps": 0}, ["flow.u_mps: expected a number, got true"]),
    ({"type": "uniform", "u_mps": "0.1", "v_mps": 0}, ["flow.u_mps: expected a number, got '0.1'"]),
    ({"type": "uniform", "u_mps": float("nan"), "v_mps": 0}, ["flow.u_mps: expected a finite number, got nan"]),
    ({"type": "uniform", "u_mps": 0.1, "speed_mps": 0.2, "toward_deg": 3},
     ["flow: give either u_mps and v_mps or speed_mps and toward_deg, not both"]),
    ({"type": "uniform", "speed_mps": -0.2, "toward_deg": 3}, ["flow.speed_mps: must be >= 0, got -0.2"]),
    ({"type": "uniform", "u": 0.1, "u_mps": 0.1, "v": 0}, ["flow.u: the same setting as u_mps; give one of them"]),
    ({"type": "uniform", "u": 0.1}, ["flow.v_mps: missing (give u_mps and v_mps, or speed_mps and toward_deg)"]),
    ({"type": "uniform", "speed_mps": 0.1}, ["flow.toward_deg: missing (give u_mps and v_mps, or speed_mps and toward_deg)"]),
    ({"type": "uniform", "v": 0.1, "toward_deg": 3, "speed_mps": 0.1},
     ["flow: give either u_mps and v_mps or speed_mps and toward_deg, not both"]),
    ({"type": "tide", "major_mps": 0.2, "minor_mps": 0.3}, ["flow.minor_mps: |minor| must not exceed major_mps (0.2), got 0.3"]),
    ({"type": "tide", "major_mps": 0.2, "amplitude_gradient_per_km": [0.01, 0]},
     ["flow.reference: missing (the tide's gradients are measured from it)"]),
    ({"type": "tide", "major_mps": 0.2, "amplitude_gradient_per_km": [0.01]},
     ["flow.amplitude_gradient_per_km: expected a list of two numbers [east, north], got [0.01]"]),
    ({"type": "tide", "major_mps": 0.2, "epoch": "yesterday"},
     ["flow.epoch: expected POSIX seconds or an ISO-8601 time like 2023-03-01T00:00:00Z, got 'yesterday'"]),
    ({"type": "tide", "major_mps": 0.2, "epoch": datetime(2023, 3, 1)},
     ["flow.epoch: time 2023-03-01T00:00:00 has no time zone (add Z for UTC)"]),
    ({"type": "tide", "major_mps": 0.2, "period_s": -5}, ["flow.period_s: must be >= 3600, got -5"]),
    ({"type": "rankine_vortex", "center": [31.3, -80.5], "core_radius_m": 4000, "max_speed_mps": 0.4,
      "rotation": "widdershins"}, ["flow.rotation: must be one of counterclockwise, clockwise, got 'widdershins'"]),
    ({**GYRE, "lat_min": 31.5, "lat_max": 31}, ["flow.lat_max: must be greater than lat_min (31.5), got 31"]),
    ({**GYRE, "lat_min": 31.5, "lat_max": 31, "lon_min": -79},
     ["flow.lat_max: must be greater than lat_min (31.5), got 31",
      "flow.lon_max: must be greater than lon_min (-79), got -80"]),
    ({**GYRE, "epsilon": 0.9}, ["flow.epsilon: must be <= 0.5, got 0.9"]),
    ({"type": "sum", "fields": []}, ["flow.fields: needs at least 1 item, got 0"]),
    ({"type": "sum", "fields": [{"type": "uniform", "u_mps": 0, "v_mps": 0}, [1, 2]]},
     ["flow.fields[1]: expected a mapping with a 'type', got [1, 2]"]),
    ({"type": "bounded", "lat_min": 31, "lat_max": 31.5, "lon_min": -81, "lon_max": -80,
      "field": {k: v for k, v in {**JET, "width": 6000}.items() if k != "width_m"}},
     ["flow.field.width_m: missing (required)", "flow.field.width: unknown setting (a typo?)"]),
])
def test_mistakes_are_lines_naming_the_setting(spec, expected):
    with pytest.raises(ConfigError) as info:
        flow_from_spec(spec)
    assert str(info.value).splitlines() == expected


def test_four_mistakes_in_a_sum_are_four_lines():
    spec = {"type": "sum", "fields": [
        {"type": "uniform", "u": "fast", "v": 0},
        {"type": "tide", "major_mps": 0.2, "minor_mps": 0.5},
        {**JET, "width_m": -1},
        {"type": "bounded", "lat_min": 31, "lat_max": 31.5, "lon_min": -81, "lon_max": -80,
         "field": {"type": "tidal"}},
    ]}
    with pytest.raises(ConfigError) as info:
        flow_from_spec(spec)
    assert str(info.value).splitlines() == [
        "flow.fields[0].u: expected a number, got 'fast'",
        "flow.fields[1].minor_mps: |minor| must not exceed major_mps (0.2), got 0.5",
        "flow.fields[2].width_m: must be > 0, got -1",
        f"flow.fields[3].field.type: unknown flow type 'tidal' (expected one of: {TYPES})",
    ]


def test_the_caller_chooses_the_path_prefix():
    with pytest.raises(ConfigError, match=re.escape("config.yaml: gliders[0].flow.u_mps: missing")):
        flow_from_spec({"type": "uniform", "v_mps": 0}, where="config.yaml: gliders[0].flow")


def test_every_flow_type_and_key_is_documented_at_its_definition():
    assert spec_module.FLOW_TYPES == tuple(spec_module.FLOW_MODELS)
    for kind, model in spec_module.FLOW_MODELS.items():
        assert model.__doc__, kind
        for key, field in model.model_fields.items():
            assert key == "type" or field.description, f"{kind}.{key} has no description"


def test_a_new_flow_type_is_one_model_and_may_wrap_a_flow_and_hold_files(tmp_path):
    """The shape of the later gliadcirc/adcirc types: the same union machinery, paths from the file's folder."""
    from typing import Literal

    from pydantic import Field

    from engine.schema import ConfigPath, check, tagged_union

    class Wrapped(spec_module.FlowModel):
        """A flow around another flow, with model files."""

        type: Literal["wrapped"]
        model: spec_module.FlowSpec = Field(description="the wrapped flow")
        files: list[ConfigPath] = Field(description="model output files")

        def build(self):
            return self.model.build()

    union = tagged_union((*spec_module.FLOW_MODELS.values(), Wrapped), "flow")
    spec = {"type": "wrapped", "model": {"type": "uniform", "u": 0.1, "v": 0}, "files": ["a.nc", "/abs/b.nc"]}
    built = check(union, spec, context={"base_dir": tmp_path})
    assert built.files[0] == tmp_path / "a.nc" and str(built.files[1]) == "/abs/b.nc"
    assert built.build() == Uniform(0.1, 0.0)
    with pytest.raises(ConfigError) as info:
        check(union, {"type": "wrapped", "model": {"type": "tide", "major_mps": "x"}, "files": [3]}, where="flow")
    assert str(info.value).splitlines() == ["flow.model.major_mps: expected a number, got 'x'",
                                            "flow.files[0]: expected a path (text), got 3"]


def test_a_tidal_stream_floods_at_full_strength_slackens_and_ebbs_where_its_pattern_flows_and_is_slack_beside_it():
    stream = flow_from_spec({"type": "tidal_stream", "epoch": "2024-06-01T00:00:00Z", "phase_deg": 90, "field": {
        "type": "jet", "center": [32.0, -65.0], "toward_deg": 0, "peak_mps": 0.9, "width_m": 3000,
        "profile": "gaussian"}})
    epoch = datetime(2024, 6, 1, tzinfo=timezone.utc).timestamp()
    quarter = M2_PERIOD_S / 4
    axis, beside = (32.0, -65.0), destination(32.0, -65.0, 90, 30_000)
    times = epoch + np.array([0.0, quarter, 2 * quarter, 3 * quarter])
    on = stream.velocity(np.full(4, axis[0]), np.full(4, axis[1]), times)
    np.testing.assert_allclose(on.v, [0.0, 0.9, 0.0, -0.9], atol=1e-9)   # slack, full flood north, slack, ebb
    np.testing.assert_allclose(on.u, 0.0, atol=1e-9)
    off = stream.velocity(np.full(4, beside[0]), np.full(4, beside[1]), times)
    assert np.all(np.abs(off.v) < 1e-9)                                    # slack water 30 km off the axis
    with pytest.raises(ConfigError, match=r"flow.period_s: must be >= 3600, got 10"):
        flow_from_spec({"type": "tidal_stream", "period_s": 10, "field": {"type": "uniform", "u": 0.1, "v": 0}})
