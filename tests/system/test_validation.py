"""The shared range checks of configuration fields name the field and the value."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from attendant.validation import require_non_negative, require_positive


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
