"""Speed benchmarks of the tracker and of one UKF step (own filter and filterpy doing the same work).

The default scene is synthetic: people walk straight lines through the scanner's field with
noisy person detections (torso yaw modulo pi included), or as pairs of leg detections. A
scenario file can stand in for it (:func:`scenario_detections`): its people move as the
simulator moves them (sitting, standing, groups, robot-aware), the robot following the
target on ground truth, and their true poses become the same noisy detections in the
robot's frame, tracked with the robot's true pose.
The filter comparison sets filterpy's ``UnscentedKalmanFilter`` up with our state,
process model, noise, sigma points and angle handling (:func:`filterpy_filter`), so
that one step of each gives the same posterior; it times one filter against one filter
and our batch against a loop of filterpy filters. The clock is an argument; nothing here
is used by the tracker itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.sim import SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.tracking import ukf
from attendant.tracking.motion import STATE_ANGLES, MotionConfig, process_noise, propagate
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.types import Detection, DetectionKind, FloatArray, Pose2D, wrap_angle
from attendant.world.scenario import Scenario


@dataclass(frozen=True)
class StraightWalker:
    """A person at ``start_xy_m`` at time 0, walking at ``velocity_xy_mps`` (facing the walking direction)."""

    start_xy_m: tuple[float, float]
    velocity_xy_mps: tuple[float, float]

    def position(self, t_s: float) -> tuple[float, float]:
        """Position (m) at ``t_s``."""
        return (self.start_xy_m[0] + self.velocity_xy_mps[0] * t_s, self.start_xy_m[1] + self.velocity_xy_mps[1] * t_s)

    @property
    def yaw_rad(self) -> float:
        """Body yaw: the walking direction."""
        return math.atan2(self.velocity_xy_mps[1], self.velocity_xy_mps[0])


def crowd(num_people: int, rng: np.random.Generator) -> list[StraightWalker]:
    """``num_people`` walkers spread over a 10 m x 10 m area in front of the sensor, 0.5-1.5 m/s."""
    people = []
    for _ in range(num_people):
        heading = rng.uniform(-math.pi, math.pi)
        speed = rng.uniform(0.5, 1.5)
        people.append(
            StraightWalker(
                (float(rng.uniform(1.0, 11.0)), float(rng.uniform(-5.0, 5.0))),
                (speed * math.cos(heading), speed * math.sin(heading)),
            )
        )
    return people


def person_detections(
    people: list[StraightWalker], stamp_s: float, rng: np.random.Generator, position_std_m: float, yaw_std_rad: float
) -> list[Detection]:
    """One scan's person detections, with torso yaw known modulo pi."""
    out = []
    for p in people:
        x, y = p.position(stamp_s)
        yaw = wrap_angle(p.yaw_rad + rng.normal(0.0, yaw_std_rad)) % math.pi
        out.append(
            Detection(
                stamp_s,
                "sensor",
                x + rng.normal(0.0, position_std_m),
                y + rng.normal(0.0, position_std_m),
                0.9,
                DetectionKind.PERSON,
                yaw_rad=yaw,
                yaw_std_rad=yaw_std_rad,
            )
        )
    return out


def leg_detections(
    people: list[StraightWalker], stamp_s: float, rng: np.random.Generator, position_std_m: float
) -> list[Detection]:
    """One scan's leg detections: two legs 0.25 m apart across each walker's heading."""
    out = []
    for p in people:
        x, y = p.position(stamp_s)
        c, s = math.cos(p.yaw_rad + math.pi / 2), math.sin(p.yaw_rad + math.pi / 2)
        for side in (-0.125, 0.125):
            out.append(
                Detection(
                    stamp_s,
                    "sensor",
                    x + side * c + rng.normal(0.0, position_std_m),
                    y + side * s + rng.normal(0.0, position_std_m),
                    0.8,
                    DetectionKind.LEG,
                )
            )
    return out


