"""Resampling of the Monte Carlo localiser's particles: low-variance draws and KLD-adaptive counts.

Particles are ``(N, 3)`` arrays of ``[x_m, y_m, yaw_rad]`` in the map frame; weights are
``(N,)`` and sum to 1.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from attendant.navigation.mcl_config import MclConfig
from attendant.types import FloatArray


def kld_sample_count(num_bins: NDArray[np.int64], error: float, z: float) -> NDArray[np.float64]:
    """Fox's KLD bound: particles needed for ``k`` occupied bins, any shape (Wilson-Hilferty).

    With ``k`` clipped to at least 2 and ``a = 2 / (9 (k - 1))``::

        n(k) = (k - 1) / (2 * error) * (1 - a + sqrt(a) * z)^3
    """
    k = np.maximum(np.asarray(num_bins, dtype=np.float64), 2.0)
    a = 2.0 / (9.0 * (k - 1.0))
    return np.asarray((k - 1.0) / (2.0 * error) * (1.0 - a + np.sqrt(a) * z) ** 3, dtype=np.float64)


def kld_particle_count(candidates: FloatArray, cfg: MclConfig, z: float) -> int:
    """How many of the resampled ``candidates`` ``(M, 3)``, taken in order, the KLD bound keeps.

    Candidates fall in bins of ``kld_bin_xy_m`` in x and y and ``kld_bin_yaw_rad`` in yaw; the
    count is the first ``n`` with ``n >= kld_sample_count(k_n)``, ``k_n`` the bins occupied by
    the first ``n`` candidates (``M`` if none), clipped to ``[min_particles, max_particles]``.
    """
    bx = np.floor(candidates[:, 0] / cfg.kld_bin_xy_m).astype(np.int64)
    by = np.floor(candidates[:, 1] / cfg.kld_bin_xy_m).astype(np.int64)
    byaw = np.floor((candidates[:, 2] + math.pi) / cfg.kld_bin_yaw_rad).astype(np.int64)
    key = ((bx - bx.min()) * (int(by.max() - by.min()) + 1) + (by - by.min())) * 1024 + byaw
    _, first = np.unique(key, return_index=True)
    size = candidates.shape[0]
    new_bin = np.zeros(size, dtype=np.int64)
    new_bin[first] = 1
    k = np.cumsum(new_bin)
    need = kld_sample_count(k, cfg.kld_error, z)
    enough = np.flatnonzero(np.arange(1, size + 1) >= need)
    n = int(enough[0]) + 1 if enough.size else size
    return int(np.clip(n, cfg.min_particles, cfg.max_particles))


def low_variance_indices(weights: FloatArray, count: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Systematic (low-variance) resampling: ``count`` indices drawn from normalised ``weights`` ``(N,)``.

    One uniform draw ``u0`` places the ``count`` pointers ``(u0 + i) / count`` on the weights'
    cumulative sum.
    """
    cum = np.cumsum(weights)
    cum[-1] = 1.0
    u = (rng.random() + np.arange(count)) / count
    return np.asarray(np.searchsorted(cum, u, side="right"), dtype=np.int64).clip(0, weights.size - 1)


def logsumexp(values: FloatArray) -> float:
    """``log(sum(exp(values)))`` of a 1D array, computed stably."""
    m = float(np.max(values))
    return m + math.log(float(np.sum(np.exp(values - m))))


def z_quantile(p: float) -> float:
    """Upper standard-normal quantile: ``z`` with ``P(Z <= z) = p``."""
    from scipy.stats import norm

    return float(norm.ppf(p))
