import math

import pytest
from hypothesis import given, strategies as st

from engine.slocum.positions import (
    PositionError, ddmm_to_deg, deg_to_ddmm, format_ddmm, parse_ddmm_text,
)


def test_signs_carry_the_hemisphere():
    assert ddmm_to_deg(-8008.0) == pytest.approx(-(80 + 8 / 60))   # 80 08' W
    assert ddmm_to_deg(3118.0) == pytest.approx(31.3)
    assert ddmm_to_deg(-3342.5) == pytest.approx(-(33 + 42.5 / 60))  # southern hemisphere


def test_longitudes_are_not_zero_padded():
    assert ddmm_to_deg(228.117) == pytest.approx(2 + 28.117 / 60)
    assert format_ddmm(2 + 28.117 / 60) == "228.1170"
    assert parse_ddmm_text("054.00") == pytest.approx(0.9)  # SFMC's padded form still reads


def test_rounding_then_carrying():
    assert format_ddmm(44.9999999) == "4500.0000"
    assert format_ddmm(-44.9999999) == "-4500.0000"
    assert format_ddmm(-(80 + 8 / 60)) == "-8008.0000"
    assert format_ddmm(-1e-9) == "0.0000"  # no negative zero


@pytest.mark.parametrize("bad", [6060.0, 4575.5, float("nan"), float("inf")])
def test_impossible_values_are_refused(bad):
    with pytest.raises(PositionError):
        ddmm_to_deg(bad)


@pytest.mark.parametrize("bad", ["44_39.3", "44\u0663\u0669.3", "4439.3x", ""])
def test_text_the_glider_never_writes_is_refused(bad):
    # float() would read '44_39.3' as 4439.3 and Arabic-Indic digits as ASCII ones.
    with pytest.raises(PositionError, match="is not a DDMM number"):
        parse_ddmm_text(bad)


def test_latitude_limit():
    with pytest.raises(PositionError):
        ddmm_to_deg(9130.0, limit=90)


@given(st.floats(min_value=-180, max_value=180, allow_nan=False))
def test_ddmm_round_trip(deg):
    ddmm = deg_to_ddmm(deg)
    minutes = abs(ddmm) - math.floor(abs(ddmm) / 100) * 100
    assert minutes < 60
    assert ddmm_to_deg(ddmm) == pytest.approx(deg, abs=1e-7)


@given(st.floats(min_value=-180, max_value=180, allow_nan=False))
def test_formatted_minutes_below_sixty_and_round_trip(deg):
    text = format_ddmm(deg)
    whole = abs(float(text))
    assert whole - math.floor(whole / 100) * 100 < 60
    assert parse_ddmm_text(text) == pytest.approx(deg, abs=1e-4 / 60 / 2 + 1e-12)
