"""The tracking stage's parameter classes reject unusable numbers and name the field."""

from __future__ import annotations

import math
from typing import Any

import pytest

from attendant.tracking.measurements import MeasurementConfig
from attendant.tracking.motion import MotionConfig
from attendant.tracking.static_map import OnlineStaticMapConfig
from attendant.tracking.tracker import TrackerConfig

CASES = [
    (MotionConfig, "accel_std_mps2"),
    (MotionConfig, "yaw_rate_std_radps"),
    (MeasurementConfig, "person_position_std_m"),
    (MeasurementConfig, "default_yaw_std_rad"),
    (OnlineStaticMapConfig, "decay_time_s"),
    (TrackerConfig, "gate_chi2"),
    (TrackerConfig, "max_coast_s"),
    (TrackerConfig, "shadow_width_m"),
]


@pytest.mark.parametrize(("config", "field"), CASES)
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_a_value_that_must_be_positive_and_finite_is_checked(config: Any, field: str, value: Any) -> None:
    with pytest.raises(ValueError, match=f"{field} must be positive and finite"):
        config(**{field: value})


@pytest.mark.parametrize("field", ["new_track_min_separation_m", "moving_speed_mps", "gate_growth_mps"])
@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_a_tracker_value_that_must_be_non_negative_is_checked(field: str, value: Any) -> None:
    with pytest.raises(ValueError, match=f"{field} must be >= 0 and finite"):
        TrackerConfig(**{field: value})
    zero: Any = 0.0
    assert getattr(TrackerConfig(**{field: zero}), field) == 0.0


@pytest.mark.parametrize("field", ["shadow_margin_m", "tentative_person_cost"])
@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_an_optional_tracker_value_is_non_negative_and_finite_or_none(field: str, value: Any) -> None:
    with pytest.raises(ValueError, match=f"{field} must be >= 0 and finite, or None"):
        TrackerConfig(**{field: value})
    off: Any = None
    assert getattr(TrackerConfig(**{field: off}), field) is None


def test_motion_time_constants_may_be_infinite() -> None:
    linear = MotionConfig(yaw_follow_time_s=math.inf, coast_velocity_time_s=math.inf)  # no coupling, no damping
    assert linear.yaw_follow_time_s == linear.coast_velocity_time_s == math.inf
    with pytest.raises(ValueError, match="coast_velocity_time_s"):
        MotionConfig(coast_velocity_time_s=0.0)
