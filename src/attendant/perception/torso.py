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

import numpy as np

from attendant.types import FloatArray


@dataclass(frozen=True)
class TorsoModelConfig:
    """The torso ellipse (m), the yaw grid size, Gauss-Newton steps, the point floor and cap.

    A contour with more than ``max_points`` points is thinned evenly to that many (a torso
    0.5 m from the scanner spans about 200 beams; 24 points fix a three-parameter fit as well).
    """

    half_width_m: float = 0.225
    half_depth_m: float = 0.13
    yaw_steps: int = 18
    gauss_newton_steps: int = 2
    min_points: int = 5
    max_points: int = 24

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
    """:func:`fit_torso` for several contours ``(n_i, 2)`` at once (one batch of array operations).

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
    a, b = config.half_depth_m, config.half_width_m
    k = config.yaw_steps
    yaws, cy, sy = _yaw_grid(k)
    centroid = (pts * w[:, :, None]).sum(axis=1) / counts[:, None]  # (P, 2)
    view = centroid / np.maximum(np.hypot(centroid[:, 0], centroid[:, 1]), 1e-9)[:, None]
    # Extent of the ellipse along the viewing direction, per yaw: start the centre that far behind.
    vx = cy[None, :] * view[:, 0:1] + sy[None, :] * view[:, 1:2]  # (P, k)
    vy = -sy[None, :] * view[:, 0:1] + cy[None, :] * view[:, 1:2]
    depth = 1.0 / np.sqrt((vx / a) ** 2 + (vy / b) ** 2)
    c = centroid[:, None, :] + 0.7 * depth[:, :, None] * view[:, None, :]  # (P, k, 2)
    wk = w[:, None, :]  # (P, 1, n)
    for _ in range(config.gauss_newton_steps):
        res, gx, gy = _residuals(pts, c, cy, sy, a, b)
        # the 2 x 2 normal equations of every contour and yaw (all their sums in one product)
        g = np.stack((gx, gy, res * wk))
        mm = np.einsum("ipkn,jpkn->pkij", g[:2] * wk, g)
        sxx, sxy, syy = mm[..., 0, 0] + 1e-9, mm[..., 0, 1], mm[..., 1, 1] + 1e-9
        rx, ry = mm[..., 0, 2], mm[..., 1, 2]
        det = sxx * syy - sxy * sxy
        c = c - np.stack([(syy * rx - sxy * ry) / det, (sxx * ry - sxy * rx) / det], axis=-1)
    res, _, _ = _residuals(pts, c, cy, sy, a, b)
    cost = np.sum(wk * res * res, axis=2) / counts[:, None]  # (P, k)
    # The centre must lie behind the contour (farther from the sensor than the points).
    behind = np.einsum("pki,pi->pk", c - centroid[:, None, :], view) > 0.0
    cost = np.where(behind, cost, np.inf)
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


def _residuals(
    p: FloatArray, c: FloatArray, cy: FloatArray, sy: FloatArray, a: float, b: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Radial residuals ``(P, k, n)`` of contours ``p`` ``(P, n, 2)`` to ellipses centred ``c`` ``(P, k, 2)``, and d/dc (x and y, ``(P, k, n)`` each).

    With ``q = R(-yaw) (p - c)`` the ellipse radius along ``q`` is ``|q| / e``, where
    ``e = |(q_x / a, q_y / b)|``, so the residual is ``|q| (1 - 1 / e)``; ``|q| = |p - c|``.
    The derivative of ``|q|`` by ``c`` is ``-(p - c) / |p - c|`` (rho's angular dependence
    neglected: Gauss-Newton on a near-circle).
    """
    dx = p[:, None, :, 0] - c[:, :, 0:1]
    dy = p[:, None, :, 1] - c[:, :, 1:2]
    d = np.sqrt(dx * dx + dy * dy) + 1e-12
    cyc, syc = cy[None, :, None], sy[None, :, None]
    qx = (cyc * dx + syc * dy) * (1.0 / a)
    qy = (cyc * dy - syc * dx) * (1.0 / b)
    res = d - d / np.sqrt(qx * qx + qy * qy)
    inv = -1.0 / d
    return res, dx * inv, dy * inv
