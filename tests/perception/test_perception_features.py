"""Cluster features against closed-form answers: a circle arc, a straight line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.perception.features import FEATURE_NAMES, CandidateConfig, candidate_clusters, cluster_features
from attendant.perception.segmentation import Segmentation

STEP_RAD = math.radians(0.25)
NEIGHBOURHOOD = (
    "neighbour_distance_m",
    "second_neighbour_distance_m",
    "third_neighbour_distance_m",
    "neighbour_width_ratio",
)


def segmentation_of(clusters: list[np.ndarray]) -> Segmentation:
    pts = np.concatenate(clusters)
    counts = np.array([c.shape[0] for c in clusters])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    r = np.hypot(pts[:, 0], pts[:, 1])
    far = np.full(len(clusters), 10.0)
    return Segmentation(pts, r, np.arange(pts.shape[0]), starts, counts, far, far, STEP_RAD)


def feature(values: np.ndarray, name: str) -> np.ndarray:
    return values[:, FEATURE_NAMES.index(name)]


def test_circle_arc_radius_curvature_and_inscribed_angle() -> None:
    radius = 0.07
    theta = np.linspace(math.pi / 2, 3 * math.pi / 2, 15)  # the half facing a scanner at the origin
    arc = np.stack([2.0 + radius * np.cos(theta), radius * np.sin(theta)], axis=1)
    feats = cluster_features(segmentation_of([arc]), np.array([0]))
    v = feats.values
    assert feature(v, "radius_m")[0] == pytest.approx(radius, rel=1e-9)
    assert feature(v, "circularity_m2")[0] == pytest.approx(0.0, abs=1e-12)
    assert feature(v, "mean_curvature_1pm")[0] == pytest.approx(1.0 / radius, rel=1e-9)
    # Inscribed angle over a half circle is a right angle... plus: constant on an arc.
    assert feature(v, "inscribed_angle_mean_rad")[0] == pytest.approx(math.pi - math.pi / 2, rel=1e-9)
    assert feature(v, "inscribed_angle_std_rad")[0] == pytest.approx(0.0, abs=1e-6)
    assert feature(v, "width_m")[0] == pytest.approx(2 * radius, rel=1e-9)
    assert feature(v, "length_m")[0] == pytest.approx(14 * 2 * radius * math.sin(math.pi / 28), rel=1e-9)
    assert feature(v, "points")[0] == 15
    assert feats.centroids_xy_m[0] == pytest.approx(arc.mean(axis=0))


def test_line_is_linear_with_no_curvature() -> None:
    t = np.linspace(-0.2, 0.2, 21)
    line = np.stack([np.full_like(t, 3.0) + 0.5 * t, t], axis=1)
    v = cluster_features(segmentation_of([line]), np.array([0])).values
    assert feature(v, "linearity_m2")[0] == pytest.approx(0.0, abs=1e-12)
    assert feature(v, "pca_ratio")[0] == pytest.approx(0.0, abs=1e-12)
    assert feature(v, "mean_curvature_1pm")[0] == pytest.approx(0.0, abs=1e-9)
    assert feature(v, "inscribed_angle_mean_rad")[0] == pytest.approx(math.pi, rel=1e-9)
    assert feature(v, "boundary_regularity_m")[0] == pytest.approx(0.0, abs=1e-9)
    assert feature(v, "radius_m")[0] == 2.0  # clipped: a line is a circle of infinite radius
    # std of points uniformly spread along a line of length l: l / sqrt(12) (n -> inf), exact for the grid
    length = math.hypot(0.2, 0.4)
    assert feature(v, "width_m")[0] == pytest.approx(length)


def test_features_are_computed_per_cluster_independently() -> None:
    theta = np.linspace(math.pi / 2, 3 * math.pi / 2, 9)
    arc = np.stack([2.0 + 0.06 * np.cos(theta), 0.06 * np.sin(theta)], axis=1)
    t = np.linspace(-0.1, 0.1, 31)
    line = np.stack([np.full_like(t, 1.0), t], axis=1)
    both = cluster_features(segmentation_of([arc, line, arc + np.array([0.0, 0.5])]), np.array([0, 1, 2])).values
    alone = cluster_features(segmentation_of([line]), np.array([0])).values
    cols = [i for i, n in enumerate(FEATURE_NAMES) if n not in NEIGHBOURHOOD]
    np.testing.assert_allclose(both[1, cols], alone[0, cols], atol=1e-12)
    # Features of the position or of the view (range, line of sight) differ between the two arcs.
    view = (*NEIGHBOURHOOD, "distance_m", "beam_arc_m", "spacing_ratio", "regularity_ratio")
    shape = [i for i, n in enumerate(FEATURE_NAMES) if n not in (*view, "centre_behind_ratio")]
    np.testing.assert_allclose(both[0, shape], both[2, shape], rtol=1e-6, atol=1e-6)
    assert feature(both, "neighbour_distance_m")[0] == pytest.approx(0.5, abs=1e-9)


def test_neighbourhood_features_count_the_nearby_candidates() -> None:
    """A pair of legs has one near candidate; four chair legs 0.4 m apart have three."""
    theta = np.linspace(math.pi / 2, 3 * math.pi / 2, 9)

    def arc(x: float, y: float, radius: float) -> np.ndarray:
        return np.stack([x + radius * np.cos(theta), y + radius * np.sin(theta)], axis=1)

    pair = [arc(2.0, 0.0, 0.06), arc(2.0, 0.3, 0.06)]
    v = cluster_features(segmentation_of(pair), np.array([0, 1])).values
    assert feature(v, "neighbour_distance_m") == pytest.approx([0.3, 0.3])
    assert feature(v, "second_neighbour_distance_m").tolist() == [1.0, 1.0]  # none: the clip value
    assert feature(v, "third_neighbour_distance_m").tolist() == [1.0, 1.0]
    assert feature(v, "neighbour_width_ratio") == pytest.approx([1.0, 1.0])
    chair = [arc(2.0, 0.0, 0.02), arc(2.0, 0.4, 0.02), arc(2.4, 0.0, 0.02), arc(2.4, 0.4, 0.02)]
    c = cluster_features(segmentation_of(chair), np.arange(4)).values
    np.testing.assert_allclose(feature(c, "neighbour_distance_m"), 0.4, atol=1e-9)
    np.testing.assert_allclose(feature(c, "second_neighbour_distance_m"), 0.4, atol=1e-9)
    np.testing.assert_allclose(feature(c, "third_neighbour_distance_m"), 0.4 * math.sqrt(2), atol=1e-9)
    # A leg beside a thin post: the ratio of the nearest neighbour's width to the cluster's own.
    mixed = cluster_features(segmentation_of([arc(2.0, 0.0, 0.06), arc(2.0, 0.3, 0.02)]), np.array([0, 1])).values
    assert feature(mixed, "neighbour_width_ratio") == pytest.approx([1 / 3, 3.0])
    alone = cluster_features(segmentation_of(pair[:1]), np.array([0])).values
    assert feature(alone, "neighbour_width_ratio").tolist() == [0.0]  # no neighbour within 1 m


def test_candidates_filter_small_and_wide_clusters() -> None:
    tiny = np.array([[1.0, 0.0], [1.0, 0.01]])
    wide = np.stack([np.full(50, 2.0), np.linspace(-1.0, 1.0, 50)], axis=1)
    leg = np.stack([np.full(5, 2.0), np.linspace(0.0, 0.1, 5)], axis=1)
    seg = segmentation_of([tiny, wide, leg])
    assert candidate_clusters(seg, CandidateConfig()).tolist() == [2]


def test_degenerate_clusters_have_finite_features() -> None:
    same = np.tile([[1.0, 1.0]], (4, 1))  # four identical points
    v = cluster_features(segmentation_of([same]), np.array([0])).values
    assert np.all(np.isfinite(v))


def test_range_normalised_features_do_not_change_with_range() -> None:
    """The same leg resampled by the beams at 1 m and at 3 m: beam arc and spacing ratio agree."""
    radius = 0.06

    def sampled_leg(range_m: float) -> np.ndarray:
        # Beams every STEP_RAD hitting a circle of ``radius`` centred at (range_m, 0).
        half = math.asin(radius / range_m)
        angles = np.arange(-half + 1e-9, half, STEP_RAD)
        b = range_m * np.cos(angles)
        r = b - np.sqrt(radius * radius - (range_m * np.sin(angles)) ** 2)
        return np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)

    near, far = sampled_leg(1.0), sampled_leg(3.0)
    v = cluster_features(segmentation_of([near, far]), np.array([0, 1])).values
    assert feature(v, "points")[0] > 2.5 * feature(v, "points")[1]
    assert feature(v, "beam_arc_m")[0] == pytest.approx(feature(v, "beam_arc_m")[1], rel=0.12)
    assert feature(v, "spacing_ratio")[0] == pytest.approx(feature(v, "spacing_ratio")[1], rel=0.12)
    # An arc bulging towards the scanner: the circle's centre is behind the points.
    # (The centroid of a half circle lies 2/pi of the radius from the centre; beams
    # sample the middle more densely, so a bit more.)
    assert 0.64 < feature(v, "centre_behind_ratio")[0] < 0.85
    hollow = near * np.array([-1.0, 1.0]) + np.array([2.0, 0.0])  # the far side of the circle
    h = cluster_features(segmentation_of([hollow]), np.array([0])).values
    assert feature(h, "centre_behind_ratio")[0] == pytest.approx(-feature(v, "centre_behind_ratio")[0], abs=0.05)


def test_features_not_needed_are_skipped_and_the_rest_unchanged() -> None:
    theta = np.linspace(math.pi / 2, 3 * math.pi / 2, 9)
    arc = np.stack([2.0 + 0.06 * np.cos(theta), 0.06 * np.sin(theta)], axis=1)
    seg = segmentation_of([arc, arc + np.array([0.0, 0.3])])
    full = cluster_features(seg, np.array([0, 1])).values
    some = cluster_features(seg, np.array([0, 1]), needed=("width_m", "radius_m")).values
    lazy = ("mean_curvature_1pm", "mean_angular_difference_rad", "inscribed_angle_mean_rad", "inscribed_angle_std_rad")
    turning = [FEATURE_NAMES.index(n) for n in lazy]
    rest = [i for i in range(len(FEATURE_NAMES)) if i not in turning]
    assert np.isnan(some[:, turning]).all()
    np.testing.assert_array_equal(some[:, rest], full[:, rest])
    with_lazy = cluster_features(seg, np.array([0, 1]), needed=("mean_curvature_1pm", "inscribed_angle_std_rad")).values
    np.testing.assert_array_equal(with_lazy, full)