def bench_tracker(
    num_people: int, num_scans: int, legs: bool, clock: Callable[[], float], rng: np.random.Generator
) -> float:
    """Median time (ms) of one :meth:`PeopleTracker.update` with ``num_people`` people at 40 Hz."""
    people = crowd(num_people, rng)
    tracker = PeopleTracker(TrackerConfig())
    times = []
    for k in range(num_scans):
        t = 0.025 * k
        dets = leg_detections(people, t, rng, 0.02) if legs else person_detections(people, t, rng, 0.03, 0.2)
        start = clock()
        tracker.update(dets, t, None)
        times.append(clock() - start)
    return float(np.median(times[num_scans // 5 :]) * 1e3)


ScenarioFrame = tuple[float, Pose2D, list[Detection]]
"""One step of a scenario as the tracker gets it: stamp (s), the robot's true pose (map), detections (base frame)."""


def scenario_detections(
    scenario: Scenario, num_scans: int, legs: bool, seed: int, rng: np.random.Generator
) -> list[ScenarioFrame]:
    """``num_scans`` steps of ``scenario`` (episode ``seed``): every person as noisy detections in the robot's frame.

    The simulator moves the people and the robot follows the target on ground truth; each
    step's true torso poses (or legs, with ``legs``) become detections with the noise of the
    synthetic scene (:func:`person_detections`, :func:`leg_detections`), seen from the robot.
    """
    env = SimEnv(scenario)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=env.config.robot))
    env.reset(seed)
    truth = env.truth()
    frames: list[ScenarioFrame] = []
    for _ in range(num_scans):
        _, truth = env.step(follower.command(truth))
        to_base = truth.robot.inverse()
        dets: list[Detection] = []
        for person in truth.people:
            if legs:
                xy: FloatArray = to_base.transform_points(np.asarray(person.legs_xy_m, dtype=np.float64))
                xy = xy + rng.normal(0.0, 0.02, size=xy.shape)
                dets += [Detection(truth.stamp_s, "base", float(x), float(y), 0.8, DetectionKind.LEG) for x, y in xy]
                continue
            local = to_base.compose(person.pose)
            yaw = wrap_angle(local.yaw_rad + rng.normal(0.0, 0.2)) % math.pi
            dets.append(
                Detection(
                    truth.stamp_s,
                    "base",
                    local.x_m + rng.normal(0.0, 0.03),
                    local.y_m + rng.normal(0.0, 0.03),
                    0.9,
                    DetectionKind.PERSON,
                    yaw_rad=yaw,
                    yaw_std_rad=0.2,
                )
            )
        frames.append((truth.stamp_s, truth.robot, dets))
    return frames


def time_tracker_on(frames: Sequence[ScenarioFrame], clock: Callable[[], float]) -> FloatArray:
    """Time (ms) of each :meth:`PeopleTracker.update` over ``frames`` but the first fifth (tracks being born)."""
    tracker = PeopleTracker(TrackerConfig())
    times = np.zeros(len(frames))
    for k, (stamp_s, robot, dets) in enumerate(frames):
        start = clock()
        tracker.update(dets, stamp_s, robot)
        times[k] = clock() - start
    return times[len(frames) // 5 :] * 1e3


BENCH_DT_S = 0.025
"""Time step of the timed predict + update (s): one 40 Hz scan."""

BENCH_X0 = np.array([0.0, 0.0, 1.0, 0.0, 0.1])
"""State ``[x_m, y_m, vx_mps, vy_mps, yaw_rad]`` each timed step starts from (a walker at 1 m/s)."""

BENCH_P0 = np.diag([0.01, 0.01, 0.1, 0.1, 0.05])
"""Covariance each timed step starts from."""

BENCH_Z = np.array([0.025, 0.0, 0.1])
"""The measurement ``[x_m, y_m, torso_yaw_rad]`` of each timed update."""

BENCH_R = np.diag([0.0064, 0.0064, 0.04])
"""Measurement noise (m^2, m^2, rad^2)."""

MEASUREMENT_ANGLES = np.array([False, False, True])
"""Which measured components are angles (the torso yaw)."""


def _hx_points(pts: np.ndarray) -> np.ndarray:
    """The measurement model on sigma points ``(T, K, 5) -> (T, K, 3)``: position and body yaw."""
    return pts[:, :, [0, 1, 4]]


def own_step(num_filters: int = 1) -> Callable[[], tuple[np.ndarray, np.ndarray]]:
    """One predict + update of ``num_filters`` of our filters in one batch, from the bench state."""
    cfg = MotionConfig()
    sigma = ukf.SigmaPointConfig()
    x = np.tile(BENCH_X0, (num_filters, 1))
    p = np.tile(BENCH_P0, (num_filters, 1, 1))
    q = process_noise(BENCH_DT_S, cfg)
    vt = np.full(num_filters, math.inf)
    z = np.tile(BENCH_Z, (num_filters, 1))
    r = np.tile(BENCH_R, (num_filters, 1, 1))

    def fx(pts: np.ndarray, dt: float) -> np.ndarray:
        return propagate(pts, dt, vt, cfg)

    def step() -> tuple[np.ndarray, np.ndarray]:
        xp, pp = ukf.predict(x, p, BENCH_DT_S, fx, q, sigma, STATE_ANGLES)
        return ukf.update(xp, pp, z, r, _hx_points, sigma, STATE_ANGLES, MEASUREMENT_ANGLES)

    return step


def scalar_motion(cfg: MotionConfig) -> Callable[[np.ndarray, float], np.ndarray]:
    """Our process model (:func:`propagate`, undamped) for one state ``(5,)``: filterpy calls it per sigma point."""
    span = cfg.yaw_follow_full_speed_mps - cfg.yaw_follow_min_speed_mps
    pull_time = cfg.yaw_follow_time_s

    def fx(s: np.ndarray, dt: float) -> np.ndarray:
        speed = math.hypot(s[2], s[3])
        g = min(1.0, max(0.0, (speed - cfg.yaw_follow_min_speed_mps) / span))
        pull = 1.0 - math.exp(-dt / pull_time)
        yaw = s[4] + g * pull * wrap_angle(math.atan2(s[3], s[2]) - s[4])
        return np.array([s[0] + s[2] * dt, s[1] + s[3] * dt, s[2], s[3], yaw])

    return fx


def _circular_mean(angle_index: int) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """filterpy's ``x_mean_fn`` / ``z_mean_fn``: the weighted mean, circular on ``angle_index``."""

    def mean(sigmas: np.ndarray, wm: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.dot(wm, sigmas)
        a = sigmas[:, angle_index]
        out[angle_index] = math.atan2(float(np.dot(wm, np.sin(a))), float(np.dot(wm, np.cos(a))))
        return out

    return mean


def _wrapped_residual(angle_index: int) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """filterpy's ``residual_x`` / ``residual_z`` (and the sigma points' ``subtract``): wrapped on ``angle_index``."""

    def residual(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d: np.ndarray = np.subtract(a, b)
        d[angle_index] = wrap_angle(float(d[angle_index]))
        return d

    return residual


def _wrapped_add(x: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """filterpy's ``state_add``: the sum, body yaw wrapped (ours wraps the posterior too)."""
    out: np.ndarray = np.add(x, dx)
    out[4] = wrap_angle(float(out[4]))
    return out


def filterpy_available() -> bool:
    """Whether the optional peer ``filterpy`` is importable."""
    import importlib.util

    return importlib.util.find_spec("filterpy") is not None


def filterpy_filter() -> Any:
    """filterpy's ``UnscentedKalmanFilter`` set up to do our filter's work.

    The same state and process model (per sigma point), process and measurement noise,
    van der Merwe sigma points with our alpha, beta, kappa (Cholesky square root, as
    ours), the body yaw averaged on the circle and its residuals wrapped (state and
    measurement: ``x_mean_fn``, ``z_mean_fn``, ``residual_x``, ``residual_z``, the sigma
    points' ``subtract``), the posterior yaw wrapped (``state_add``). Like ours its
    predict draws fresh sigma points around the prior for the update.
    """
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    cfg = MotionConfig()
    sig = ukf.SigmaPointConfig()
    points = MerweScaledSigmaPoints(5, alpha=sig.alpha, beta=sig.beta, kappa=sig.kappa, subtract=_wrapped_residual(4))

    def hx(s: np.ndarray) -> np.ndarray:
        return s[[0, 1, 4]]

    filt = UnscentedKalmanFilter(
        dim_x=5,
        dim_z=3,
        dt=BENCH_DT_S,
        hx=hx,
        fx=scalar_motion(cfg),
        points=points,
        x_mean_fn=_circular_mean(4),
        z_mean_fn=_circular_mean(2),
        residual_x=_wrapped_residual(4),
        residual_z=_wrapped_residual(2),
        state_add=_wrapped_add,
    )
    filt.Q = process_noise(BENCH_DT_S, cfg)
    filt.R = BENCH_R.copy()
    return filt


def filterpy_step(num_filters: int = 1) -> Callable[[], list[tuple[np.ndarray, np.ndarray]]] | None:
    """One predict + update of each of ``num_filters`` filterpy filters in a loop, from the bench state.

    None when filterpy is not installed.
    """
    if not filterpy_available():
        return None
    filters = [filterpy_filter() for _ in range(num_filters)]

    def step() -> list[tuple[np.ndarray, np.ndarray]]:
        out = []
        for f in filters:
            f.x = BENCH_X0.copy()
            f.P = BENCH_P0.copy()
            f.predict()
            f.update(BENCH_Z)
            out.append((f.x, f.P))
        return out

    return step


def _median_us(steps: Sequence[Callable[[], object]], repeats: int, clock: Callable[[], float]) -> list[float]:
    """Median time (us) of one call of each of ``steps``, timed in turn ``repeats`` times.

    The steps alternate call by call, so that a change of machine load while timing hits
    each of them alike; ``max(10, repeats // 10)`` untimed rounds come first.
    """
    for _ in range(max(10, repeats // 10)):
        for step in steps:
            step()
    times = np.zeros((len(steps), repeats))
    for k in range(repeats):
        for i, step in enumerate(steps):
            start = clock()
            step()
            times[i, k] = clock() - start
    return [float(v) for v in np.median(times, axis=1) * 1e6]


def bench_ukf(num_filters: int, repeats: int, clock: Callable[[], float]) -> dict[str, Any]:
    """Median times (us) of one predict + update (position and torso yaw), ours and filterpy's.

    One filter against one filter (``ukf_one_us_median``, ``filterpy_one_us_median``), and
    per filter of ``num_filters`` at once: our batch against a loop of filterpy filters
    (``ukf_batch_per_filter_us_median``, ``filterpy_loop_per_filter_us_median``); each batch
    is timed ``repeats // 4`` times. Ours and filterpy's alternate call by call
    (:func:`_median_us`). filterpy's figures are None when it is not installed.
    """
    batch_repeats = max(10, repeats // 4)
    one, loop = filterpy_step(1), filterpy_step(num_filters)
    out: dict[str, Any] = {
        "ukf_filters_per_batch": num_filters,
        "timing": "ours and filterpy's alternating call by call",
    }
    if one is None or loop is None:
        own_one, own_batch = (
            _median_us([own_step(1)], repeats, clock)[0],
            _median_us([own_step(num_filters)], batch_repeats, clock)[0],
        )
        out.update(
            {
                "ukf_one_us_median": own_one,
                "ukf_batch_per_filter_us_median": own_batch / num_filters,
                "filterpy_one_us_median": None,
                "filterpy_loop_per_filter_us_median": None,
                "filterpy_reason": "filterpy is not installed (pip install filterpy==2.0.0, the peers extra)",
            }
        )
        return out
    from importlib.metadata import version

    own_one, fp_one = _median_us([own_step(1), one], repeats, clock)
    own_batch, fp_loop = _median_us([own_step(num_filters), loop], batch_repeats, clock)
    out.update(
        {
            "filterpy_version": version("filterpy"),
            "ukf_one_us_median": own_one,
            "filterpy_one_us_median": fp_one,
            "ukf_batch_per_filter_us_median": own_batch / num_filters,
            "filterpy_loop_per_filter_us_median": fp_loop / num_filters,
            "speedup_one": fp_one / own_one,
            "speedup_batch": fp_loop / own_batch,
        }
    )
    return out
