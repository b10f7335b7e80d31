"""Checks that configuration dataclasses share: named numeric fields that must be finite and in range."""

from __future__ import annotations

import math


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
