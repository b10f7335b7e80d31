"""Body orientation from the torso contour seen at waist height.

The torso is modelled as an ellipse (the 360-degree shape model): half-depth
``half_depth_m`` along the facing direction, half-width ``half_width_m`` across the
shoulders. A waist-height cluster ``(n, 2)`` is matched against the model at every yaw
of a grid over ``[0, pi)`` (the ellipse is symmetric front/back, so yaw is found modulo
pi): for each yaw the ellipse centre is fitted to the points by a few Gauss-Newton
steps on the radial distance

    e_i = |q_i| - rho(q_i),  q_i = R(-yaw) (p_i - c),

``rho`` being the ellipse radius in the direction of ``q_i``, started behind the
points as seen from the scanner. The yaw with the smallest mean squared residual
wins, refined by a parabola through its neighbours; the parabola's curvature gives
the least-squares standard deviation of the estimate.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from attendant.types import FloatArray


@dataclass(frozen=True)
class TorsoModelConfig:
    """The torso ellipse (m), the yaw grid size, Gauss-Newton steps, the point floor and cap.

    A contour with more than ``max_points`` points is thinned evenly to that many (a torso
    0.5 m from the scanner spans about 200 beams; 32 points fix a three-parameter fit as well).
    """

    half_width_m: float = 0.225
    half_depth_m: float = 0.13
    yaw_steps: int = 36
    gauss_newton_steps: int = 4
    min_points: int = 5
    max_points: int = 32

    def __post_init__(self) -> None:
        if not (self.half_width_m > 0.0 and self.half_depth_m > 0.0):
            raise ValueError("torso half axes must be > 0")
        if self.yaw_steps < 4:
            raise ValueError("yaw_steps must be >= 4")
        if self.gauss_newton_steps < 1:
            raise ValueError("gauss_newton_steps must be >= 1")
        if self.min_points < 3:
            raise ValueError("min_points must be >= 3")
        if self.max_points < self.min_points:
            raise ValueError("max_points must be >= min_points")


@dataclass(frozen=True)
class TorsoFit:
    """A torso match: centre (m, sensor frame), yaw modulo pi in ``[-pi/2, pi/2)``, its std, RMS residual."""

    x_m: float
    y_m: float
    yaw_rad: float
    yaw_std_rad: float
    rms_m: float


def fit_torso(points_xy_m: FloatArray, config: TorsoModelConfig) -> TorsoFit | None:
    """Match the contour ``points_xy_m`` ``(n, 2)`` (sensor frame, sensor at the origin).

    Returns None when there are fewer than ``config.min_points`` points.
    """
    return fit_torsos([points_xy_m], config)[0]


def _thinned(points_xy_m: FloatArray, max_points: int) -> FloatArray:
    p = np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2)
    if p.shape[0] > max_points:
        p = p[np.linspace(0, p.shape[0] - 1, max_points).round().astype(np.int64)]
    return p


def fit_torsos(contours: Sequence[FloatArray], config: TorsoModelConfig) -> list[TorsoFit | None]:
    """:func:`fit_torso` for several contours ``(n_i, 2)`` at once (one compiled pass over all of them).

    The contours are padded to a common length; padded points carry zero weight.
    """
    thinned = [_thinned(c, config.max_points) for c in contours]
    use = [i for i, p in enumerate(thinned) if p.shape[0] >= config.min_points]
    out: list[TorsoFit | None] = [None] * len(thinned)
    if not use:
        return out
    m = max(thinned[i].shape[0] for i in use)
    pts = np.zeros((len(use), m, 2))
    w = np.zeros((len(use), m))
    for row, i in enumerate(use):
        n_i = thinned[i].shape[0]
        pts[row, :n_i] = thinned[i]
        pts[row, n_i:] = thinned[i][-1]  # padding sits on a real point: finite residuals
        w[row, :n_i] = 1.0
    counts = w.sum(axis=1)  # (P,)
    yaws, cy, sy = _yaw_grid(config.yaw_steps)
    cost, c = _fit_all_yaws(pts, w, cy, sy, config.half_depth_m, config.half_width_m, config.gauss_newton_steps)
    for row, i in enumerate(use):
        out[i] = _best_yaw(cost[row], c[row], yaws, int(counts[row]))
    return out


@functools.lru_cache(maxsize=8)
def _yaw_grid(k: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The ``k`` yaws over ``[0, pi)`` and their cosines and sines, ``(k,)`` each."""
    yaws = np.arange(k, dtype=np.float64) * (math.pi / k)
    return yaws, np.asarray(np.cos(yaws), dtype=np.float64), np.asarray(np.sin(yaws), dtype=np.float64)


