"""The unscented filter against closed-form answers: the Kalman filter, angle wrap-around, half-turns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.tracking import ukf
from attendant.tracking.measurements import resolve_half_turn
from attendant.tracking.motion import STATE_ANGLES, MotionConfig, process_noise, propagate
from attendant.types import FloatArray, wrap_angle

LINEAR = MotionConfig(yaw_follow_time_s=math.inf, coast_velocity_time_s=math.inf)
NO_ANGLES = np.zeros(2, dtype=bool)
YAW_MEASURED = np.array([False, False, True])


def _kf_step(
    x: FloatArray, p: FloatArray, dt: float, q: FloatArray, z: FloatArray, r: FloatArray, h: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """One Kalman filter step of the constant-velocity model: predict ``dt`` (s), update with ``z``."""
    f = np.eye(5)
    f[0, 2] = f[1, 3] = dt
    x = f @ x
    p = f @ p @ f.T + q
    s = h @ p @ h.T + r
    k = p @ h.T @ np.linalg.inv(s)
    return x + k @ (z - h @ x), (np.eye(5) - k @ h) @ p


@pytest.mark.parametrize("with_yaw", [False, True])
@pytest.mark.parametrize("sigma", [ukf.SigmaPointConfig(), ukf.SigmaPointConfig(alpha=0.5, beta=2.0, kappa=3.0)])
def test_ukf_equals_kalman_filter_on_a_linear_problem(with_yaw: bool, sigma: ukf.SigmaPointConfig) -> None:
    rng = np.random.default_rng(3)
    a = rng.normal(size=(5, 5)) * 0.2
    p0 = a @ a.T + np.diag([0.05, 0.05, 0.3, 0.3, 0.04])
    x0 = np.array([1.0, -2.0, 0.8, 0.3, 0.4])
    rows = [0, 1, 4] if with_yaw else [0, 1]
    h = np.eye(5)[rows]
    r = np.diag([0.01, 0.02, 0.05][: len(rows)])
    velocity_time = np.array([math.inf])
    x_kf, p_kf = x0.copy(), p0.copy()
    x_u, p_u = x0[None].copy(), p0[None].copy()
    for k in range(6):
        dt = 0.05 + 0.02 * k
        q = process_noise(dt, LINEAR)
        z = h @ x_kf + rng.normal(scale=0.1, size=len(rows))

        def fx(pts: FloatArray, step: float, vt: FloatArray = velocity_time) -> FloatArray:
            return propagate(pts, step, vt, LINEAR)

        def hx(pts: FloatArray, idx: list[int] = rows) -> FloatArray:
            return pts[:, :, idx]

        x_kf, p_kf = _kf_step(x_kf, p_kf, dt, q, z, r, h)
        x_u, p_u = ukf.predict(x_u, p_u, dt, fx, q, sigma, STATE_ANGLES)
        mmask = YAW_MEASURED if with_yaw else NO_ANGLES
        x_u, p_u = ukf.update(x_u, p_u, z[None], r[None], hx, sigma, STATE_ANGLES, mmask)
        np.testing.assert_allclose(x_u[0], x_kf, atol=1e-9)
        np.testing.assert_allclose(p_u[0], p_kf, atol=1e-9)


def test_batch_of_filters_equals_filters_run_one_by_one() -> None:
    cfg = MotionConfig()
    sigma = ukf.SigmaPointConfig()
    x = np.array([[0.0, 0.0, 1.2, 0.0, 0.5], [3.0, 1.0, 0.0, -1.0, -2.0], [1.0, 1.0, 0.1, 0.0, 3.1]])
    p = np.stack([np.diag([0.01, 0.01, 0.2, 0.2, 0.3])] * 3)
    vt = np.array([math.inf, 1.5, math.inf])
    q = process_noise(0.1, cfg)
    xb, pb = ukf.predict(x, p, 0.1, lambda pts, dt: propagate(pts, dt, vt, cfg), q, sigma, STATE_ANGLES)
    for i in range(3):

        def one(pts: FloatArray, dt: float, i: int = i) -> FloatArray:
            return propagate(pts, dt, vt[i : i + 1], cfg)

        xi, pi_ = ukf.predict(x[i : i + 1], p[i : i + 1], 0.1, one, q, sigma, STATE_ANGLES)
        np.testing.assert_allclose(xb[i], xi[0], atol=1e-12)
        np.testing.assert_allclose(pb[i], pi_[0], atol=1e-12)


def test_yaw_mean_and_update_wrap_around_pi() -> None:
    sigma = ukf.SigmaPointConfig()
    cfg = MotionConfig(yaw_follow_time_s=math.inf)
    x = np.array([[0.0, 0.0, 0.0, 0.0, math.pi - 0.02]])
    p = np.diag([0.01, 0.01, 0.01, 0.01, 0.3**2])[None]
    vt = np.array([math.inf])
    xp, pp = ukf.predict(
        x, p, 0.1, lambda pts, dt: propagate(pts, dt, vt, cfg), process_noise(0.1, cfg), sigma, STATE_ANGLES
    )
    assert abs(wrap_angle(xp[0, 4] - (math.pi - 0.02))) < 1e-9
    assert pp[0, 4, 4] == pytest.approx(0.3**2 + cfg.yaw_rate_std_radps**2 * 0.1, rel=1e-9)
    # A measurement just across the wrap (-pi + 0.06) pulls the estimate across it, not through 0.
    z = np.array([[0.0, 0.0, -math.pi + 0.06]])
    r = np.diag([0.01, 0.01, 0.3**2])[None]
    xu, pu = ukf.update(xp, pp, z, r, lambda pts: pts[:, :, [0, 1, 4]], sigma, STATE_ANGLES, YAW_MEASURED)
    gain = pp[0, 4, 4] / (pp[0, 4, 4] + 0.3**2)
    expected = wrap_angle(math.pi - 0.02 + gain * 0.08)
    assert abs(wrap_angle(xu[0, 4] - expected)) < 1e-9
    assert abs(xu[0, 4]) > 3.0
    assert pu[0, 4, 4] == pytest.approx((1 - gain) * pp[0, 4, 4], rel=1e-9)


def test_yaw_follows_the_walking_direction() -> None:
    cfg = MotionConfig()
    pts = np.array([[[0.0, 0.0, 0.0, 1.2, 0.0]]])  # walking along +y, facing +x
    out = propagate(pts, cfg.yaw_follow_time_s, np.array([math.inf]), cfg)
    # After one time constant, 1 - 1/e of the 90 deg gap is closed.
    assert out[0, 0, 4] == pytest.approx((1 - math.exp(-1)) * math.pi / 2, rel=1e-9)
    slow = propagate(np.array([[[0.0, 0.0, 0.0, 0.1, 0.0]]]), 1.0, np.array([math.inf]), cfg)
    assert slow[0, 0, 4] == 0.0


def test_half_turn_resolved_by_motion_or_by_the_estimate() -> None:
    states = np.array(
        [
            [0.0, 0.0, 1.0, 0.0, 2.0],  # walking +x: torso at pi is really 0
            [0.0, 0.0, 0.0, 0.0, 3.0],  # standing, facing about pi
            [0.0, 0.0, 0.0, -1.0, 0.0],  # walking -y
        ]
    )
    yaw = resolve_half_turn(np.array([math.pi, 0.1, math.pi / 2]), states, moving_speed_mps=0.3)
    np.testing.assert_allclose(yaw, [0.0, 0.1 - math.pi, -math.pi / 2], atol=1e-12)


def test_matrix_sqrt_survives_a_slightly_indefinite_covariance() -> None:
    p = np.diag([1.0, 1.0, 1.0, 1.0, -1e-12])[None]
    a = ukf.matrix_sqrt(p)
    np.testing.assert_allclose(a[0] @ a[0].T, np.diag([1.0, 1.0, 1.0, 1.0, 0.0]), atol=1e-9)
