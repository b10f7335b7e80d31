"""The likelihood-field sensor model of Monte Carlo localisation.

For a particle pose ``x`` and beam end point ``z`` (map frame), with ``d(z)`` the distance
(m) from ``z`` to the nearest occupied cell's surface (capped at
``max_obstacle_distance_m``)::

    p(z | x) = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max

with ``range_max = 30`` m. ``log p`` is tabulated once per map on cells ``field_upsample``
times finer than the map's (:class:`LikelihoodField`); the particles' sums over beams are
then table look-ups (:func:`field_log_likelihoods`, compiled with numba).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from attendant.navigation.errors import LocalizationError
from attendant.navigation.mcl_config import MclConfig
from attendant.types import FloatArray
from attendant.world.grid import OccupancyGrid


class LikelihoodField:
    """Log-likelihood look-up of beam end points on a map (the sensor model's table).

    ``table`` is ``(H * f + 2, W * f + 2)`` with ``f = cfg.field_upsample``; its outer
    ring holds the random-only likelihood used for end points off the map.

    Attributes:
        table: ``log p(z | x)`` per sub-cell, padded by the ring ``log(z_rand / range_max)``.
        inlier: same shape; whether a sub-cell is within ``inlier_distance_m`` of the map's
            surface (False on the ring).
        origin_x_m, origin_y_m: map-frame position of the map's (unpadded) corner (m).
        inv_cell: sub-cells per metre (1/m).
    """

    def __init__(self, grid: OccupancyGrid, cfg: MclConfig) -> None:
        """Tabulate the field of ``grid``; raises :class:`LocalizationError` for a map without occupied cells."""
        if not grid.occupied.any():
            raise LocalizationError("the map has no occupied cell: there is nothing to localise against")
        f = cfg.field_upsample
        occ = np.kron(grid.occupied.astype(np.uint8), np.ones((f, f), dtype=np.uint8)).astype(bool)
        sub = grid.resolution_m / f
        dist = np.asarray(ndimage.distance_transform_edt(~occ), dtype=np.float64) * sub
        surface = np.where(occ, 0.0, np.maximum(dist - 0.5 * sub, 0.0))
        surface = np.minimum(surface, cfg.max_obstacle_distance_m)
        range_max = 30.0
        floor = cfg.z_rand / range_max
        logp = np.log(cfg.z_hit * np.exp(-(surface**2) / (2.0 * cfg.sigma_hit_m**2)) + floor)
        self.table = np.pad(logp, 1, constant_values=math.log(floor))
        self.inlier = np.pad(surface <= cfg.inlier_distance_m, 1, constant_values=False)
        self.origin_x_m = grid.origin.x_m
        self.origin_y_m = grid.origin.y_m
        self.inv_cell = 1.0 / sub


@numba.njit(cache=True)
def _table_cell(
    x: float, y: float, x0_m: float, y0_m: float, inv_cell: float, max_iy: int, max_ix: int
) -> tuple[int, int]:
    """The padded table's cell ``(iy, ix)`` of the map point ``(x, y)``; off the map (or nan): the ring."""
    fx = np.floor((x - x0_m) * inv_cell) + 1.0
    fy = np.floor((y - y0_m) * inv_cell) + 1.0
    ix = int(min(fx, max_ix)) if fx >= 0.0 else 0  # nan fails the test
    iy = int(min(fy, max_iy)) if fy >= 0.0 else 0
    return iy, ix


@numba.njit(cache=True)
def _field_log_likelihoods(
    particles: FloatArray,
    points: FloatArray,
    table: FloatArray,
    inlier: NDArray[np.bool_],
    x0_m: float,
    y0_m: float,
    inv_cell: float,
) -> tuple[FloatArray, float]:
    """Summed log-likelihood ``(N,)`` of end points ``(B, 2)`` (base frame) seen from each particle ``(N, 3)``.

    ``table`` ``(H, W)`` is the padded field (see :class:`LikelihoodField`): an end point off
    the map (or not a number) reads its ring. Also the inlier share of the best particle.
    """
    max_iy, max_ix = table.shape[0] - 1, table.shape[1] - 1
    n, b = particles.shape[0], points.shape[0]
    ll = np.zeros(n)
    best, best_ll = 0, -math.inf
    for k in range(n):
        x, y, c, s = particles[k, 0], particles[k, 1], math.cos(particles[k, 2]), math.sin(particles[k, 2])
        total = 0.0
        for j in range(b):
            iy, ix = _table_cell(
                x + c * points[j, 0] - s * points[j, 1],
                y + s * points[j, 0] + c * points[j, 1],
                x0_m,
                y0_m,
                inv_cell,
                max_iy,
                max_ix,
            )
            total += table[iy, ix]
        ll[k] = total
        if total > best_ll:
            best, best_ll = k, total
    if b == 0:
        return ll, 0.0
    x, y, c, s = particles[best, 0], particles[best, 1], math.cos(particles[best, 2]), math.sin(particles[best, 2])
    hits = 0
    for j in range(b):
        iy, ix = _table_cell(
            x + c * points[j, 0] - s * points[j, 1],
            y + s * points[j, 0] + c * points[j, 1],
            x0_m,
            y0_m,
            inv_cell,
            max_iy,
            max_ix,
        )
        hits += inlier[iy, ix]
    return ll, hits / b


def field_log_likelihoods(
    field: LikelihoodField, particles: FloatArray, points_base: FloatArray
) -> tuple[FloatArray, float]:
    """Per-particle summed ``log p`` ``(N,)`` of end points ``(B, 2)`` (base frame) seen from particles ``(N, 3)``.

    Particles are ``[x_m, y_m, yaw_rad]`` in the map frame. Also the share of beams within
    ``inlier_distance_m`` of the map as seen from the best particle (0 without beams).
    """
    ll, inliers = _field_log_likelihoods(
        np.ascontiguousarray(particles, dtype=np.float64),
        np.ascontiguousarray(points_base, dtype=np.float64),
        field.table,
        field.inlier,
        field.origin_x_m,
        field.origin_y_m,
        field.inv_cell,
    )
    return ll, inliers
