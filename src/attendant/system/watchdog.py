"""The safety watchdog: stale sensors or a lost target stop the robot.

A frame is unsafe to act on when no scan arrived, when the newest scan of any expected
scanner is older than ``max_scan_age_s`` (200 ms: eight missed frames of a 40 Hz
scanner), or when odometry is older than ``max_odom_age_s``. The attendant then commands
zero velocity until fresh data come back. The lock's LOST state stops the robot too
(handled where the lock is read, in :mod:`attendant.system.pipeline`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from attendant.types import LaserScan, Odometry
from attendant.validation import require_positive


@dataclass(frozen=True)
class WatchdogConfig:
    """Freshness limits (s) and the scanners that must be live (empty: any one scan will do)."""

    max_scan_age_s: float = 0.2
    max_odom_age_s: float = 0.2
    required_frames: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        require_positive(self, "max_scan_age_s", "max_odom_age_s")


@dataclass(frozen=True)
class WatchdogVerdict:
    """Whether the frame may drive the robot, and why not."""

    ok: bool
    reason: str = ""


def check_inputs(
    scans: Sequence[LaserScan], odometry: Odometry | None, stamp_s: float, cfg: WatchdogConfig
) -> WatchdogVerdict:
    """Judge one frame's inputs against the freshness limits."""
    if not math.isfinite(stamp_s):
        return WatchdogVerdict(False, "frame stamp is not finite")
    if not scans:
        return WatchdogVerdict(False, "no scan")
    newest: dict[str, float] = {}
    for scan in scans:
        if math.isfinite(scan.stamp_s):
            newest[scan.frame_id] = max(newest.get(scan.frame_id, -math.inf), scan.stamp_s)
    if not newest:
        return WatchdogVerdict(False, "no scan with a valid stamp")
    for frame in cfg.required_frames:
        if frame not in newest:
            return WatchdogVerdict(False, f"no scan from {frame}")
    for frame, stamp in newest.items():
        age = stamp_s - stamp
        if age > cfg.max_scan_age_s:
            return WatchdogVerdict(False, f"scan from {frame} is {age * 1000:.0f} ms old")
    if odometry is None:
        return WatchdogVerdict(False, "no odometry")
    if stamp_s - odometry.stamp_s > cfg.max_odom_age_s:
        return WatchdogVerdict(False, f"odometry is {(stamp_s - odometry.stamp_s) * 1000:.0f} ms old")
    return WatchdogVerdict(True)
