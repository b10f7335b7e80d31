"""The UKF benchmark's filterpy path: filterpy set up as ours gives our posterior, and the figures it prints."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from attendant.evaluation.tracking import bench
from attendant.tracking import ukf
from attendant.tracking.motion import STATE_ANGLES, MotionConfig, process_noise, propagate

needs_filterpy = pytest.mark.skipif(
    not bench.filterpy_available(), reason="filterpy is not installed (the peers extra: pip install -e '.[peers]')"
)


def _ours(x0: np.ndarray, p0: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    cfg = MotionConfig()
    sigma = ukf.SigmaPointConfig()
    q = process_noise(bench.BENCH_DT_S, cfg)
    vt = np.array([math.inf])

    def fx(pts: np.ndarray, dt: float) -> np.ndarray:
        return propagate(pts, dt, vt, cfg)

    xp, pp = ukf.predict(x0[None], p0[None], bench.BENCH_DT_S, fx, q, sigma, STATE_ANGLES)
    x, p = ukf.update(
        xp,
        pp,
        z[None],
        bench.BENCH_R[None],
        lambda s: s[:, :, [0, 1, 4]],
        sigma,
        STATE_ANGLES,
        bench.MEASUREMENT_ANGLES,
    )
    return x[0], p[0]


def _theirs(x0: np.ndarray, p0: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    f = bench.filterpy_filter()
    f.x, f.P = x0.copy(), p0.copy()
    f.predict()
    f.update(z)
    return np.asarray(f.x), np.asarray(f.P)


@needs_filterpy
def test_filterpy_step_is_our_step() -> None:
    step = bench.filterpy_step(1)
    assert step is not None
    (x, p), ((fx, fp),) = bench.own_step(1)(), step()
    np.testing.assert_allclose(fx, x[0], atol=1e-12)
    np.testing.assert_allclose(fp, p[0], atol=1e-12)


@needs_filterpy
def test_filterpy_wraps_the_yaw_as_ours_does() -> None:
    # walking towards -x, facing nearly pi; the torso measured just across the wrap-around
    x0 = np.array([0.0, 0.0, -1.0, 0.0, 3.10])
    z = np.array([-0.025, 0.0, -3.12])
    x, p = _ours(x0, bench.BENCH_P0, z)
    fx, fp = _theirs(x0, bench.BENCH_P0, z)
    np.testing.assert_allclose(fx, x, atol=1e-10)
    np.testing.assert_allclose(fp, p, atol=1e-10)
    assert abs(abs(x[4]) - math.pi) < 0.1  # the estimate stayed near pi, it did not swing through 0


@needs_filterpy
def test_filterpy_without_angle_residuals_would_do_different_work() -> None:
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    x0 = np.array([0.0, 0.0, -1.0, 0.0, 3.10])
    z = np.array([-0.025, 0.0, -3.12])
    sig = ukf.SigmaPointConfig()
    naive = UnscentedKalmanFilter(
        dim_x=5,
        dim_z=3,
        dt=bench.BENCH_DT_S,
        hx=lambda s: s[[0, 1, 4]],
        fx=bench.scalar_motion(MotionConfig()),
        points=MerweScaledSigmaPoints(5, alpha=sig.alpha, beta=sig.beta, kappa=sig.kappa),
    )
    naive.Q, naive.R = process_noise(bench.BENCH_DT_S, MotionConfig()), bench.BENCH_R
    naive.x, naive.P = x0.copy(), bench.BENCH_P0.copy()
    naive.predict()
    naive.update(z)
    x, _ = _ours(x0, bench.BENCH_P0, z)
    assert abs(naive.x[4] - x[4]) > 0.5  # the 6.2 rad innovation pulls it far off


@needs_filterpy
def test_bench_ukf_reports_one_against_one_and_batch_against_loop() -> None:
    out = bench.bench_ukf(3, 40, time.perf_counter)
    assert out["ukf_filters_per_batch"] == 3
    for key in (
        "ukf_one_us_median",
        "filterpy_one_us_median",
        "ukf_batch_per_filter_us_median",
        "filterpy_loop_per_filter_us_median",
    ):
        assert out[key] > 0.0
    assert out["speedup_one"] == pytest.approx(out["filterpy_one_us_median"] / out["ukf_one_us_median"])


@needs_filterpy
def test_filterpy_loop_runs_every_filter() -> None:
    step = bench.filterpy_step(4)
    assert step is not None
    results = step()
    assert len(results) == 4 and all(np.array_equal(r[0], results[0][0]) for r in results)


def test_without_filterpy_its_figures_are_null_with_the_reason(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bench, "filterpy_available", lambda: False)
    out = bench.bench_ukf(2, 40, time.perf_counter)
    assert out["filterpy_one_us_median"] is None and out["filterpy_loop_per_filter_us_median"] is None
    assert "not installed" in out["filterpy_reason"] and out["ukf_one_us_median"] > 0.0


def test_a_scenario_gives_its_people_as_detections_seen_from_the_robot() -> None:
    from attendant.types import DetectionKind
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario("scenario2"))  # the target and a bystander
    people = bench.scenario_detections(scenario, 12, False, 0, np.random.default_rng(0))
    legs = bench.scenario_detections(scenario, 12, True, 0, np.random.default_rng(0))
    assert len(people) == len(legs) == 12
    assert all(len(dets) == 2 and {d.kind for d in dets} == {DetectionKind.PERSON} for _, _, dets in people)
    assert all(len(dets) == 4 and {d.kind for d in dets} == {DetectionKind.LEG} for _, _, dets in legs)
    stamps = [s for s, _, _ in people]
    assert stamps == sorted(stamps) and stamps[1] - stamps[0] == pytest.approx(0.025)
    # in the robot's frame: mapped back with the robot's pose they lie near the people's true places
    from attendant.sim import SimEnv
    from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower

    env = SimEnv(scenario)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=env.config.robot))
    env.reset(0)
    truth = env.truth()
    _, truth = env.step(follower.command(truth))
    stamp, robot, dets = people[0]
    assert stamp == truth.stamp_s and robot == truth.robot
    seen = robot.transform_points(np.array([[d.x_m, d.y_m] for d in dets]))
    true = np.array([[p.pose.x_m, p.pose.y_m] for p in truth.people])
    assert np.max(np.abs(seen - true)) < 0.15  # 0.03 m noise


def test_the_tracker_is_timed_on_every_frame_but_the_first_fifth() -> None:
    from attendant.evaluation.tracking.bench_figures import scenario_tracking_figures
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario("scenario2"))
    frames = bench.scenario_detections(scenario, 25, False, 0, np.random.default_rng(0))
    assert bench.time_tracker_on(frames, time.perf_counter).shape == (20,)
    counted: list[tuple[int, int]] = []
    out = scenario_tracking_figures(
        [scenario, scenario], 20, 40, 2, time.perf_counter, lambda d, t, w="": counted.append((d, t))
    )
    assert [s["people"] for s in out["per_scenario"]] == [2, 2] and out["scenarios"] == 2
    assert out["tracking_ms_median"] > 0 and out["ukf_filters_per_batch"] == 2
    assert counted == [(0, 2), (1, 2), (2, 2)]
