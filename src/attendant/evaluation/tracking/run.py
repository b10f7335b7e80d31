"""Detection and tracking over a recording, scan by scan, timed.

The detector is any callable from a scan to its detections (in the scan's frame);
the clock is passed in (``time.perf_counter`` from the command line) so that the
timing of detection + tracking per scan is measured without the algorithms reading it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from attendant.evaluation.tracking.recording import TrackingRecording
from attendant.tracking.frames import track_in_frame
from attendant.tracking.static_map import OnlineStaticMap, OnlineStaticMapConfig
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.tracking.visibility import in_view
from attendant.types import Detection, FloatArray, LaserScan, Pose2D, Track

ScanDetector = Callable[[LaserScan], Sequence[Detection]]
"""``detect(scan) -> detections`` in the scan's frame."""

OCCLUSION_MARGIN_M = 0.3
"""A beam ending this much short of a track's centre still reaches the person's legs (m)."""


@dataclass(frozen=True)
class ReportConfig:
    """Which confirmed tracks a recording's output holds.

    ``max_coast_s``: tracks not measured for longer are left out (they keep coasting
    inside the tracker); ``min_confidence``: tracks less likely to be a person (existence
    probability, see :mod:`attendant.tracking.existence`) are left out.
    """

    max_coast_s: float = math.inf
    min_confidence: float = 0.0

    def __post_init__(self) -> None:
        if not (self.max_coast_s >= 0.0 and 0.0 <= self.min_confidence <= 1.0):
            raise ValueError("need max_coast_s >= 0 and min_confidence in [0, 1]")


@dataclass(frozen=True, eq=False)
class ScanTracks:
    """The confirmed tracks after one scan, in that scan's frame at its stamp.

    ``seconds`` is the time detection + tracking took for the scan (s).
    """

    index: int
    stamp_ns: int
    tracks: tuple[Track, ...]
    seconds: float


def track_recording(
    recording: TrackingRecording,
    detect: ScanDetector,
    config: TrackerConfig,
    clock: Callable[[], float],
    static_map: OnlineStaticMapConfig | None = None,
    report: ReportConfig | None = None,
) -> Iterator[ScanTracks]:
    """Run ``detect`` and a :class:`PeopleTracker` over every scan of ``recording``.

    With odometry the tracker works in the odometry frame (the scanner's pose at each
    scan is given to it) and the tracks are mapped back into the scan's frame; without,
    it works in the scanner's frame. With odometry and ``static_map``, an online static
    map learnt from the scans keeps tracks from starting on walls and furniture. Each
    scan tells the tracker which tracks it could see (a person occluded or out of view
    is not counted as missed). Which tracks are reported is set by ``report`` (default:
    all confirmed tracks).
    """
    report = report if report is not None else ReportConfig()
    poses = recording.sensor_poses
    static = OnlineStaticMap(static_map) if static_map is not None and poses is not None else None
    tracker = PeopleTracker(config, birth_filter=static)
    for i, scan in enumerate(recording.scans):
        start = clock()
        detections = detect(scan)
        pose = poses[i] if poses is not None else None
        if static is not None and pose is not None:
            static.observe(scan.points_xy(), pose, scan.stamp_s)
        tracker.update(detections, scan.stamp_s, pose, _visibility(scan, pose))
        seconds = clock() - start
        tracks = tracker.reported(report.max_coast_s, report.min_confidence)
        local = tuple(track_in_frame(t, pose, scan.frame_id) for t in tracks) if pose is not None else tuple(tracks)
        yield ScanTracks(i, recording.stamps_ns[i], local, seconds)


def _visibility(scan: LaserScan, pose: Pose2D | None) -> Callable[[FloatArray], np.ndarray]:
    def visible(xy_m: FloatArray) -> np.ndarray:
        return in_view(scan, pose, xy_m, OCCLUSION_MARGIN_M)

    return visible
