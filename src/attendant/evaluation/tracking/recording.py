"""A recorded bag prepared for tracking evaluation: scans, scanner poses, ground truth, aligned by scan.

``attendant.io.tracking_bags.load_recording`` reads one from a bag.
"""

from __future__ import annotations

from dataclasses import dataclass

from attendant.types import LaserScan, Pose2D


@dataclass(frozen=True, eq=False)
class TrackingRecording:
    """One bag's scans, the scanner's poses and ground truth, aligned by scan.

    Attributes:
        path: the bag.
        scans: the scans in bag order; stamps_ns: their header stamps (ns).
        sensor_poses: scanner pose in ``fixed_frame`` at each scan, or ``None`` without odometry.
        fixed_frame: name of the odometry frame (``None`` without odometry).
        ground_truth: per scan index, ``{person_id: (x_m, y_m)}`` in the scan's frame.
    """

    path: str
    scans: tuple[LaserScan, ...]
    stamps_ns: tuple[int, ...]
    sensor_poses: tuple[Pose2D, ...] | None
    fixed_frame: str | None
    ground_truth: dict[int, dict[int, tuple[float, float]]]
