"""Recovery of the Monte Carlo localiser: augmented-MCL likelihood averages and random-particle injection.

Particles are ``(N, 3)`` arrays of ``[x_m, y_m, yaw_rad]`` in the map frame.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.navigation.mcl_config import MclConfig
from attendant.types import FloatArray, Pose2D, wrap_angles


def recovery_averages(w_slow: float, w_fast: float, per_beam: float, cfg: MclConfig) -> tuple[float, float]:
    """The slow and fast averages ``(w_slow, w_fast)`` after a measurement of per-beam likelihood ``per_beam``.

    Both start at the first measurement (``w_slow == 0``); then, for ``a`` the
    ``recovery_alpha_slow`` or ``recovery_alpha_fast``::

        w += a * (per_beam - w)
    """
    if w_slow == 0.0:
        return per_beam, per_beam
    w_slow += cfg.recovery_alpha_slow * (per_beam - w_slow)
    w_fast += cfg.recovery_alpha_fast * (per_beam - w_fast)
    return w_slow, w_fast


def injection_fraction(w_slow: float, w_fast: float, lost: bool, cfg: MclConfig) -> float:
    """Share of particles to replace by fresh ones (may exceed 1; 0 for none).

    Augmented MCL's ``max(0, 1 - w_fast / w_slow)`` (0 before the first measurement), raised to
    ``lost_injection_fraction`` while the filter is lost.
    """
    inject = 0.0
    if w_slow > 0:
        inject = max(0.0, 1.0 - w_fast / w_slow)
    if lost:
        inject = max(inject, cfg.lost_injection_fraction)
    return inject


def uniform_particles(free_xy: FloatArray, resolution_m: float, n: int, rng: np.random.Generator) -> FloatArray:
    """``n`` particles ``(n, 3)`` uniform over the free cells ``free_xy`` ``(F, 2)`` (cell centres, m), any heading.

    Each picks a cell, a position uniform within it (cells ``resolution_m`` wide) and a yaw
    uniform in ``[-pi, pi)``; the draws come in that order, ``n`` at a time.
    """
    idx = rng.integers(0, free_xy.shape[0], n)
    jitter = rng.uniform(-0.5, 0.5, (n, 2)) * resolution_m
    yaw = rng.uniform(-math.pi, math.pi, n)
    return np.column_stack([free_xy[idx] + jitter, yaw])


def local_particles(centre: Pose2D, n: int, cfg: MclConfig, rng: np.random.Generator) -> FloatArray:
    """``n`` particles ``(n, 3)`` drawn around ``centre``: Gaussian with ``injection_local_std_*`` spreads."""
    x = centre.x_m + rng.normal(0.0, cfg.injection_local_std_xy_m, n)
    y = centre.y_m + rng.normal(0.0, cfg.injection_local_std_xy_m, n)
    yaw = wrap_angles(centre.yaw_rad + rng.normal(0.0, cfg.injection_local_std_yaw_rad, n))
    return np.column_stack([x, y, yaw])
