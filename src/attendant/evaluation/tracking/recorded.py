"""Detection and tracking over a recorded bag, and its CLEAR-MOT scores against the bag's ground truth.

``attendant track`` writes the tracks of :func:`track_recorded`; ``attendant eval tracking``
prints :func:`evaluate_recorded`. The recording comes from
``attendant.io.tracking_bags.load_recording``; the options from
:class:`~attendant.evaluation.tracking.recorded_config.RecordedTrackingConfig`, whose values
the builders below check (each raises ``ValueError`` for a bad one).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from attendant.evaluation.tracking.clearmot import ClearMot, in_bearing_window
from attendant.evaluation.tracking.recorded_config import RecordedTrackingConfig
from attendant.evaluation.tracking.recording import TrackingRecording
from attendant.evaluation.tracking.run import ReportConfig, ScanDetector, ScanTracks, track_recording
from attendant.perception import LegDetectorConfig, load_detector
from attendant.perception.detector import default_model_path
from attendant.tracking.static_map import OnlineStaticMapConfig
from attendant.tracking.tracker import TrackerConfig


def leg_detector_config(config: RecordedTrackingConfig) -> LegDetectorConfig:
    """The leg detector's settings of ``config`` (``ValueError`` for a threshold outside [0, 1])."""
    return LegDetectorConfig(threshold=config.leg_threshold)


def tracker_config(config: RecordedTrackingConfig) -> TrackerConfig:
    """The tracker's settings of ``config`` (``ValueError`` for a bad ``confirm_hits``)."""
    return TrackerConfig(confirm_hits=config.confirm_hits)


def report_config(config: RecordedTrackingConfig) -> ReportConfig:
    """Which tracks ``config`` reports (``ValueError`` for a negative coast time or a confidence outside [0, 1])."""
    return ReportConfig(max_coast_s=config.report_coast_s, min_confidence=config.min_confidence)


def static_map_config(config: RecordedTrackingConfig) -> OnlineStaticMapConfig | None:
    """The online static map of ``config``, or ``None`` without one."""
    return OnlineStaticMapConfig() if config.static_map else None


def recorded_detector(config: RecordedTrackingConfig) -> ScanDetector:
    """``detect(scan) -> legs`` (scan frame) with the model and leg threshold of ``config``."""
    path = default_model_path() if config.model is None else config.model
    return load_detector(path, leg_detector_config(config)).detect


def _head(recording: TrackingRecording, scans: int) -> TrackingRecording:
    """The first ``scans`` scans of ``recording``, without ground truth."""
    n = min(len(recording.scans), scans)
    return dataclasses.replace(
        recording,
        scans=recording.scans[:n],
        stamps_ns=recording.stamps_ns[:n],
        sensor_poses=None if recording.sensor_poses is None else recording.sensor_poses[:n],
        ground_truth={},
    )


def track_recorded(
    recording: TrackingRecording, config: RecordedTrackingConfig, clock: Callable[[], float]
) -> Iterator[ScanTracks]:
    """The tracker's results over ``recording``, one per scan, with the detector and options of ``config``.

    A throwaway run over the first ``config.warmup_scans`` scans comes first (when this
    function is called, before the results are iterated), so that the process's one-off
    loading does not count as the time of one scan. ``clock()`` (s) times each scan's
    detection and tracking (``ScanTracks.seconds``).
    """
    detect = recorded_detector(config)

    def run(part: TrackingRecording) -> Iterator[ScanTracks]:
        return track_recording(
            part, detect, tracker_config(config), clock, static_map_config(config), report_config(config)
        )

    for _ in run(_head(recording, config.warmup_scans)):
        pass
    return run(recording)


@dataclass(frozen=True)
class ClearMotScoring:
    """How tracks are scored against a recording's ground truth (CLEAR-MOT, :mod:`.clearmot`).

    Attributes:
        threshold_m: largest distance of a match (m).
        ignore_false_positives: do not count unmatched tracks (sparse annotations).
        bearing_window_deg: ``(min, max)``: score only annotations and tracks at bearings
            (scanner frame, deg) in ``[min, max]``, as the leg_tracker benchmark does; ``None``: all.
        fp_every_scan: score every scan (tracks in unannotated scans are false positives),
            as the leg_tracker benchmark does; else only the annotated scans.
    """

    threshold_m: float
    ignore_false_positives: bool = False
    bearing_window_deg: tuple[float, float] | None = None
    fp_every_scan: bool = False


def clear_mot(scoring: ClearMotScoring) -> ClearMot:
    """An empty CLEAR-MOT tally for ``scoring`` (``ValueError`` for a threshold that is not positive and finite)."""
    return ClearMot(scoring.threshold_m, ignore_false_positives=scoring.ignore_false_positives)


def bearing_window_rad(scoring: ClearMotScoring) -> tuple[float, float] | None:
    """``scoring``'s bearing window in radians, or ``None`` (``ValueError`` unless finite with min < max)."""
    if scoring.bearing_window_deg is None:
        return None
    lo, hi = (math.radians(v) for v in scoring.bearing_window_deg)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"need min < max, got {list(scoring.bearing_window_deg)}")
    return lo, hi


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def evaluate_recorded(
    recording: TrackingRecording,
    config: RecordedTrackingConfig,
    scoring: ClearMotScoring,
    clock: Callable[[], float],
) -> dict[str, Any]:
    """CLEAR-MOT of detection + tracking over ``recording`` against its ground truth, and the speed.

    Returns the JSON-ready figures: CLEAR-MOT totals (``frames``, ``ground_truth``, ``valid``,
    ``id_switches``, ``misses``, ``false_positives`` (``None`` when ignored), ``mota`` as a
    fraction, ``motp_m``; undefined ones ``None``), ``threshold_m``, the scans tracked,
    ``hz_avg`` / ``hz_worst`` (scans per second of detection + tracking, timed by ``clock()``
    in s, mean and slowest scan), the tracking ``frame`` and the scoring options.
    """
    metric = clear_mot(scoring)
    window = bearing_window_rad(scoring)
    seconds = []
    for result in track_recorded(recording, config, clock):
        seconds.append(result.seconds)
        gt = recording.ground_truth.get(result.index)
        if gt is None and not scoring.fp_every_scan:
            continue
        hyp = {t.track_id: (t.x_m, t.y_m) for t in result.tracks}
        truth = dict(gt) if gt is not None else {}
        if window is not None:
            truth = {k: v for k, v in truth.items() if in_bearing_window(v, *window)}
            hyp = {k: v for k, v in hyp.items() if in_bearing_window(v, *window)}
        if truth or scoring.fp_every_scan:
            metric.add_frame(truth, hyp)
    r = metric.result()
    mean_s = sum(seconds) / len(seconds)
    return {
        "frames": r.frames,
        "ground_truth": r.ground_truth,
        "valid": r.valid,
        "id_switches": r.id_switches,
        "misses": r.misses,
        "false_positives": None if scoring.ignore_false_positives else r.false_positives,
        "mota": _finite(r.mota),
        "motp_m": _finite(r.motp_m),
        "threshold_m": scoring.threshold_m,
        "scans": len(seconds),
        "hz_avg": 1.0 / mean_s if mean_s > 0 else None,
        "hz_worst": 1.0 / max(seconds) if max(seconds) > 0 else None,
        "frame": recording.fixed_frame or "scanner",
        "bearing_window_deg": list(scoring.bearing_window_deg) if scoring.bearing_window_deg is not None else None,
        "fp_every_scan": scoring.fp_every_scan,
    }
