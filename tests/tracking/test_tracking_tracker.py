"""The multi-person tracker: association through crossings, life cycle, frames and bad input."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from attendant.evaluation.tracking.bench import StraightWalker, leg_detections, person_detections
from attendant.tracking.association import assign, gated_costs, shadowed
from attendant.tracking.measurements import pair_legs
from attendant.tracking.static_map import MapBirthFilter
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.types import Detection, DetectionKind, Pose2D, Track
from attendant.world.grid import OccupancyGrid


def _ids_per_person(
    people: list[StraightWalker],
    tracker: PeopleTracker,
    dets_fn: Callable[[float], list[Detection]],
    steps: int,
    dt: float,
) -> list[set[int]]:
    seen: list[set[int]] = [set() for _ in people]
    for k in range(steps):
        t = k * dt
        tracks = tracker.update(dets_fn(t), t, None)
        if k < 10:
            continue
        xy = [p.position(t) for p in people]
        for i, (x, y) in enumerate(xy):
            near = [tr for tr in tracks if math.hypot(tr.x_m - x, tr.y_m - y) < 0.4]
            assert near, f"person {i} untracked at t={t:.2f}"
            alone = all(math.hypot(x - ox, y - oy) > 1.0 for j, (ox, oy) in enumerate(xy) if j != i)
            if alone:  # identity is read where it is unambiguous; the ids must survive the crossings
                seen[i].add(min(near, key=lambda tr: math.hypot(tr.x_m - x, tr.y_m - y)).track_id)
    return seen


def test_gnn_assignment_prefers_the_global_optimum() -> None:
    # Track 0 is nearest to measurement 0, but giving it measurement 1 frees measurement 0 for track 1.
    tracks = np.array([[0.0, 0.0], [-0.5, 0.0]])
    cov = np.stack([np.eye(2) * 0.04] * 2)
    meas = np.array([[-0.2, 0.0], [0.3, 0.0]])
    cost, ok = gated_costs(tracks, cov, meas, np.full(2, 0.01), 13.8, np.ones(2), use_log_det=False)
    t, d = assign(cost, ok)
    assert dict(zip(t.tolist(), d.tolist(), strict=True)) == {0: 1, 1: 0}
    far = np.array([[5.0, 5.0]])
    cost, ok = gated_costs(tracks, cov, far, np.full(1, 0.01), 13.8, np.ones(2), use_log_det=False)
    assert assign(cost, ok)[0].size == 0


def test_legs_pair_by_mutual_nearness() -> None:
    legs = np.array([[0.0, 0.0], [0.2, 0.0], [3.0, 0.0], [3.3, 0.0], [6.0, 0.0]])
    groups = sorted(pair_legs(legs, 0.7))
    assert groups == [(0, 1), (2, 3), (4,)]


@pytest.mark.parametrize("legs", [False, True])
def test_crossing_people_keep_their_ids(legs: bool) -> None:
    rng = np.random.default_rng(1)
    people = [
        StraightWalker((-3.0, -3.0), (1.2, 1.2)),
        StraightWalker((3.0, -3.6), (-1.2, 1.2)),  # crosses the first at 0.6 m
        StraightWalker((0.0, -4.45), (0.0, 1.3)),  # passes the second at 0.6 m
    ]
    tracker = PeopleTracker(TrackerConfig())

    def dets(t: float) -> list[Detection]:
        return leg_detections(people, t, rng, 0.02) if legs else person_detections(people, t, rng, 0.04, 0.2)

    seen = _ids_per_person(people, tracker, dets, steps=200, dt=0.025)
    assert all(len(s) == 1 for s in seen), seen
    assert len(set.union(*seen)) == 3


def test_people_passing_close_in_opposite_directions_keep_their_ids() -> None:
    rng = np.random.default_rng(2)
    people = [StraightWalker((-3.0, 0.0), (1.3, 0.0)), StraightWalker((3.0, 0.45), (-1.3, 0.0))]
    tracker = PeopleTracker(TrackerConfig())
    seen = _ids_per_person(people, tracker, lambda t: person_detections(people, t, rng, 0.04, 0.2), 180, 0.025)
    assert [len(s) for s in seen] == [1, 1]


def test_body_yaw_resolves_the_torso_half_turn_with_motion() -> None:
    rng = np.random.default_rng(4)
    person = StraightWalker((0.0, 0.0), (-1.0, 0.4))
    tracker = PeopleTracker(TrackerConfig())
    for k in range(120):
        t = k * 0.025
        tracks = tracker.update(person_detections([person], t, rng, 0.03, 0.15), t, None)
    err = math.remainder(tracks[0].yaw_rad - person.yaw_rad, 2 * math.pi)
    assert abs(err) < math.radians(10)


def _one_person(t: float, x: float = 2.0, y: float = 0.0) -> list[Detection]:
    return [Detection(t, "laser", x, y, 0.9)]


def test_confirmation_coasting_and_deletion() -> None:
    cfg = TrackerConfig(confirm_hits=3, max_coast_s=1.0)
    tracker = PeopleTracker(cfg)
    assert tracker.update(_one_person(0.0), 0.0) == []
    assert tracker.update(_one_person(0.1), 0.1) == []
    confirmed = tracker.update(_one_person(0.2), 0.2)
    assert len(confirmed) == 1 and not confirmed[0].coasting
    coasting = tracker.update([], 0.9)
    assert len(coasting) == 1 and coasting[0].coasting
    assert tracker.update([], 1.3) == []


def test_single_spurious_detections_never_become_tracks() -> None:
    rng = np.random.default_rng(5)
    tracker = PeopleTracker(TrackerConfig())
    for k in range(100):
        t = k * 0.1
        x, y = rng.uniform(-10, 10, size=2)
        assert tracker.update([Detection(t, "laser", float(x), float(y), 0.9)], t) == []


def test_out_of_order_scans_are_ignored_and_gaps_bridged_or_reset() -> None:
    tracker = PeopleTracker(TrackerConfig(max_coast_s=2.0))
    for k in range(10):
        tracks = tracker.update(_one_person(0.1 * k, 2.0 + 0.1 * k), 0.1 * k)
    (before,) = tracks
    stale = tracker.update(_one_person(0.5, 9.0), 0.5)
    assert [t.track_id for t in stale] == [before.track_id] and stale[0].x_m == before.x_m
    assert tracker.health.out_of_order_scans == 1
    assert tracker.update(_one_person(math.nan, 1.0), math.nan) == stale
    # A 1.5 s gap is bridged; a 5 s gap deletes the track and a new one starts.
    (bridged,) = tracker.update(_one_person(2.4, 2.0 + 0.1 * 24), 2.4)
    assert bridged.track_id == before.track_id
    assert tracker.update(_one_person(7.4, 3.0), 7.4) == []


def test_odometry_jump_moves_the_tracks_with_the_robot() -> None:
    tracker = PeopleTracker(TrackerConfig())
    pose = Pose2D(1.0, 1.0, 0.3)
    for k in range(10):
        tracks = tracker.update(_one_person(0.1 * k, 2.0, 0.5), 0.1 * k, pose)
    (track,) = tracks
    assert track.frame_id == "odom"
    assert (track.x_m, track.y_m) == pytest.approx(pose.transform_points(np.array([[2.0, 0.5]]))[0], abs=0.05)
    jumped = Pose2D(11.0, -4.0, 2.0)
    (after,) = tracker.update(_one_person(1.0, 2.0, 0.5), 1.0, jumped)
    assert after.track_id == track.track_id and not after.coasting
    assert (after.x_m, after.y_m) == pytest.approx(jumped.transform_points(np.array([[2.0, 0.5]]))[0], abs=0.05)
    assert tracker.health.odometry_jumps == 1


def test_zero_people_and_fifty_clusters() -> None:
    rng = np.random.default_rng(6)
    tracker = PeopleTracker(TrackerConfig())
    assert tracker.update([], 0.0) == []
    clutter_xy = rng.uniform(-8, 8, size=(50, 2))
    for k in range(1, 60):
        t = 0.025 * k
        dets = [
            Detection(t, "laser", float(x), float(y), 0.6, DetectionKind.LEG)
            for x, y in clutter_xy + rng.normal(0, 0.01, (50, 2))
        ]
        tracks = tracker.update(dets, t)
    assert 20 <= len(tracks) <= 50  # static clutter is tracked consistently (legs paired), nothing raises
    assert len({t.track_id for t in tracks}) == len(tracks)
    bad = [Detection(2.0, "laser", math.nan, 0.0, 0.9), Detection(2.0, "laser", 1.0, math.inf, 0.9)]
    assert isinstance(tracker.update(bad, 2.0), list)


def test_no_track_starts_on_a_static_obstacle() -> None:
    data = np.zeros((100, 100), dtype=np.int8)
    data[:, 50] = 100  # a wall at x = 5.0-5.1 m
    grid = OccupancyGrid(data, 0.1, Pose2D(0.0, 0.0, 0.0))
    tracker = PeopleTracker(TrackerConfig(), birth_filter=MapBirthFilter(grid, clearance_m=0.15))
    for k in range(10):
        t = 0.1 * k
        tracks = tracker.update(
            [Detection(t, "m", 5.05, 3.0, 0.9), Detection(t, "m", 2.0, 3.0, 0.9)], t, Pose2D(0, 0, 0)
        )
    assert [(round(t.x_m), round(t.y_m)) for t in tracks] == [(2, 3)]


def test_tracks_are_reported_with_their_state() -> None:
    tracker = PeopleTracker(TrackerConfig())
    for k in range(40):
        tracks: list[Track] = tracker.update(_one_person(0.05 * k, 1.0 + 0.05 * k), 0.05 * k)
    (t,) = tracks
    assert t.vx_mps == pytest.approx(1.0, abs=0.1) and abs(t.vy_mps) < 0.1
    assert t.covariance.shape == (5, 5) and 0.5 < t.confidence <= 1.0


def test_track_in_a_moving_frame_round_trips() -> None:
    from attendant.tracking.frames import track_in_frame

    track = Track(3, 1.0, "odom", 4.0, 2.0, 1.0, 0.5, 0.3, np.diag([0.01, 0.04, 0.1, 0.2, 0.05]))
    frame = Pose2D(1.0, -1.0, math.pi / 2)
    local = track_in_frame(track, frame, "laser")
    assert local.frame_id == "laser"
    assert (local.x_m, local.y_m) == pytest.approx((3.0, -3.0))
    assert (local.vx_mps, local.vy_mps) == pytest.approx((0.5, -1.0))
    assert local.yaw_rad == pytest.approx(0.3 - math.pi / 2)
    assert np.diag(local.covariance) == pytest.approx([0.04, 0.01, 0.2, 0.1, 0.05])
    back = track_in_frame(local, frame.inverse(), "odom")
    assert (back.x_m, back.y_m, back.vx_mps, back.vy_mps) == pytest.approx((4.0, 2.0, 1.0, 0.5))


def _hidden_then_someone_in_front(cfg: TrackerConfig) -> list[list[tuple[int, float, bool]]]:
    """A person walks away from the sensor (at the origin) at 0.3 m/s to x = 3 m and is hidden from t = 2.1 s;
    from t = 2.5 s someone stands at x = 2.6 m on the same line of sight, nearer than where the person was last
    seen, and within the gate of their coasting track. Returns every track ``(id, x_m, coasting)`` after each scan."""
    tracker = PeopleTracker(cfg)
    out = []
    for k in range(36):
        t = 0.1 * k
        dets = [Detection(t, "base", 2.4 + 0.3 * t, 0.0, 0.9)] if k <= 20 else []
        if k >= 25:
            dets.append(Detection(t, "base", 2.6, 0.05, 0.9))
        tracker.update(dets, t, None)
        out.append([(tr.track_id, tr.x_m, tr.coasting) for tr in tracker.all_tracks()])
    return out


def test_a_coasting_track_takes_no_detection_in_its_shadow_and_the_one_there_gets_a_track() -> None:
    scans = _hidden_then_someone_in_front(TrackerConfig())
    for tracks in scans[25:]:
        first = next(tr for tr in tracks if tr[0] == 1)
        assert first[2] and first[1] > 3.0  # the hidden person's track coasts on where they were
        assert any(i != 1 and abs(x - 2.64) < 0.1 and not c for i, x, c in tracks)
    # Without the shadow test the coasting track jumps onto whoever hides the person.
    old = _hidden_then_someone_in_front(
        TrackerConfig(shadow_margin_m=None, coasting_blocks_births=True, max_gate_distance_m=0.45)
    )
    assert [(i, c) for i, _, c in old[-1]] == [(1, False)] and abs(old[-1][0][1] - 2.64) < 0.1


def test_shadowed_is_the_strip_in_front_of_a_coasting_track_on_its_line_of_sight() -> None:
    tracks = np.array([[4.0, 0.0], [4.0, 0.0]])
    v = np.array([[1.0, 0.0], [1.0, 0.0]])
    coast = np.array([1.0, 0.0])  # the second was measured last scan: never shadowed
    tau = 1.5
    last_x = 4.0 - 1.0 * tau * math.expm1(1.0 / tau)  # where the first was last measured (about 3.42 m)
    meas = np.array([[2.0, 0.1], [last_x - 0.25, 0.0], [2.0, 0.6], [5.0, 0.0], [-1.0, 0.0]])
    shade = shadowed(tracks, v, coast, tau, (0.0, 0.0), meas, 0.3, 0.4)
    assert shade.shape == (2, 5)
    # in front, on the line; not within the margin of the last position; not aside, behind, or behind the sensor
    assert shade[0].tolist() == [True, False, False, False, False]
    assert not shade[1].any()
    moved = shadowed(tracks + 10.0, v, coast, tau, (10.0, 10.0), meas + 10.0, 0.3, 0.4)
    assert (moved == shade).all()  # only positions relative to the sensor count
