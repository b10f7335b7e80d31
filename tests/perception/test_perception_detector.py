"""Leg and people detection: pairing, frames, torso orientation, and bad scans in the loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.perception import (
    LegDetector,
    LegDetectorConfig,
    PeopleDetector,
    PeopleDetectorConfig,
    TorsoModelConfig,
    fit_torso,
    fit_torsos,
    load_default_detector,
)
from attendant.perception.detector import merge_close, pair_legs
from attendant.types import DetectionKind, FloatArray, LaserScan, Pose2D


class EveryCandidate:
    """A stand-in classifier: every candidate cluster is a leg with probability 0.9."""

    feature_names_ = ("points",)

    def leg_probability(self, features: FloatArray) -> FloatArray:
        return np.full(features.shape[0], 0.9)

    def predict_proba(self, features: FloatArray) -> FloatArray:
        p = self.leg_probability(features)
        return np.stack([1 - p, p], axis=1)

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {}


def ray_cast(angles: np.ndarray, circles: list[tuple[float, float, float]]) -> np.ndarray:
    r = np.full(angles.shape, np.inf)
    for cx, cy, rad in circles:
        b = np.cos(angles) * cx + np.sin(angles) * cy
        disc = b * b - (cx * cx + cy * cy - rad * rad)
        near = b - np.sqrt(np.maximum(disc, 0.0))
        r = np.where((disc > 0) & (near > 0), np.minimum(r, near), r)
    return r


def ellipse_ranges(
    angles: np.ndarray, centre: tuple[float, float], yaw: float, depth: float, width: float
) -> np.ndarray:
    """Ranges to an ellipse (half-axes ``depth`` along ``yaw``, ``width`` across), inf on a miss."""
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    o = -np.array(centre)
    rot = np.array([[c, s], [-s, c]])
    dl = d @ rot.T / [depth, width]
    ol = rot @ o / [depth, width]
    a = (dl**2).sum(axis=1)
    b = 2 * dl @ ol
    cc = ol @ ol - 1
    disc = b * b - 4 * a * cc
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    return np.where((disc > 0) & (t > 0), t, np.inf)


def utm_angles() -> tuple[float, float, np.ndarray]:
    inc = math.radians(0.25)
    a0 = -math.radians(135.0)
    return a0, inc, a0 + inc * np.arange(1081)


def test_pair_legs_greedy_by_distance() -> None:
    legs = np.array([[0.0, 0.0], [0.3, 0.0], [0.5, 0.0], [5.0, 5.0]])
    pairs = pair_legs(legs, 0.8)
    assert pairs == [(0, None), (1, 2), (3, None)]


def test_people_in_base_frame_through_the_mount() -> None:
    a0, inc, angles = utm_angles()
    legs = [(2.0, 0.15, 0.06), (2.0, -0.15, 0.06)]
    scan = LaserScan(1.0, "rear_shin", a0, inc, 0.1, 30.0, ray_cast(angles, legs), Pose2D(-0.25, 0.0, math.pi), 0.3)
    people = PeopleDetector(LegDetector(EveryCandidate())).detect([scan])
    assert len(people) == 1
    p = people[0]
    assert p.kind is DetectionKind.PERSON and p.frame_id == "base_link"
    # Legs 2 m behind a backward-looking scanner at x = -0.25; the centroid of the visible
    # half circle lies 2 R / pi nearer than the leg's centre.
    assert p.x_m == pytest.approx(-(0.25 + 2.0 - 2 * 0.06 / math.pi), abs=0.01)
    assert p.y_m == pytest.approx(0.0, abs=0.02)
    assert p.score == pytest.approx(0.9)
    assert p.yaw_rad is None


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, 75.0, 90.0, 135.0])
def test_torso_yaw_from_an_ellipse_contour(yaw_deg: float) -> None:
    _, _, angles = utm_angles()
    yaw = math.radians(yaw_deg)
    r = ellipse_ranges(angles, (2.0, 0.5), yaw, 0.13, 0.225)
    hit = np.isfinite(r)
    pts = np.stack([r[hit] * np.cos(angles[hit]), r[hit] * np.sin(angles[hit])], axis=1)
    fit = fit_torso(pts, TorsoModelConfig())
    assert fit is not None
    err = (fit.yaw_rad - yaw + math.pi / 2) % math.pi - math.pi / 2
    assert abs(err) < math.radians(3.0)
    assert math.hypot(fit.x_m - 2.0, fit.y_m - 0.5) < 0.03
    assert -math.pi / 2 <= fit.yaw_rad < math.pi / 2


def test_torsos_fitted_in_one_batch_equal_the_single_fits() -> None:
    _, _, angles = utm_angles()
    contours = []
    for centre, yaw_deg in (((2.0, 0.5), 20.0), ((1.2, -0.8), 100.0), ((3.5, 1.0), 60.0)):
        r = ellipse_ranges(angles, centre, math.radians(yaw_deg), 0.13, 0.225)
        hit = np.isfinite(r)
        contours.append(np.stack([r[hit] * np.cos(angles[hit]), r[hit] * np.sin(angles[hit])], axis=1))
    contours.append(contours[0][:3])  # too few points: None, and the others unaffected
    cfg = TorsoModelConfig()
    batch = fit_torsos(contours, cfg)
    assert batch[3] is None
    for contour, fit in zip(contours[:3], batch[:3], strict=True):
        single = fit_torso(contour, cfg)
        assert single is not None and fit is not None
        assert fit.yaw_rad == pytest.approx(single.yaw_rad, abs=1e-9)
        assert (fit.x_m, fit.y_m) == pytest.approx((single.x_m, single.y_m), abs=1e-9)
        assert fit.rms_m == pytest.approx(single.rms_m, abs=1e-9)
    assert fit_torsos([], cfg) == []


def test_people_get_torso_yaw_from_the_waist_scan() -> None:
    a0, inc, angles = utm_angles()
    mount = Pose2D(0.25, 0.0, 0.0)
    person = (2.0, 0.0)
    yaw = math.radians(60.0)
    legs = [(person[0] + 0.1 * math.sin(yaw), person[1] - 0.1 * math.cos(yaw), 0.06)]
    legs.append((person[0] - 0.1 * math.sin(yaw), person[1] + 0.1 * math.cos(yaw), 0.06))
    shin = LaserScan(0.0, "front_shin", a0, inc, 0.1, 30.0, ray_cast(angles, legs), mount, 0.3)
    waist = LaserScan(
        0.0, "front_waist", a0, inc, 0.1, 30.0, ellipse_ranges(angles, person, yaw, 0.13, 0.225), mount, 0.95
    )
    (p,) = PeopleDetector(LegDetector(EveryCandidate())).detect([shin, waist])
    assert p.yaw_rad is not None and p.yaw_std_rad is not None
    assert abs((p.yaw_rad - yaw + math.pi / 2) % math.pi - math.pi / 2) < math.radians(4.0)
    assert 0.0 < p.yaw_std_rad < math.radians(30.0)


@pytest.mark.parametrize(
    "ranges",
    [np.zeros(0), np.full(1081, np.nan), np.full(1081, -np.inf), np.zeros(1081), np.ones((2, 5)), np.full(7, 1.0)],
)
def test_bad_scans_give_no_detections_and_no_exception(ranges: np.ndarray) -> None:
    det = load_default_detector()
    scan = LaserScan(0.0, "l", -2.3, 0.0044, 0.1, 30.0, ranges, Pose2D(0.0, 0.0, 0.0), 0.3)
    assert det.detect(scan) == []
    assert PeopleDetector(det).detect([scan]) == []


def test_config_validation() -> None:
    with pytest.raises(ValueError):
        LegDetectorConfig(threshold=1.5)
    with pytest.raises(ValueError):
        LegDetectorConfig(split_width_m=0.0)
    with pytest.raises(ValueError):
        PeopleDetectorConfig(pair_distance_m=0.05)
    with pytest.raises(ValueError):
        TorsoModelConfig(half_width_m=0.0)


def test_two_legs_in_one_cluster_give_two_legs() -> None:
    a0, inc, angles = utm_angles()
    legs = [(2.0, 0.075, 0.06), (2.0, -0.075, 0.06)]  # 3 cm apart: one cluster, 0.27 m wide
    scan = LaserScan(0.0, "front_shin", a0, inc, 0.1, 30.0, ray_cast(angles, legs), Pose2D(0.0, 0.0, 0.0), 0.3)
    whole = LegDetector(EveryCandidate(), LegDetectorConfig(split_width_m=math.inf)).detect(scan)
    assert len(whole) == 1 and whole[0].y_m == pytest.approx(0.0, abs=0.01)
    split = LegDetector(EveryCandidate(), LegDetectorConfig(split_width_m=0.25)).detect(scan)
    assert len(split) == 2 and all(d.score == pytest.approx(0.9) for d in split)
    # Each half is one leg's visible arc: its centroid 2 R / pi in front of the leg's centre.
    got = sorted((d.y_m, d.x_m) for d in split)
    for (y, x), (lx, ly, r) in zip(got, sorted(legs, key=lambda leg: leg[1]), strict=True):
        assert y == pytest.approx(ly, abs=0.02)
        assert x == pytest.approx(lx - 2 * r / math.pi, abs=0.02)
    # A single leg is never split.
    one = LaserScan(0.0, "s", a0, inc, 0.1, 30.0, ray_cast(angles, legs[:1]), Pose2D(0.0, 0.0, 0.0), 0.3)
    assert len(LegDetector(EveryCandidate()).detect(one)) == 1


def test_legs_merge_across_scanners_only() -> None:
    # one leg seen by two scanners (0.12 m apart: opposite sides) and two legs of one scan 0.12 m apart
    pts = np.array([[1.0, 0.0], [1.12, 0.0], [3.0, 0.0], [3.12, 0.0]])
    scores = np.array([0.9, 0.6, 0.8, 0.7])
    xy, sc = merge_close(pts, scores, 0.15, np.array([0, 1, 0, 0]))
    assert xy.shape == (3, 2)
    np.testing.assert_allclose(xy[0], [(0.9 * 1.0 + 0.6 * 1.12) / 1.5, 0.0])  # score-weighted, best score kept
    assert sc[0] == 0.9
    np.testing.assert_allclose(xy[1:], pts[2:])  # the same scan's legs stay two
    assert merge_close(pts, scores, 0.15)[0].shape == (2, 2)  # without groups every close pair merges
    with pytest.raises(ValueError, match="groups"):
        merge_close(pts, scores, 0.15, np.array([0, 1]))
    # one scan's leg takes only the nearest of another scan's two legs near it (those stay two)
    three = np.array([[1.0, 0.0], [0.9, 0.0], [1.12, 0.0]])
    xy, _ = merge_close(three, np.array([0.9, 0.8, 0.7]), 0.15, np.array([0, 1, 1]))
    np.testing.assert_allclose(xy, [[(0.9 * 1.0 + 0.8 * 0.9) / 1.7, 0.0], [1.12, 0.0]])
