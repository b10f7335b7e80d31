"""The shared range checks of configuration fields name the field and the value."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from attendant.validation import Range, require_non_negative, require_positive


@dataclass
class _Config:
    a: float = 1.0
    b: float = 0.0


def test_positive_and_non_negative_fields() -> None:
    require_positive(_Config(), "a")
    require_non_negative(_Config(), "a", "b")
    with pytest.raises(ValueError, match=r"b must be positive and finite, got 0\.0"):
        require_positive(_Config(), "a", "b")
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="a must be >= 0 and finite"):
            require_non_negative(_Config(a=bad), "a")


def test_a_range_reads_finite_numbers_between_its_bounds() -> None:
    duration = Range(0.0, 3600.0, "s", open_low=True)
    assert str(duration) == "(0, 3600] s"
    assert duration.read(30) == 30.0 and isinstance(duration.read(30), float)
    assert duration.read(3600.0) == 3600.0
    for bad, message in [
        (0, "must be in (0, 3600] s, got 0"),
        (1e300, "must be in (0, 3600] s, got 1e+300"),
        (10**400, "must be in (0, 3600] s, got 1000000000"),  # no OverflowError on the way
        (math.inf, "expected a number in (0, 3600] s, got inf"),
        (math.nan, "expected a number in (0, 3600] s, got nan"),
        (True, "expected a number in (0, 3600] s, got True"),
        ("30", "expected a number in (0, 3600] s, got '30'"),
    ]:
        with pytest.raises(ValueError) as info:
            duration.read(bad)
        assert str(info.value).startswith(message)
        assert len(str(info.value)) <= len("must be in (0, 3600] s, got ") + 80


def test_an_integer_range_takes_whole_floats_only() -> None:
    count = Range(0, 100_000, integer=True)
    assert str(count) == "[0, 100000]"
    assert count.read(360) == count.read(360.0) == 360.0
    with pytest.raises(ValueError, match=r"expected an integer in \[0, 100000\], got 360.5"):
        count.read(360.5)