def _best_yaw(cost: FloatArray, c: FloatArray, yaws: FloatArray, n: int) -> TorsoFit | None:
    """The fit at the cheapest yaw of ``cost`` ``(k,)`` (centres ``c`` ``(k, 2)``), refined by a parabola."""
    k = cost.shape[0]
    j = int(np.argmin(cost))
    if not math.isfinite(float(cost[j])):
        return None
    c0, c1, c2 = float(cost[(j - 1) % k]), float(cost[j]), float(cost[(j + 1) % k])
    step = math.pi / k
    offset = 0.0
    curvature = c0 - 2.0 * c1 + c2
    if math.isfinite(c0) and math.isfinite(c2) and curvature > 1e-15:
        offset = 0.5 * (c0 - c2) / curvature
        offset = max(-0.5, min(0.5, offset))
    yaw = (float(yaws[j]) + offset * step + math.pi / 2) % math.pi - math.pi / 2
    rms = math.sqrt(float(c1))
    # Least-squares yaw variance: 2 sigma^2 / S'' with S = n * cost and sigma^2 = the residual variance.
    if curvature > 1e-15 and math.isfinite(curvature):
        yaw_std = math.sqrt(2.0 * float(c1) * step * step / (n * float(curvature)))
    else:
        yaw_std = math.pi / 2
    yaw_std = min(max(yaw_std, step / 2), math.pi / 2)
    return TorsoFit(float(c[j, 0]), float(c[j, 1]), yaw, yaw_std, rms)


@numba.njit(cache=True, error_model="numpy")
def _fit_all_yaws(
    p: FloatArray, w: FloatArray, cy: FloatArray, sy: FloatArray, a: float, b: float, steps: int
) -> tuple[FloatArray, FloatArray]:
    """Mean squared radial residuals ``(P, k)`` and fitted centres ``(P, k, 2)`` of contours ``p`` ``(P, n, 2)``.

    ``w`` ``(P, n)``: point weights (0 for padding); ``cy``, ``sy`` ``(k,)``: the yaws' cosines
    and sines. Per contour and yaw: the centre starts behind the centroid as seen from the
    sensor (0.7 times the ellipse's extent along the line of sight) and takes ``steps``
    Gauss-Newton steps on the radial residuals. With ``q = R(-yaw) (p - c)`` the ellipse
    radius along ``q`` is ``|q| / e``, ``e = |(q_x / a, q_y / b)|``, so the residual is
    ``|q| (1 - 1 / e)``; its derivative by ``c`` is taken as that of ``|q|``,
    ``-(p - c) / |p - c|`` (rho's angular dependence neglected: Gauss-Newton on a
    near-circle). A centre that ends in front of the centroid costs ``inf``.
    """
    n_p, n, k = p.shape[0], p.shape[1], cy.shape[0]
    cost = np.full((n_p, k), np.inf)
    centres = np.zeros((n_p, k, 2))
    for i in range(n_p):
        wsum = mx = my = 0.0
        for j in range(n):
            wsum += w[i, j]
            mx += w[i, j] * p[i, j, 0]
            my += w[i, j] * p[i, j, 1]
        mx, my = mx / wsum, my / wsum
        norm = max(math.hypot(mx, my), 1e-9)
        vx0, vy0 = mx / norm, my / norm
        for y in range(k):
            c_, s_ = cy[y], sy[y]
            lx, ly = c_ * vx0 + s_ * vy0, -s_ * vx0 + c_ * vy0
            depth = 1.0 / math.sqrt((lx / a) ** 2 + (ly / b) ** 2)
            cx, cyy = mx + 0.7 * depth * vx0, my + 0.7 * depth * vy0
            for it in range(steps + 1):
                sxx = syy = sxy = rx = ry = total = 0.0
                for j in range(n):
                    dx, dy = p[i, j, 0] - cx, p[i, j, 1] - cyy
                    d = math.sqrt(dx * dx + dy * dy) + 1e-12
                    qx = (c_ * dx + s_ * dy) * (1.0 / a)
                    qy = (c_ * dy - s_ * dx) * (1.0 / b)
                    res = d - d / math.sqrt(qx * qx + qy * qy)
                    gx, gy, wj = -dx / d, -dy / d, w[i, j]
                    sxx += wj * gx * gx
                    sxy += wj * gx * gy
                    syy += wj * gy * gy
                    rx += wj * gx * res
                    ry += wj * gy * res
                    total += wj * res * res
                if it == steps:  # the last pass only scores the fitted centre
                    if (cx - mx) * vx0 + (cyy - my) * vy0 > 0.0:
                        cost[i, y] = total / wsum
                    break
                sxx += 1e-9
                syy += 1e-9
                det = sxx * syy - sxy * sxy
                cx -= (syy * rx - sxy * ry) / det
                cyy -= (sxx * ry - sxy * rx) / det
            centres[i, y, 0], centres[i, y, 1] = cx, cyy
    return cost, centres
