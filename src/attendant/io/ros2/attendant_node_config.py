"""The attendant node's settings and its run summary (:mod:`attendant.io.ros2.attendant_node`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from attendant.rolling import RollingStats
from attendant.safety.watchdog import WatchdogConfig
from attendant.types import Pose2D
from attendant.validation import require_positive

DEFAULT_SCAN_TOPICS = ("scan/front_shin", "scan/rear_shin", "scan/front_waist", "scan/rear_waist")
"""The scan topics of the paper's rig, as the simulator node publishes them."""


@dataclass(frozen=True)
class AttendantNodeConfig:
    """Topics, frames and timeouts of the attendant node.

    Attributes:
        scan_topics: the scanners' topics, in the order the stack receives them.
        frame_window_s: longest wait (wall s) for the other scanners once one scan of a
            frame is in; a scan of a frame that already ran (stamped no later than it, and
            within ``input_timeout_s``; ``late_scans``) joins the next frame instead of starting one.
        input_timeout_s: a scanner silent this long (wall s) is left out of frames; a scan
            this much older than the last frame means time went back.
        stale_after_s: no scan, or no odometry, for this long (wall s) stops the robot: zero
            velocity every ``stop_period_s`` until inputs come back.
        stop_period_s: how often (wall s) the zero command is repeated while inputs are silent.
        health: the sensor-health limits the node judges each frame by (on the stamps).
        max_beams: scans with more beams are rejected as oversized.
        initial_pose: where the robot starts in the map (None: the stack localises globally
            until an ``initialpose`` message arrives).
        publish_tf: publish ``map_frame`` -> ``odom_frame`` on ``tf`` from the pose estimate
            (off when another node, e.g. a simulator or ``amcl``, owns that transform).
        seats_topic: where the registered seats come from when the node is not given them
            (:mod:`attendant.io.ros2.seats`; latched, as the simulator node publishes them).
        target_warn_period_s: while no target is locked, why is logged this often (wall s).
    """

    scan_topics: tuple[str, ...] = DEFAULT_SCAN_TOPICS
    odom_topic: str = "odom"
    map_topic: str = "map"
    cmd_topic: str = "cmd_vel"
    people_topic: str = "people"
    state_topic: str = "target/state"
    goal_topic: str = "goal"
    initial_pose_topic: str = "initialpose"
    seats_topic: str = "seats"
    pose_topic: str = "robot_pose"
    tf_topic: str = "tf"
    base_frame: str = "base_link"
    odom_frame: str = "odom"
    map_frame: str = "map"
    initial_pose: Pose2D | None = None
    publish_tf: bool = True
    frame_window_s: float = 0.05
    input_timeout_s: float = 0.5
    stale_after_s: float = 0.1
    stop_period_s: float = 0.025
    max_beams: int = 10_000
    target_warn_period_s: float = 1.0
    health: WatchdogConfig = field(default_factory=WatchdogConfig)

    def __post_init__(self) -> None:
        if not self.scan_topics or len(set(self.scan_topics)) != len(self.scan_topics):
            raise ValueError(f"scan_topics must be unique and non-empty, got {self.scan_topics}")
        require_positive(
            self, "frame_window_s", "input_timeout_s", "stale_after_s", "stop_period_s", "target_warn_period_s"
        )
        if self.max_beams < 1:
            raise ValueError(f"max_beams must be >= 1, got {self.max_beams}")
        p = self.initial_pose
        if p is not None and not all(math.isfinite(v) for v in (p.x_m, p.y_m, p.yaw_rad)):
            raise ValueError(f"initial_pose must be finite, got {p}")


@dataclass
class AttendantRunSummary:
    """What happened in one run of the attendant node, and where its time went.

    Per frame (wall ms): ``latencies_ms`` from receiving its last scan to handing the
    command to DDS (stack time included); ``gather_ms`` from receiving its first scan to
    running it (waiting for the other scans and the odometry); ``stack_ms`` the stack's
    step; ``cmd_ms`` building ``cmd_vel``; ``cmd_write_ms`` the DDS write call, which on a
    busy host often returns only after the woken receiver ran (the command is there
    before the call returns); ``outputs_ms`` the other outputs after it. Each is a
    :class:`~attendant.rolling.RollingStats`: memory stays fixed in long runs, medians are
    over the last 4096 frames. ``inputs``: per input topic, the mean take-and-deserialise
    and callback (conversion to the package's types) time per sample. ``faults``: how
    often each kind of input fault began. ``frames_without_target``: frames the stack ran
    with no target locked (a stack that says so: :class:`~attendant.io.ros2.stack.Attending`).
    ``stack_builds``: stacks built (for a map, new seats or a restart); ``stack_build_s``:
    the last build's wall time (s); ``seats``: the registered seats of the stack running.
    """

    frames: int = 0
    partial_frames: int = 0
    late_scans: int = 0
    stop_commands: int = 0
    stack_errors: int = 0
    latencies_ms: RollingStats = field(default_factory=RollingStats)
    gather_ms: RollingStats = field(default_factory=RollingStats)
    stack_ms: RollingStats = field(default_factory=RollingStats)
    cmd_ms: RollingStats = field(default_factory=RollingStats)
    cmd_write_ms: RollingStats = field(default_factory=RollingStats)
    outputs_ms: RollingStats = field(default_factory=RollingStats)
    inputs: dict[str, dict[str, float | None]] = field(default_factory=dict)
    faults: dict[str, int] = field(default_factory=dict)
    frames_without_target: int = 0
    stack_builds: int = 0
    stack_build_s: float | None = None
    seats: int | None = None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready figures (medians in ms)."""

        def median(values: RollingStats) -> float | None:
            m = values.median()
            return round(m, 3) if m is not None else None

        mean = self.stack_ms.mean
        return {
            "frames": self.frames,
            "partial_frames": self.partial_frames,
            "late_scans": self.late_scans,
            "stop_commands": self.stop_commands,
            "stack_errors": self.stack_errors,
            "faults": dict(self.faults),
            "scan_to_cmd_in_node_median_ms": median(self.latencies_ms),
            "profile_median_ms": {
                "gather_scans": median(self.gather_ms),
                "stack": median(self.stack_ms),
                "build_cmd": median(self.cmd_ms),
                "write_cmd": median(self.cmd_write_ms),
                "publish_other_outputs": median(self.outputs_ms),
            },
            "stack_mean_ms": round(mean, 3) if mean is not None else None,
            "inputs": self.inputs,
            "frames_without_target": self.frames_without_target,
            "stack_builds": self.stack_builds,
            "stack_build_s": round(self.stack_build_s, 3) if self.stack_build_s is not None else None,
            "seats": self.seats,
        }
