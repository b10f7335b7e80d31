"""Run a :class:`~attendant.io.ros2.stack.Stack` on a recorded bag (ROS 1 or ROS 2), optionally recording its outputs.

Scans of several topics and odometry are merged in stamp order (through
:mod:`attendant.io.bags`) and grouped into frames: a frame closes when every topic is
in, when a topic repeats, or when a message is more than ``frame_window_s`` newer than
the frame's first scan; the stack gets the newest odometry at that point. Scanner
mounts come from the bag's ``/tf_static`` (``base_link`` -> scanner) when it has one,
else from ``mounts``. Without an odometry topic the robot is taken to stand still.

The summary says what the stack did: the frames per recognised state and when the state
changed, how many people it tracked, how many commands moved the robot, and (for the
default attendant, :class:`~attendant.io.ros2.attendant_stack.AttendantStack`) the frames
per lock state and the share with the target locked.
"""

from __future__ import annotations

import heapq
import logging
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

from attendant.errors import AttendantError
from attendant.io import bags
from attendant.io.recording import McapRecorder, RunRecorder
from attendant.io.ros2.attendant_stack import AttendantStack
from attendant.io.ros2.stack import Stack, StackOutput
from attendant.types import LaserScan, LockState, Odometry, Pose2D

LOG = logging.getLogger("attendant.replay")


@dataclass(frozen=True)
class ReplayConfig:
    """Which topics of the bag to read and how to group them.

    Attributes:
        scan_topics: bag topics of the scanners (``/scan``, ``/scan/front_shin`` ...).
        odom_topic: bag topic of the odometry; None: the robot stands still.
        mounts: scanner ``frame_id`` -> (pose in the base frame, height m) for frames the
            bag's ``/tf_static`` does not give.
        base_frame: the robot base frame in ``/tf_static``.
        frame_window_s: most time between the first and last scan of a frame (s).
    """

    scan_topics: tuple[str, ...]
    odom_topic: str | None = "/odom"
    mounts: Mapping[str, tuple[Pose2D, float]] = field(default_factory=dict)
    base_frame: str = "base_link"
    frame_window_s: float = 0.05

    def __post_init__(self) -> None:
        if not self.scan_topics:
            raise ValueError("scan_topics must not be empty")
        if not (math.isfinite(self.frame_window_s) and self.frame_window_s > 0):
            raise ValueError(f"frame_window_s must be positive, got {self.frame_window_s}")


MAX_STATE_CHANGES = 100
"""State changes the summary lists (the first ones)."""

MOVING_SPEED = 1e-3
"""A command faster than this (m/s, or rad/s turning) moves the robot."""


@dataclass
class ReplaySummary:
    """What the stack was given and what it did.

    Attributes:
        frames: frames given to the stack; scans: scans in them; recorded: messages recorded.
        first_s, last_s: the first and last frame's stamp (s).
        states: frames per recognised target state (``initial``, ``walking`` ...).
        state_changes: ``(stamp s, state)`` whenever the state changed (JSON: the first :data:`MAX_STATE_CHANGES`).
        tracks_max: most people tracked in one frame; track_ids: every track id seen;
        frames_with_tracks: frames with at least one track.
        moving, stopped: commands that moved the robot (faster than :data:`MOVING_SPEED`) or did not.
        max_speed_mps: the fastest commanded translation (m/s).
        lock: frames per lock state (empty when the stack does not report its lock).
    """

    frames: int = 0
    scans: int = 0
    recorded: int = 0
    first_s: float | None = None
    last_s: float | None = None
    states: dict[str, int] = field(default_factory=dict)
    state_changes: list[tuple[float, str]] = field(default_factory=list)
    tracks_max: int = 0
    track_ids: set[int] = field(default_factory=set)
    frames_with_tracks: int = 0
    moving: int = 0
    stopped: int = 0
    max_speed_mps: float = 0.0
    lock: dict[str, int] = field(default_factory=dict)

    def observe(self, stamp_s: float, out: StackOutput, lock: LockState | None) -> None:
        """Count one frame's outputs (``lock``: the lock's state, None when unknown)."""
        self.frames += 1
        self.first_s = stamp_s if self.first_s is None else self.first_s
        self.last_s = stamp_s
        if out.target_state is not None:
            name = out.target_state.value
            if name not in self.states or name != self.state_changes[-1][1]:
                self.state_changes.append((stamp_s, name))
            self.states[name] = self.states.get(name, 0) + 1
        self.tracks_max = max(self.tracks_max, len(out.tracks))
        self.track_ids.update(t.track_id for t in out.tracks)
        self.frames_with_tracks += bool(out.tracks)
        speed = math.hypot(out.cmd.vx_mps, out.cmd.vy_mps)
        self.max_speed_mps = max(self.max_speed_mps, speed)
        if speed > MOVING_SPEED or abs(out.cmd.wz_radps) > MOVING_SPEED:
            self.moving += 1
        else:
            self.stopped += 1
        if lock is not None:
            self.lock[lock.value] = self.lock.get(lock.value, 0) + 1

    def as_dict(self) -> dict[str, object]:
        """JSON-ready figures (stamps in s, speeds in m/s)."""
        span = self.last_s - self.first_s if self.first_s is not None and self.last_s is not None else 0.0
        locked = self.lock.get(LockState.LOCKED.value, 0)
        return {
            "frames": self.frames,
            "scans": self.scans,
            "recorded_messages": self.recorded,
            "duration_s": round(span, 3),
            "states": self.states,
            "state_changes": [[round(t, 3), s] for t, s in self.state_changes[:MAX_STATE_CHANGES]],
            "tracks": {
                "max_at_once": self.tracks_max,
                "distinct_ids": len(self.track_ids),
                "frames_with_tracks": self.frames_with_tracks,
            },
            "commands": {"moving": self.moving, "stopped": self.stopped, "max_speed_mps": round(self.max_speed_mps, 3)},
            "lock_states": self.lock or None,
            "target_locked_fraction": round(locked / self.frames, 3) if self.lock and self.frames else None,
        }


