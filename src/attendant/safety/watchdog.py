"""Sensor health: every frame's scans and odometry judged fresh and plausible before they drive the robot.

:class:`SensorHealth` sees each frame the stack is given (on the sensors' stamps) and returns
a :class:`HealthVerdict` with one reaction:

=========================================================  ===========  ==========================
fault                                                      reaction     limit (``WatchdogConfig``)
=========================================================  ===========  ==========================
frame stamp not finite, no scan, a scan without a stamp    stop
time went back (a frame older than the last one)           stop         until time is past it again
time jumped ahead (a gap between frames)                   stop         ``max_frame_gap_s``, that frame
a scanner seen before (or required) silent / stale         stop         ``max_scan_age_s``
empty scan, beams not matching the scan's own geometry     stop         the scan's angle range, or the
  or the scanner's usual beam count                                     first plausible scan's count
blinded scan (share of valid beams)                        stop         ``min_valid_share``
degraded scan (share of valid beams)                       slow         ``slow_valid_share``,
                                                                        ``slow_speed_mps``
no odometry, odometry not finite                           stop
odometry stale / ahead of the scans                        stop         ``max_odom_age_s`` /
                                                                        ``max_odom_ahead_s``
odometry jump (implied speed or turn rate)                 stop         ``max_odom_speed_mps``,
                                                                        ``max_odom_turn_radps``
a few invalid beams (NaN, inf, 0, out of range)            carry on     (the scan's own masks)
=========================================================  ===========  ==========================

A stop lasts as long as the fault: the stack commands zero on every frame the fault is seen.
The monitor logs one line (logger ``attendant.health``) each time the fault changes, and one
when the inputs are healthy again. Ages are on the stamps: with the paper's 40 Hz rig, the
default 75 ms limits stop the robot at the latest on the frame 100 ms after the last good input.
Over DDS the node adds the same check on arrival times (wall clock), for inputs that stop
arriving altogether (:mod:`attendant.io.ros2.attendant_node`).
"""

from __future__ import annotations

import enum
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.types import LaserScan, Odometry, wrap_angle
from attendant.validation import require_positive

LOG = logging.getLogger("attendant.health")


class Reaction(enum.IntEnum):
    """What a fault makes the robot do, in order of severity."""

    CARRY_ON = 0
    SLOW = 1
    STOP = 2


@dataclass(frozen=True)
class WatchdogConfig:
    """Freshness and plausibility limits of the sensor-health monitor.

    Attributes:
        max_scan_age_s: a scanner's newest scan older than this (against the frame's stamp)
            stops the robot (s).
        max_odom_age_s: odometry older than the frame by more than this stops the robot (s).
        max_odom_ahead_s: odometry newer than the frame by more than this stops the robot (s):
            the clocks of scans and odometry disagree.
        max_frame_gap_s: a frame this much newer than the last one stops the robot for that
            frame (s): time jumped ahead, every estimate is that old.
        min_valid_share: a scan with a smaller share of valid beams is blind and stops the
            robot (0-1). The real recordings in ``shared/data`` have at least 0.27.
        slow_valid_share: a scan with a smaller share is degraded: the robot slows to
            ``slow_speed_mps`` (0-1).
        slow_speed_mps: the speed cap while a scan is degraded (m/s).
        max_odom_speed_mps: odometry moving faster than this between two samples jumped (m/s).
        max_odom_turn_radps: odometry turning faster than this between two samples jumped (rad/s).
        required_frames: scanners that must be in every frame's history (empty: every scanner
            seen once is required from then on).
    """

    max_scan_age_s: float = 0.075
    max_odom_age_s: float = 0.075
    max_odom_ahead_s: float = 0.075
    max_frame_gap_s: float = 1.0
    min_valid_share: float = 0.1
    slow_valid_share: float = 0.2
    slow_speed_mps: float = 0.3
    max_odom_speed_mps: float = 3.0
    max_odom_turn_radps: float = 8.0
    required_frames: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        require_positive(
            self,
            "max_scan_age_s",
            "max_odom_age_s",
            "max_odom_ahead_s",
            "max_frame_gap_s",
            "slow_speed_mps",
            "max_odom_speed_mps",
            "max_odom_turn_radps",
        )
        if not 0.0 <= self.min_valid_share <= self.slow_valid_share <= 1.0:
            raise ValueError(
                "need 0 <= min_valid_share <= slow_valid_share <= 1, got "
                f"{self.min_valid_share} and {self.slow_valid_share}"
            )


