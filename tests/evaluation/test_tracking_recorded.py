"""Tracking a recording and scoring it with CLEAR-MOT: options, their checks, the figures."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from attendant.evaluation.tracking.recorded import (
    ClearMotScoring,
    bearing_window_rad,
    clear_mot,
    evaluate_recorded,
    leg_detector_config,
    report_config,
    static_map_config,
    track_recorded,
    tracker_config,
)
from attendant.evaluation.tracking.recorded_config import RecordedTrackingConfig
from attendant.evaluation.tracking.recording import TrackingRecording
from attendant.types import LaserScan

LEG_RADIUS_M = 0.06
SCANS = 40


def _walker_xy(t_s: float) -> tuple[float, float]:
    return 2.0 + 0.5 * t_s, -1.0 + 0.3 * t_s


def _scan(t_s: float) -> LaserScan:
    """A scanner at the origin seeing one person's two legs and a wall at x = 6 m (768 beams, 270 deg)."""
    n = 768
    inc = math.radians(270.0) / n
    angles = -math.radians(135.0) + inc * np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.minimum(np.where(np.cos(angles) > 0.05, 6.0 / np.cos(angles), np.inf), 11.0)
    px, py = _walker_xy(t_s)
    for dy in (-0.13, 0.13):
        b = px * np.cos(angles) + (py + dy) * np.sin(angles)
        disc = b * b - (px * px + (py + dy) ** 2 - LEG_RADIUS_M**2)
        hit = (disc >= 0) & (b > 0)
        r = np.where(hit, np.minimum(r, b - np.sqrt(np.where(hit, disc, 0.0))), r)
    return LaserScan(t_s, "laser", float(angles[0]), inc, 0.05, 11.0, r)


def _recording() -> TrackingRecording:
    """A walker seen for 4 s at 10 Hz, annotated (id 7) in every third scan."""
    times = [0.1 * k for k in range(SCANS)]
    truth = {k: {7: _walker_xy(times[k])} for k in range(0, SCANS, 3)}
    stamps = tuple(1_000_000_000 + round(t * 1e9) for t in times)
    return TrackingRecording("walk.bag", tuple(_scan(t) for t in times), stamps, None, None, truth)


def _clock(step_s: float = 0.002) -> Callable[[], float]:
    """A clock advancing ``step_s`` per reading: every scan takes ``step_s``."""
    now = [0.0]

    def read() -> float:
        now[0] += step_s
        return now[0]

    return read


@pytest.fixture(scope="module", autouse=True)
def _needs_the_shipped_model() -> None:
    from attendant.perception.detector import default_model_path

    if not default_model_path().exists():
        pytest.skip(f"no shipped leg model at {default_model_path()}")


def test_the_defaults_are_the_command_lines() -> None:
    config = RecordedTrackingConfig()
    assert (config.leg_threshold, config.report_coast_s, config.min_confidence, config.confirm_hits) == (
        0.1,
        math.inf,
        0.5,
        2,
    )
    assert config.model is None and config.static_map and config.warmup_scans == 100
    assert leg_detector_config(config).threshold == 0.1
    assert tracker_config(config).confirm_hits == 2
    assert report_config(config).min_confidence == 0.5
    assert static_map_config(config) is not None
    assert static_map_config(RecordedTrackingConfig(static_map=False)) is None


@pytest.mark.parametrize(
    ("build", "config"),
    [
        (leg_detector_config, RecordedTrackingConfig(leg_threshold=1.5)),
        (tracker_config, RecordedTrackingConfig(confirm_hits=0)),
        (report_config, RecordedTrackingConfig(min_confidence=2.0)),
        (report_config, RecordedTrackingConfig(report_coast_s=-1.0)),
    ],
)
def test_a_bad_option_is_a_value_error_of_its_builder(
    build: Callable[[RecordedTrackingConfig], object], config: RecordedTrackingConfig
) -> None:
    with pytest.raises(ValueError):
        build(config)


def test_the_scoring_options_are_checked() -> None:
    assert bearing_window_rad(ClearMotScoring(0.75)) is None
    assert bearing_window_rad(ClearMotScoring(0.75, bearing_window_deg=(-90.0, 45.0))) == pytest.approx(
        (-math.pi / 2, math.pi / 4)
    )
    for window in ((10.0, -10.0), (5.0, 5.0), (math.nan, 1.0), (-math.inf, 0.0)):
        with pytest.raises(ValueError, match="min < max"):
            bearing_window_rad(ClearMotScoring(0.75, bearing_window_deg=window))
    with pytest.raises(ValueError, match="threshold_m"):
        clear_mot(ClearMotScoring(0.0))


def test_track_recorded_gives_one_result_per_scan_after_the_warm_up() -> None:
    recording = _recording()
    reads = 0

    def counting_clock() -> float:
        nonlocal reads
        reads += 1
        return 0.0

    pending = track_recorded(recording, RecordedTrackingConfig(warmup_scans=10), counting_clock)
    assert reads == 2 * 10  # the warm-up ran, timed twice per scan, before any result was asked for
    results = list(pending)
    assert [r.index for r in results] == list(range(SCANS))
    assert [r.stamp_ns for r in results] == list(recording.stamps_ns)
    last = results[-1].tracks
    x, y = _walker_xy(0.1 * (SCANS - 1))
    assert sum(math.hypot(t.x_m - x, t.y_m - y) < 0.2 for t in last) == 1


def test_evaluate_recorded_scores_the_walker() -> None:
    out = evaluate_recorded(_recording(), RecordedTrackingConfig(), ClearMotScoring(0.75), _clock(0.002))
    annotated = len(range(0, SCANS, 3))
    assert out["frames"] == annotated and out["ground_truth"] == annotated and out["scans"] == SCANS
    assert out["id_switches"] == 0 and out["valid"] + out["misses"] == annotated and out["valid"] >= annotated - 3
    assert out["motp_m"] < 0.1 and out["false_positives"] is not None
    assert out["hz_avg"] == pytest.approx(500.0) and out["hz_worst"] == pytest.approx(500.0)
    assert out["frame"] == "scanner" and out["bearing_window_deg"] is None and out["fp_every_scan"] is False
    assert out["threshold_m"] == 0.75


def test_evaluate_recorded_in_a_bearing_window_scoring_every_scan() -> None:
    scoring = ClearMotScoring(0.75, ignore_false_positives=True, bearing_window_deg=(-90.0, -10.0), fp_every_scan=True)
    out = evaluate_recorded(_recording(), RecordedTrackingConfig(), scoring, _clock())
    inside = [k for k in range(0, SCANS, 3) if math.degrees(math.atan2(*reversed(_walker_xy(0.1 * k)))) <= -10.0]
    assert 0 < len(inside) < len(range(0, SCANS, 3))
    assert out["frames"] == SCANS and out["ground_truth"] == len(inside)
    assert out["false_positives"] is None and out["bearing_window_deg"] == [-90.0, -10.0]
