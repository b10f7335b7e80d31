"""Checks that configuration dataclasses and file loaders share: numbers that must be finite and in range."""

from __future__ import annotations

import math
from dataclasses import dataclass

from attendant.errors import quote


def require_positive(config: object, *names: str) -> None:
    """Raise ``ValueError`` naming the first field of ``names`` on ``config`` that is not finite and > 0."""
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value}")


def require_non_negative(config: object, *names: str) -> None:
    """Raise ``ValueError`` naming the first field of ``names`` on ``config`` that is not finite and >= 0."""
    for name in names:
        value = getattr(config, name)
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be >= 0 and finite, got {value}")


@dataclass(frozen=True)
class Range:
    """The values a number read from a file may take: finite, ``low`` to ``high`` in ``unit``.

    ``open_low`` excludes ``low`` itself (``(0, 3600] s``: positive durations up to an hour);
    ``integer`` admits only whole numbers (``360`` or ``360.0``, not ``360.5``).
    """

    low: float
    high: float
    unit: str = ""
    open_low: bool = False
    integer: bool = False

    def __str__(self) -> str:
        text = f"{'(' if self.open_low else '['}{self.low:g}, {self.high:g}]"
        return f"{text} {self.unit}" if self.unit else text

    def read(self, value: object) -> float:
        """``value`` as a float; ``ValueError`` (quoting at most 80 characters of it) if it is out of range.

        Booleans are not numbers here; an integer too large for a float is out of range,
        not an ``OverflowError``.
        """
        kind = "an integer" if self.integer else "a number"
        unusable = isinstance(value, float) and not (math.isfinite(value) and (value.is_integer() or not self.integer))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or unusable:
            raise ValueError(f"expected {kind} in {self}, got {quote(value)}")
        below = value <= self.low if self.open_low else value < self.low
        if below or value > self.high:  # compared before any conversion: exact for huge integers
            raise ValueError(f"must be in {self}, got {quote(value)}")
        return float(value)