@dataclass(frozen=True)
class HealthVerdict:
    """The reaction to one frame's inputs and why.

    Attributes:
        reaction: what the robot does.
        reason: the fault in words, with its numbers ("" when healthy).
        fault: the fault's kind (e.g. ``"odometry stale"``, ``"scan blind"``; the scanner is
            named in ``reason``), stable while the same fault lasts, on one scanner or several;
            "" when healthy.
    """

    reaction: Reaction = Reaction.CARRY_ON
    reason: str = ""
    fault: str = ""

    @property
    def ok(self) -> bool:
        """Whether the frame may drive the robot (possibly slowed)."""
        return self.reaction is not Reaction.STOP


HEALTHY = HealthVerdict()


def expected_beams(scan: LaserScan) -> int | None:
    """The beam count the scan's own angle range implies (None when it does not carry one)."""
    if scan.angle_max_rad is None or not math.isfinite(scan.angle_max_rad) or scan.angle_increment_rad == 0.0:
        return None
    n = (scan.angle_max_rad - scan.angle_min_rad) / scan.angle_increment_rad
    return round(n) + 1 if math.isfinite(n) and n >= 0 else None


def valid_share(scan: LaserScan) -> float:
    """The share of beams with a valid echo (0 for an empty scan)."""
    return float(np.mean(scan.valid_mask())) if scan.num_beams else 0.0


