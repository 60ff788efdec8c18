"""`gliders[].forecast_trust`: when the surfacings keep missing their predictions, stop steering on the forecast."""
from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field, model_validator

from engine.schema import Flag, Number, SchemaModel, Whole, field_defaults, problem


class ForecastTrustSettings(SchemaModel):
    """When the surfacings keep missing their predictions, stop steering on the forecast (engine.checks.forecast_trust)."""

    misses: Whole = Field(3, ge=1, le=20, description="how many of the latest surfacings' prediction misses "
                                                      "are averaged")
    distrust_above_m: Number = Field(1400.0, gt=0, le=100_000, description="their mean above this: the engine "
                                     "says so, and in autonomous mode plans naive (aim at the target) until "
                                     "they come down (m)")
    trust_below_m: Number = Field(1000.0, gt=0, le=100_000, description="distrusted, their mean below this: "
                                  "GENIoS steers on the forecast again (m), less than distrust_above_m")
    worse_than_naive_m: Number = Field(100.0, ge=0, le=100_000, description="their mean more than this above "
                                       "the same surfacings' misses predicted on the glider's own current (what "
                                       "naive steers by): the forecast is worse than none, and in autonomous mode "
                                       "the engine steers as naive until it is no worse (m)")
    switch: Flag = Field(True, description="false: the engine still says when misses are large, but never "
                                           "stops steering on the forecast")

    @model_validator(mode="after")
    def _a_gap(self):
        if not self.trust_below_m < self.distrust_above_m:
            raise problem(f"must be less than distrust_above_m ({self.distrust_above_m:g}), got "
                          f"{self.trust_below_m:g}", at=("trust_below_m",))
        return self

    def build(self) -> "TrustRules":
        return TrustRules(misses=self.misses, distrust_above_m=self.distrust_above_m,
                          trust_below_m=self.trust_below_m, worse_than_naive_m=self.worse_than_naive_m,
                          enabled=self.switch)


_D = field_defaults(ForecastTrustSettings)


@dataclass(frozen=True)
class TrustRules:
    """The section as engine.checks.forecast_trust reads it; its defaults are the section's."""

    misses: int = _D["misses"]                      # how many of the latest surfacings are averaged
    distrust_above_m: float = _D["distrust_above_m"]
    trust_below_m: float = _D["trust_below_m"]
    worse_than_naive_m: float = _D["worse_than_naive_m"]  # forecast misses this much above naive's: distrusted
    enabled: bool = _D["switch"]                    # off: the engine still says when misses are large, never switches