def bag_mounts(path: str | Path, base_frame: str) -> dict[str, tuple[Pose2D, float]]:
    """Scanner mounts from the bag's ``/tf_static`` (empty if it has none)."""
    if "/tf_static" not in bags.bag_topics(path):
        return {}
    return {
        t.child_frame: (t.pose, t.z_m) for t in bags.read_transforms(path, "/tf_static") if t.parent_frame == base_frame
    }


_Event = tuple[float, int, str, LaserScan | Odometry]


def _scan_events(path: str | Path, index: int, topic: str) -> Iterator[_Event]:
    for scan in bags.read_scans(path, topic):
        yield scan.stamp_s, index, topic, scan


def _odom_events(path: str | Path, topic: str) -> Iterator[_Event]:
    for odom in bags.read_odometry(path, topic):
        yield odom.stamp_s, -1, topic, odom


def _events(path: str | Path, config: ReplayConfig) -> Iterator[_Event]:
    """Scans and odometry merged by stamp (odometry first at equal stamps)."""
    streams = [_scan_events(path, i, topic) for i, topic in enumerate(config.scan_topics)]
    if config.odom_topic is not None:
        streams.append(_odom_events(path, config.odom_topic))
    return heapq.merge(*streams, key=lambda e: (e[0], e[1]))


def _mounted(
    path: str | Path, topic: str, scan: LaserScan, mounts: Mapping[str, tuple[Pose2D, float]], base_frame: str
) -> LaserScan:
    mount = mounts.get(scan.frame_id.lstrip("/"))
    if mount is None:
        raise AttendantError(
            f"{path}: scans on {topic} are in frame {scan.frame_id!r}, which has no mount: "
            f"the bag has no /tf_static {base_frame} -> {scan.frame_id} and none was given"
        )
    return replace(scan, mount=mount[0], height_m=mount[1])


def first_frame(path: str | Path, config: ReplayConfig) -> list[LaserScan]:
    """The scans of the bag's first frame, mounted, grouped as :func:`replay_bag` groups them (empty: no scans).

    Raises:
        AttendantError: a scanner frame has no mount (neither in the bag nor in ``config``).
    """
    mounts = {**config.mounts, **bag_mounts(path, config.base_frame)}
    frame: dict[str, LaserScan] = {}
    for stamp, _, topic, item in _events(path, config):
        late = bool(frame) and stamp - min(s.stamp_s for s in frame.values()) > config.frame_window_s
        if late or (isinstance(item, LaserScan) and topic in frame):
            break
        if isinstance(item, LaserScan):
            frame[topic] = _mounted(path, topic, item, mounts, config.base_frame)
            if len(frame) == len(config.scan_topics):
                break
    return [frame[t] for t in config.scan_topics if t in frame]


def replay_bag(
    path: str | Path, stack: Stack, config: ReplayConfig, recorder: McapRecorder | None = None
) -> ReplaySummary:
    """Feed the bag at ``path`` to ``stack`` frame by frame; record inputs and outputs if ``recorder``.

    Raises:
        AttendantError: a scanner frame has no mount (neither in the bag nor in ``config``).
    """
    mounts = {**config.mounts, **bag_mounts(path, config.base_frame)}
    run = RunRecorder(recorder) if recorder is not None else None
    summary = ReplaySummary()
    odom: Odometry | None = None
    frame: dict[str, LaserScan] = {}

    def flush() -> None:
        if not frame:
            return
        scans = [frame[t] for t in config.scan_topics if t in frame]
        stamp = max(s.stamp_s for s in scans)
        current = odom if odom is not None else Odometry(stamp, Pose2D(0.0, 0.0, 0.0))
        out = stack.step(scans, current, stamp)
        report = stack.last if isinstance(stack, AttendantStack) else None
        summary.observe(stamp, out, report.lock if report is not None else None)
        frame.clear()
        if run is not None:
            run.outputs(stamp, out)

    def stale(stamp: float) -> bool:
        return bool(frame) and stamp - min(s.stamp_s for s in frame.values()) > config.frame_window_s

    for stamp, _, topic, item in _events(path, config):
        if isinstance(item, Odometry):
            if stale(stamp):
                flush()
            odom = item
            if run is not None:
                run.odometry(item, topic)
            continue
        scan = _mounted(path, topic, item, mounts, config.base_frame)
        summary.scans += 1
        if topic in frame or stale(stamp):
            flush()
        frame[topic] = scan
        if run is not None:
            run.scan(scan, topic)
        if len(frame) == len(config.scan_topics):
            flush()
    flush()
    if recorder is not None:
        summary.recorded = recorder.message_count
    return summary
