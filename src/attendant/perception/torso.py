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

import math
from dataclasses import dataclass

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
    p = np.asarray(points_xy_m, dtype=np.float64).reshape(-1, 2)
    if p.shape[0] > config.max_points:
        p = p[np.linspace(0, p.shape[0] - 1, config.max_points).round().astype(np.int64)]
    n = p.shape[0]
    if n < config.min_points:
        return None
    a, b = config.half_depth_m, config.half_width_m
    k = config.yaw_steps
    yaws = np.arange(k) * (math.pi / k)
    cy, sy = np.cos(yaws), np.sin(yaws)
    centroid = p.mean(axis=0)
    view = centroid / max(float(np.hypot(centroid[0], centroid[1])), 1e-9)
    # Extent of the ellipse along the viewing direction, per yaw: start the centre that far behind.
    vx = cy * view[0] + sy * view[1]
    vy = -sy * view[0] + cy * view[1]
    depth = 1.0 / np.sqrt((vx / a) ** 2 + (vy / b) ** 2)
    c = centroid[None, :] + 0.7 * depth[:, None] * view[None, :]  # (k, 2)
    for _ in range(config.gauss_newton_steps):
        res, gx, gy = _residuals(p, c, cy, sy, a, b)
        # the 2 x 2 normal equations of every yaw (all their sums in one product), solved in closed form
        g = np.stack((gx, gy, res))
        m = np.einsum("ikn,jkn->kij", g, g)
        sxx, sxy, syy = m[:, 0, 0] + 1e-9, m[:, 0, 1], m[:, 1, 1] + 1e-9
        rx, ry = m[:, 0, 2], m[:, 1, 2]
        det = sxx * syy - sxy * sxy
        c = c - np.stack([(syy * rx - sxy * ry) / det, (sxx * ry - sxy * rx) / det], axis=1)
    res, _, _ = _residuals(p, c, cy, sy, a, b)
    cost = np.mean(res * res, axis=1)
    # The centre must lie behind the contour (farther from the sensor than the points).
    behind = np.einsum("ki,i->k", c - centroid[None, :], view) > 0.0
    cost = np.where(behind, cost, np.inf)
    j = int(np.argmin(cost))
    if not math.isfinite(float(cost[j])):
        return None
    c0, c1, c2 = cost[(j - 1) % k], cost[j], cost[(j + 1) % k]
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
    """Radial residuals ``(k, n)`` of points ``p`` ``(n, 2)`` to ellipses centred ``c`` ``(k, 2)``, and d/dc (x and y, ``(k, n)`` each).

    With ``q = R(-yaw) (p - c)`` the ellipse radius along ``q`` is ``|q| / e``, where
    ``e = |(q_x / a, q_y / b)|``, so the residual is ``|q| (1 - 1 / e)``; ``|q| = |p - c|``.
    The derivative of ``|q|`` by ``c`` is ``-(p - c) / |p - c|`` (rho's angular dependence
    neglected: Gauss-Newton on a near-circle).
    """
    dx = p[None, :, 0] - c[:, 0:1]
    dy = p[None, :, 1] - c[:, 1:2]
    d = np.sqrt(dx * dx + dy * dy) + 1e-12
    cyc, syc = cy[:, None], sy[:, None]
    qx = (cyc * dx + syc * dy) * (1.0 / a)
    qy = (cyc * dy - syc * dx) * (1.0 / b)
    res = d - d / np.sqrt(qx * qx + qy * qy)
    inv = -1.0 / d
    return res, dx * inv, dy * inv