class SensorHealth:
    """Judges each frame against :class:`WatchdogConfig`; remembers scanners, beam counts and odometry.

    Call :meth:`check` once per frame, in time order (a frame out of order is itself a fault).
    """

    def __init__(self, config: WatchdogConfig) -> None:
        self.config = config
        self._last_good_s = -math.inf  # the last frame that was not a stop
        self._last_seen_s = -math.inf  # the last frame with a finite stamp
        self._newest_scan_s: dict[str, float] = {frame: -math.inf for frame in config.required_frames}
        self._beams: dict[str, int] = {}
        self._odom: Odometry | None = None
        self._fault = ""
        self._fault_since_s = math.nan

    @property
    def fault(self) -> str:
        """The current fault's kind and source ("" when healthy)."""
        return self._fault

    def check(self, scans: Sequence[LaserScan], odometry: Odometry | None, stamp_s: float) -> HealthVerdict:
        """The reaction to one frame (scans of this frame, the newest odometry, the frame's stamp in s).

        Only frames that are not stops move the monitor's clock on: after scans that jumped
        ahead (and were refused), scans on the right time again are not "time went back".
        """
        verdict = self._judge(scans, odometry, stamp_s)
        if math.isfinite(stamp_s):
            self._last_seen_s = max(self._last_seen_s, stamp_s)
            if verdict.ok:
                self._last_good_s = max(self._last_good_s, stamp_s)
        self._log_change(verdict, stamp_s)
        return verdict

    def report(self, verdict: HealthVerdict, stamp_s: float) -> None:
        """Take a fault found outside the frames (an input silent on the wall clock) into the log's state."""
        self._log_change(verdict, stamp_s)

    def _judge(self, scans: Sequence[LaserScan], odometry: Odometry | None, stamp_s: float) -> HealthVerdict:
        cfg = self.config
        if not math.isfinite(stamp_s):
            return HealthVerdict(Reaction.STOP, "frame stamp is not finite", "frame stamp")
        if stamp_s < self._last_good_s:
            return HealthVerdict(
                Reaction.STOP, f"time went back by {self._last_good_s - stamp_s:.3f} s", "time went back"
            )
        gap = stamp_s - self._last_seen_s
        first = not math.isfinite(self._last_seen_s)
        if not scans:
            return HealthVerdict(Reaction.STOP, "no scan", "no scan")
        worst = HEALTHY
        for scan in scans:
            verdict = self._judge_scan(scan, stamp_s)
            if verdict.reaction > worst.reaction:
                worst = verdict
        if worst.reaction is Reaction.STOP:
            return worst
        for frame, newest in self._newest_scan_s.items():
            age = stamp_s - newest
            if age > cfg.max_scan_age_s:
                what = (
                    f"no scan from {frame}"
                    if not math.isfinite(age)
                    else f"scan from {frame} is {age * 1000:.0f} ms old"
                )
                return HealthVerdict(Reaction.STOP, what, "scan stale")
        odom_verdict = self._judge_odometry(odometry, stamp_s)
        if odom_verdict.reaction is Reaction.STOP:
            return odom_verdict
        if not first and gap > cfg.max_frame_gap_s:
            return HealthVerdict(Reaction.STOP, f"time jumped ahead by {gap:.3f} s", "time jumped")
        return worst

    def _judge_scan(self, scan: LaserScan, stamp_s: float) -> HealthVerdict:
        cfg = self.config
        name = scan.frame_id or "a scanner"
        if not math.isfinite(scan.stamp_s):
            return HealthVerdict(Reaction.STOP, f"scan from {name} has no valid stamp", "scan stamp")
        if scan.num_beams == 0:
            return HealthVerdict(Reaction.STOP, f"scan from {name} is empty", "scan empty")
        expected = expected_beams(scan)
        if expected is not None and abs(scan.num_beams - expected) > 1:
            return HealthVerdict(
                Reaction.STOP,
                f"scan from {name} has {scan.num_beams} beams, its angle range gives {expected}",
                "scan beams",
            )
        usual = self._beams.get(scan.frame_id)
        if usual is not None and scan.num_beams != usual:
            return HealthVerdict(
                Reaction.STOP,
                f"scan from {name} has {scan.num_beams} beams, the scanner gave {usual} before",
                "scan beams",
            )
        share = valid_share(scan)
        if share < cfg.min_valid_share:
            return HealthVerdict(Reaction.STOP, f"scan from {name} is blind: {share:.0%} valid beams", "scan blind")
        self._beams.setdefault(scan.frame_id, scan.num_beams)
        self._newest_scan_s[scan.frame_id] = max(self._newest_scan_s.get(scan.frame_id, -math.inf), scan.stamp_s)
        if share < cfg.slow_valid_share:
            return HealthVerdict(
                Reaction.SLOW, f"scan from {name} is degraded: {share:.0%} valid beams", "scan degraded"
            )
        return HEALTHY

    def _judge_odometry(self, odometry: Odometry | None, stamp_s: float) -> HealthVerdict:
        cfg = self.config
        if odometry is None:
            return HealthVerdict(Reaction.STOP, "no odometry", "no odometry")
        p, tw = odometry.pose, odometry.twist
        values = (odometry.stamp_s, p.x_m, p.y_m, p.yaw_rad, tw.vx_mps, tw.vy_mps, tw.wz_radps)
        if not all(math.isfinite(v) for v in values):
            return HealthVerdict(Reaction.STOP, "odometry is not finite", "odometry not finite")
        age = stamp_s - odometry.stamp_s
        if age > cfg.max_odom_age_s:
            return HealthVerdict(Reaction.STOP, f"odometry is {age * 1000:.0f} ms old", "odometry stale")
        if -age > cfg.max_odom_ahead_s:
            return HealthVerdict(Reaction.STOP, f"odometry is {-age:.3f} s ahead of the scans", "odometry ahead")
        last = self._odom
        if last is not None and odometry.stamp_s < last.stamp_s:
            return HealthVerdict(
                Reaction.STOP, f"odometry time went back by {last.stamp_s - odometry.stamp_s:.3f} s", "odometry back"
            )
        if last is None or odometry.stamp_s == last.stamp_s:
            self._odom = odometry
            return HEALTHY
        self._odom = odometry
        dt = odometry.stamp_s - last.stamp_s
        moved = last.pose.distance_to(p)
        turned = abs(wrap_angle(p.yaw_rad - last.pose.yaw_rad))
        if moved > cfg.max_odom_speed_mps * dt or turned > cfg.max_odom_turn_radps * dt:
            return HealthVerdict(
                Reaction.STOP, f"odometry jumped {moved:.2f} m and {turned:.2f} rad in {dt:.3f} s", "odometry jump"
            )
        return HEALTHY

    def _log_change(self, verdict: HealthVerdict, stamp_s: float) -> None:
        if verdict.fault == self._fault:
            return
        if verdict.fault:
            action = "stopping the robot" if verdict.reaction is Reaction.STOP else "slowing the robot"
            LOG.warning("%s: %s (t=%.3f s)", action, verdict.reason, stamp_s)
            if not self._fault:
                self._fault_since_s = stamp_s
        else:
            lasted = stamp_s - self._fault_since_s
            after = f", {lasted:.3f} s after it began" if lasted >= 0 else ""
            LOG.info("inputs healthy again (t=%.3f s): %s cleared%s", stamp_s, self._fault, after)
        self._fault = verdict.fault
