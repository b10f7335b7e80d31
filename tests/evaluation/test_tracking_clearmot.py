"""CLEAR-MOT on hand-made frames with known answers."""

from __future__ import annotations

import math

import pytest

from attendant.evaluation.tracking.clearmot import ClearMot, in_bearing_window


def test_perfect_tracking_gives_mota_one_and_the_mean_distance() -> None:
    m = ClearMot(0.75)
    for k in range(3):
        m.add_frame({1: (k, 0.0), 2: (k, 5.0)}, {10: (k + 0.1, 0.0), 20: (k, 5.2)})
    r = m.result()
    assert (r.frames, r.ground_truth, r.valid, r.id_switches, r.misses, r.false_positives) == (3, 6, 6, 0, 0, 0)
    assert r.mota == 1.0
    assert r.motp_m == pytest.approx(0.15)


def test_a_person_taken_over_by_another_track_is_one_id_switch() -> None:
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0)}, {10: (0.0, 0.1)})
    m.add_frame({1: (0.5, 0.0)}, {11: (0.5, 0.1)})  # track 10 gone, 11 takes over
    m.add_frame({1: (1.0, 0.0)}, {11: (1.0, 0.1)})  # no second switch
    r = m.result()
    assert (r.valid, r.id_switches, r.misses, r.false_positives) == (3, 1, 0, 0)
    assert r.mota == pytest.approx(1 - 1 / 3)


def test_a_kept_correspondence_wins_over_a_closer_track() -> None:
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0)}, {10: (0.5, 0.0)})
    m.add_frame({1: (0.0, 0.0)}, {10: (0.6, 0.0), 11: (0.1, 0.0)})
    r = m.result()
    assert (r.valid, r.id_switches, r.false_positives) == (2, 0, 1)
    assert r.motp_m == pytest.approx(0.55)


def test_correspondence_beyond_the_threshold_is_dropped_and_counts_a_switch() -> None:
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0)}, {10: (0.0, 0.0)})
    m.add_frame({1: (0.0, 0.0)}, {10: (0.8, 0.0), 11: (0.2, 0.0)})
    r = m.result()
    assert (r.valid, r.id_switches, r.misses, r.false_positives) == (2, 1, 0, 1)


def test_miss_and_false_positive_and_negative_mota() -> None:
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0)}, {10: (1.0, 0.0)})
    r = m.result()
    assert (r.valid, r.misses, r.false_positives) == (0, 1, 1)
    assert r.mota == -1.0
    assert math.isnan(r.motp_m)
    ignored = ClearMot(0.75, ignore_false_positives=True)
    ignored.add_frame({1: (0.0, 0.0)}, {10: (1.0, 0.0)})
    assert ignored.result().false_positives == 0
    assert ignored.result().mota == 0.0


def test_hungarian_matching_finds_the_assignment_greedy_matching_misses() -> None:
    # Greedy (closest first) pairs person 1 with track A (0.55 m) and leaves person 2 unmatched;
    # the optimal assignment within 0.75 m matches both: 1-B (0.70) and 2-A (0.65).
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0), 2: (1.2, 0.0)}, {100: (0.55, 0.0), 200: (-0.7, 0.0)})
    r = m.result()
    assert (r.valid, r.misses, r.false_positives) == (2, 0, 0)
    assert r.motp_m == pytest.approx((0.70 + 0.65) / 2)


def test_swapping_two_tracks_counts_two_switches() -> None:
    m = ClearMot(0.75)
    m.add_frame({1: (0.0, 0.0), 2: (3.0, 0.0)}, {10: (0.0, 0.0), 20: (3.0, 0.0)})
    m.add_frame({1: (0.0, 0.0), 2: (3.0, 0.0)}, {10: (3.0, 0.0), 20: (0.0, 0.0)})
    assert m.result().id_switches == 2


def test_invalid_threshold_is_rejected() -> None:
    with pytest.raises(ValueError):
        ClearMot(0.0)


def test_bearing_window_is_closed_and_in_the_scanner_frame() -> None:
    lo, hi = math.radians(-80.0), math.radians(12.0)
    assert in_bearing_window((1.0, 0.0), lo, hi)
    assert in_bearing_window((math.cos(hi), math.sin(hi)), lo, hi + 1e-12)
    assert not in_bearing_window((1.0, 0.5), lo, hi)  # 26.6 deg
    assert not in_bearing_window((-1.0, -0.1), lo, hi)  # behind the scanner
