"""The attendant as a ROS 2 node: scans, odometry and map in; command, people, state and goal out.

==================  ==========================  ===========  ===============================================
topic               type                        QoS          direction
==================  ==========================  ===========  ===============================================
``scan/<name>``     sensor_msgs/LaserScan       sensor data  in, one per scanner (``scan_topics``)
``odom``            nav_msgs/Odometry           sensor data  in
``map``             nav_msgs/OccupancyGrid      latched      in (the stack is built when it arrives)
``seats``           std_msgs/String (JSON)      latched      in: the registered seats, unless given
                                                             (:mod:`~attendant.io.ros2.seats`)
``tf_static``       tf2_msgs/TFMessage          latched      in: ``base_link`` -> scanner mounts and heights
``initialpose``     geometry_msgs/              default      in: restart localisation there (RViz's "2D Pose
                    PoseWithCovarianceStamped                Estimate"; ``map`` frame)
``cmd_vel``         geometry_msgs/Twist         default      out, once per frame
``tf``              tf2_msgs/TFMessage          tf           out: ``map`` -> ``odom`` from the localiser
``robot_pose``      geometry_msgs/              default      out: the pose estimate and its covariance (``map``)
                    PoseWithCovarianceStamped
``people``          geometry_msgs/PoseArray     default      out: tracked people (``map``)
``target/state``    std_msgs/String             default      out: ``initial`` / ``walking`` / ``standing`` / ``sitting``
``goal``            geometry_msgs/PoseStamped   default      out: where the robot is heading
==================  ==========================  ===========  ===============================================

Every output of a frame carries the frame's time: in its header where the message has
one, and as the DDS source timestamp of every sample (``cmd_vel`` included), which
tells a reader which frame a command answers.

A frame is complete when every live scanner (one heard within ``input_timeout_s``;
a scanner not heard yet, for that long after the first scan of any) has sent a scan since the last frame and
odometry as new as the newest scan has arrived, or ``frame_window_s`` after the first
scan of the frame arrived (the stack then gets the newest odometry there is). A scan
that arrives after its frame ran waits for the next frame rather than answering that
frame a second time. The node then judges the frame with the sensor-health monitor
(:class:`~attendant.safety.watchdog.SensorHealth`, on the stamps: stale, blinded or
implausible scans, stale, frozen, jumping or non-finite odometry, time going back or far
ahead), calls the :class:`~attendant.io.ros2.stack.Stack` and publishes its outputs
(``cmd_vel`` first). Whenever the stack cannot run a frame (a fault on the stamps, no map,
no odometry, the stack failed) the node answers the frame with zero velocity; and while no
scan or no odometry has arrived for ``stale_after_s`` of wall time it publishes zero
velocity every ``stop_period_s``, for as long as the silence lasts, so that no command is
left standing on the base. Each fault is logged once, when it begins.

Time going back on the scans restarts the stack (and localisation at the initial pose)
only when the odometry went back with them (the simulator or the robot restarted);
otherwise the monitor keeps the robot stopped until time is past the last frame again.

The stack is built in a background thread (:mod:`~attendant.io.ros2.stack_builder`) when
a map arrives, again when other seats arrive, and when the stack restarts; until it has
run a frame, the zero velocity the node publishes carries no frame's stamp (it answers no
frame, so a simulator holding its first frame waits for the stack). While no target is locked the
node logs why once a second (``attendant.ros2.target``): no map yet, the stack building,
no scans, an input fault, or what an :class:`~attendant.io.ros2.stack.Attending` stack says.

The pose estimate, ``robot_pose`` and ``tf`` come from a stack that is
:class:`~attendant.io.ros2.stack.Localizing` (the default attendant is, through
:mod:`~attendant.io.ros2.attendant_stack`); the initial pose (``initial_pose``, then any
``initialpose`` message) is handed to it, and again whenever the stack is rebuilt.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from cyclonedds.idl import IdlStruct

from attendant.io.recording import McapRecorder
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.attendant_node_config import DEFAULT_SCAN_TOPICS, AttendantNodeConfig, AttendantRunSummary
from attendant.io.ros2.node import Node, NodeConfig
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.seats import seats_from_ros
from attendant.io.ros2.stack import Attending, Localizing, StackFactory
from attendant.io.ros2.stack_builder import StackSlot
from attendant.safety.watchdog import HealthVerdict, Reaction, SensorHealth
from attendant.system.output import StackOutput
from attendant.types import LaserScan, Odometry, Pose2D, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

__all__ = ["DEFAULT_SCAN_TOPICS", "AttendantNode", "AttendantNodeConfig", "AttendantRunSummary"]

LOG = logging.getLogger("attendant.ros2.attendant")
TARGET_LOG = logging.getLogger("attendant.ros2.target")


@dataclass
class _Pending:
    scan: LaserScan
    received_s: float
    waiting_since_s: float


class AttendantNode:
    """Runs a :class:`Stack` on the DDS graph (single-threaded: call :meth:`spin` or :meth:`run`).

    ``seats``: the registered seats (None: those published on ``config.seats_topic``, none
    until they arrive).
    """

    def __init__(
        self,
        node_config: NodeConfig,
        factory: StackFactory,
        seats: Sequence[Seat] | None = None,
        stack_config: Path | None = None,
        config: AttendantNodeConfig | None = None,
        recorder: McapRecorder | None = None,
    ) -> None:
        self.config = config or AttendantNodeConfig()
        self.node = Node(node_config, recorder)
        self.family = msgs.idl_family()
        self.summary = AttendantRunSummary()
        self.slot = StackSlot(
            factory,
            stack_config,
            seats or (),
            self.summary,
            self.config.initial_pose,
            self.node.resolve(self.config.seats_topic),
        )
        self._target_missing = False
        self._recorded_s: dict[str, float] = {}
        self._target_warned_s = -math.inf
        self._mounts: dict[str, tuple[Pose2D, float]] = {}
        self._pending: dict[str, _Pending] = {}
        self._heard_s: dict[str, float] = {}
        self._odom: Odometry | None = None
        self._odom_fault: str | None = None
        self._odom_s = -math.inf
        self._last_stamp_s = -math.inf
        self._stopped_for: str | None = None
        self._health = SensorHealth(self.config.health)
        self._first_scan_s: float | None = None
        self._heard_stamp_s = -math.inf
        self._cmd_handed_s = -math.inf
        self._cmd_sent_s = -math.inf
        c = self.config
        self._cmd_pub = self.node.publisher(c.cmd_topic, msgs.Twist)
        self._people_pub = self.node.publisher(c.people_topic, msgs.PoseArray)
        self._state_pub = self.node.publisher(c.state_topic, msgs.String)
        self._goal_pub = self.node.publisher(c.goal_topic, msgs.PoseStamped)
        self._pose_pub = self.node.publisher(c.pose_topic, msgs.PoseWithCovarianceStamped)
        self._tf_pub = self.node.publisher(c.tf_topic, msgs.TFMessage, QosProfile.TF) if c.publish_tf else None
        self.node.subscribe(c.initial_pose_topic, msgs.PoseWithCovarianceStamped, self._on_initial_pose)
        self.node.subscribe(c.map_topic, msgs.OccupancyGrid, self._on_map, QosProfile.LATCHED)
        if seats is None:
            self.node.subscribe(c.seats_topic, msgs.String, self._on_seats, QosProfile.LATCHED)
        self.node.subscribe("tf_static", msgs.TFMessage, self._on_tf_static, QosProfile.LATCHED)
        self.node.subscribe(c.odom_topic, msgs.Odometry, self._on_odom, QosProfile.SENSOR_DATA)
        for topic in c.scan_topics:
            self.node.subscribe(topic, msgs.LaserScan, self._scan_callback(topic), QosProfile.SENSOR_DATA)

    # --- inputs ------------------------------------------------------------------------

    def _record(self, topic: str, ros_type: str, stamp_s: float, msg: IdlStruct, qos: QosProfile) -> None:
        """Record an input once per stamp and topic (a frame a simulator holding its start sends again, once)."""
        if self.node.recorder is None or self._recorded_s.get(topic) == stamp_s:
            return
        self._recorded_s[topic] = stamp_s
        self.node.recorder.write_cdr(self.node.resolve(topic), ros_type, round(stamp_s * 1e9), msg.serialize(), qos)

    def _on_map(self, msg: msgs.OccupancyGrid) -> None:
        grid = cv.occupancy_grid_from_ros(msg)
        if self.slot.want_map(grid):
            LOG.info("map of %dx%d cells received: building the stack", grid.width, grid.height)
        self._record(
            self.config.map_topic,
            "nav_msgs/msg/OccupancyGrid",
            cv.time_from_ros(msg.header.stamp),
            msg,
            QosProfile.LATCHED,
        )

    def _on_seats(self, msg: msgs.String) -> None:
        seats = seats_from_ros(msg, self.config.map_frame)
        self._record(self.config.seats_topic, "std_msgs/msg/String", 0.0, msg, QosProfile.LATCHED)
        if self.slot.want_seats(seats):
            LOG.info("%d registered seats received on /%s", len(seats), self.node.resolve(self.config.seats_topic))

    def set_map(self, grid: OccupancyGrid) -> None:
        """Build the stack for ``grid`` now, in this thread (a new map replaces the stack)."""
        self.slot.set_map(grid)

    def _poll_build(self) -> None:
        error = self.slot.poll()
        if error is not None:
            self._stop(f"the stack could not be built: {error}", self._last_stamp_s, "stack build failed")

    def _on_initial_pose(self, msg: msgs.PoseWithCovarianceStamped) -> None:
        frame = str(msg.header.frame_id).strip("/")
        if frame not in ("", self.config.map_frame):
            raise ValueError(f"initial pose is in frame {frame!r}, not {self.config.map_frame!r}")
        pose, cov = cv.pose_with_covariance_stamped_from_ros(msg)
        var_xy, var_yaw = max(cov[0, 0], cov[1, 1]), cov[2, 2]
        self.slot.set_initial(
            pose, math.sqrt(var_xy) if var_xy > 0 else None, math.sqrt(var_yaw) if var_yaw > 0 else None
        )

    def _on_tf_static(self, msg: msgs.TFMessage) -> None:
        for tf in cv.tf_message_from_ros(msg):
            if tf.parent_frame.strip("/") == self.config.base_frame:
                self._mounts[tf.child_frame.strip("/")] = (tf.pose, tf.z_m)

    def _on_odom(self, msg: msgs.Odometry) -> None:
        try:
            odom = cv.odometry_from_ros(msg)
        except ValueError as exc:
            # a non-finite pose or twist: the odometry in hand is no longer the base's; stop now
            self._odom_fault = f"odometry rejected: {exc}"
            raise
        self._odom, self._odom_fault = odom, None
        self._odom_s = time.monotonic()
        self._record(self.config.odom_topic, "nav_msgs/msg/Odometry", self._odom.stamp_s, msg, QosProfile.SENSOR_DATA)

    def _scan_callback(self, topic: str) -> Callable[[msgs.LaserScan], None]:
        def on_scan(msg: msgs.LaserScan) -> None:
            frame = str(msg.header.frame_id).strip("/")
            mount = self._mounts.get(frame)
            if mount is None:
                raise ValueError(f"no tf_static transform {self.config.base_frame} -> {frame!r} yet")
            scan = cv.laser_scan_from_ros(msg, mount[0], mount[1], self.config.max_beams)
            now = time.monotonic()
            self._heard_s[topic] = now
            if math.isfinite(scan.stamp_s):
                self._heard_stamp_s = scan.stamp_s  # the stamp of the scan heard last
            if self._first_scan_s is None:
                self._first_scan_s = now
            self._record(topic, "sensor_msgs/msg/LaserScan", scan.stamp_s, msg, QosProfile.SENSOR_DATA)
            if not self._is_fresh(scan):
                self.summary.late_scans += 1
            # A newer scan of the same scanner replaces the pending one but keeps the time the
            # frame began waiting: a frame that never completes (odometry behind) still runs
            # after ``frame_window_s``, instead of waiting as long as scans keep coming.
            earlier = self._pending.get(topic)
            waiting_since = earlier.waiting_since_s if earlier is not None and self._is_fresh(earlier.scan) else now
            self._pending[topic] = _Pending(scan, now, waiting_since)

        return on_scan

    # --- the frame loop ----------------------------------------------------------------

    def _stop(self, reason: str, stamp_s: float, kind: str | None = None, logged: bool = False) -> None:
        """Command zero velocity; log ``reason`` when the fault (``kind``, default the reason) begins.

        ``logged``: the sensor-health monitor has already said it. The zero answers the
        frame of ``stamp_s`` once the stack has run a frame, not before (a simulator holding
        its first frame waits for the stack, not for a stop).
        """
        ran = self.slot.stack is not None and math.isfinite(self._last_stamp_s)
        self._publish_cmd(Twist2D(), stamp_s, ran)
        self.summary.stop_commands += 1
        key = kind or reason
        if self._stopped_for != key:
            if not logged:
                LOG.warning("stopping the robot: %s", reason)
            self._stopped_for = key
            self.summary.faults[key] = self.summary.faults.get(key, 0) + 1

    def _publish_cmd(self, cmd: Twist2D, stamp_s: float, answers: bool = True) -> None:
        """Publish ``cmd``; its DDS source timestamp is the frame's stamp if it ``answers`` it, else the wall clock."""
        ns = round(stamp_s * 1e9) if math.isfinite(stamp_s) and stamp_s >= 0 else 0
        msg = cv.twist_to_ros(cmd, self.family)
        self._cmd_handed_s = time.monotonic()
        self._cmd_pub.publish(msg, ns, source_ns=ns if answers else None)

    def _silence(self, now: float) -> HealthVerdict | None:
        """A stop for inputs that fail between frames (None: scans and odometry are arriving and agree).

        Scans or odometry silent for ``stale_after_s`` of wall time; odometry rejected (not
        finite); odometry behind the newest scan heard by more than the monitor's
        ``max_odom_age_s`` on the stamps (frozen odometry, or scans that jumped ahead), which
        a frame waiting for the odometry would otherwise only find ``frame_window_s`` later.
        """
        if self._first_scan_s is None:
            return None  # nothing heard yet: the robot was never commanded
        limit = self.config.stale_after_s
        newest = max(self._heard_s.values(), default=-math.inf)
        if now - newest > limit:
            return HealthVerdict(Reaction.STOP, f"no scans for {limit * 1000:.0f} ms", "no scans")
        if self._odom_fault is not None:
            return HealthVerdict(Reaction.STOP, self._odom_fault, "odometry rejected")
        if now - self._odom_s > limit:
            topic = self.node.resolve(self.config.odom_topic)
            return HealthVerdict(Reaction.STOP, f"no odometry on /{topic} for {limit * 1000:.0f} ms", "odometry stale")
        lag = self._heard_stamp_s - self._odom.stamp_s if self._odom is not None else 0.0
        if lag > self.config.health.max_odom_age_s:
            return HealthVerdict(Reaction.STOP, f"odometry is {lag * 1000:.0f} ms old", "odometry stale")
        return None

    def _silent_stop(self, silent: HealthVerdict, stamp_s: float) -> None:
        self._health.report(silent, stamp_s)
        self._stop(silent.reason, stamp_s, silent.fault, logged=True)

    def watch(self, now: float | None = None) -> bool:
        """The wall-clock check: while scans or odometry are silent, zero velocity every ``stop_period_s``.

        Returns whether an input is silent.
        """
        now = time.monotonic() if now is None else now
        silent = self._silence(now)
        if silent is None:
            return False
        if now - self._cmd_handed_s >= self.config.stop_period_s:
            ran = math.isfinite(self._last_stamp_s)
            self._silent_stop(silent, self._last_stamp_s if ran else self._heard_stamp_s)
        return True

    def _is_fresh(self, scan: LaserScan) -> bool:
        """Newer than the last frame run (or so much older that time went back: a restart).

        A scan that is neither belongs to a frame that already ran (it came after the frame
        window): it waits for the next frame instead of starting one, which would answer
        the same frame twice.
        """
        behind = self._last_stamp_s - scan.stamp_s
        return not 0.0 <= behind <= self.config.input_timeout_s

    def _frame_ready(self, now: float) -> bool:
        fresh = [p for p in self._pending.values() if self._is_fresh(p.scan)]
        if not fresh:
            return False
        first = min(p.waiting_since_s for p in fresh)
        if now - first >= self.config.frame_window_s:
            return True
        timeout = self.config.input_timeout_s
        first_heard = self._first_scan_s if self._first_scan_s is not None else now
        live = [t for t in self.config.scan_topics if now - self._heard_s.get(t, first_heard) <= timeout]
        stamp = max(p.scan.stamp_s for p in self._pending.values())
        odom_caught_up = self._odom is not None and self._odom.stamp_s >= stamp
        return odom_caught_up and all(t in self._pending for t in live)

    def step_if_ready(self) -> bool:
        """Run the stack if a frame is complete (or answer it with a stop); True if the stack ran."""
        now = time.monotonic()
        c = self.config
        if not any(self._is_fresh(p.scan) for p in self._pending.values()):
            return False
        if not self._frame_ready(now):
            return False
        frame = [self._pending[t] for t in c.scan_topics if t in self._pending]
        self._pending.clear()
        if len(frame) < len(c.scan_topics):
            self.summary.partial_frames += 1
        scans = [p.scan for p in frame]
        stamp = max((s.stamp_s for s in scans if math.isfinite(s.stamp_s)), default=math.nan)
        if stamp < self._last_stamp_s:
            self._restart_if_clock_reset(stamp)
        stack = self.slot.stack
        if stack is None:
            if self.slot.builder.building:
                self._stop("building the stack for the map", stamp, "building the stack")
            else:
                self._stop(f"no map on /{self.node.resolve(c.map_topic)} yet", stamp, "no map")
            return False
        silent = self._silence(now)
        if silent is not None:
            self._silent_stop(silent, stamp)
            return False
        verdict = self._health.check(scans, self._odom, stamp)
        if not verdict.ok or self._odom is None:
            self._stop(verdict.reason, stamp, verdict.fault, logged=True)
            return False
        self._last_stamp_s = max(self._last_stamp_s, stamp)
        odom = self._odom
        t_stack = time.monotonic()
        try:
            out = stack.step(scans, odom, stamp)
        except Exception:
            # The stack is someone else's code: whatever it raises, the robot must stop.
            self.summary.stack_errors += 1
            LOG.exception("the stack failed at t=%.3f s", stamp)
            self._stop("the stack failed", stamp)
            return False
        t_cmd = time.monotonic()
        self._publish(out, stamp, odom)
        s = self.summary
        s.frames += 1
        if isinstance(stack, Attending) and stack.target_problem() is not None:
            s.frames_without_target += 1
        s.latencies_ms.add((self._cmd_handed_s - max(p.received_s for p in frame)) * 1e3)
        s.gather_ms.add((t_stack - min(p.received_s for p in frame)) * 1e3)
        s.stack_ms.add((t_cmd - t_stack) * 1e3)
        s.cmd_ms.add((self._cmd_handed_s - t_cmd) * 1e3)
        s.cmd_write_ms.add((self._cmd_sent_s - self._cmd_handed_s) * 1e3)
        s.outputs_ms.add((time.monotonic() - self._cmd_sent_s) * 1e3)
        self._stopped_for = None
        return True

    def _restart_if_clock_reset(self, stamp_s: float) -> None:
        """Time went back on the scans: restart the stack if the odometry went back too.

        A simulator or robot that restarted sends scans and odometry from a new, earlier
        clock: the stack starts again, and localisation at the initial pose. Scans that went
        back while the odometry did not are a clock fault: the monitor stops the robot.
        """
        odom = self._odom
        if self.slot.grid is None or odom is None or abs(odom.stamp_s - stamp_s) > self.config.input_timeout_s:
            return
        LOG.warning(
            "scans and odometry went back from %.3f to %.3f s: restarting the stack", self._last_stamp_s, stamp_s
        )
        self.slot.restart()
        self._health = SensorHealth(self.config.health)
        self._last_stamp_s = -math.inf

    def _publish(self, out: StackOutput, stamp_s: float, odom: Odometry) -> None:
        f, ns, c = self.family, round(stamp_s * 1e9), self.config
        self._publish_cmd(out.cmd, stamp_s)
        self._cmd_sent_s = time.monotonic()
        self._people_pub.publish(cv.tracks_to_ros(out.tracks, stamp_s, out.frame_id, f), ns, source_ns=ns)
        if out.target_state is not None:
            self._state_pub.publish(cv.human_state_to_ros(out.target_state, f), ns, source_ns=ns)
        if out.goal is not None:
            self._goal_pub.publish(cv.pose_stamped_to_ros(out.goal, stamp_s, out.frame_id, f), ns, source_ns=ns)
        if out.robot_pose is None:
            return
        cov = self.slot.stack.pose_covariance() if isinstance(self.slot.stack, Localizing) else None
        pose_msg = cv.pose_with_covariance_stamped_to_ros(out.robot_pose, cov, stamp_s, out.frame_id, f)
        self._pose_pub.publish(pose_msg, ns, source_ns=ns)
        if self._tf_pub is not None:
            map_to_odom = out.robot_pose.compose(odom.pose.inverse())
            tf = cv.FrameTransform(stamp_s, c.map_frame, c.odom_frame, map_to_odom)
            self._tf_pub.publish(cv.tf_message_to_ros([tf], f), ns, source_ns=ns)

    def spin(self, timeout_s: float) -> None:
        """Dispatch what arrives within ``timeout_s`` (wall s) and run every frame that completes."""
        deadline = time.monotonic() + timeout_s
        while True:
            self.node.spin_once(min(max(deadline - time.monotonic(), 0.0), self.config.frame_window_s / 5))
            self._poll_build()
            self.step_if_ready()
            self.watch()
            self._report_target(time.monotonic())
            if time.monotonic() >= deadline:
                return

    def run(self, duration_s: float | None) -> AttendantRunSummary:
        """Spin for ``duration_s`` wall seconds (None: until interrupted); stop the robot on the way out."""
        try:
            if duration_s is None:
                while True:
                    self.spin(1.0)
            else:
                self.spin(duration_s)
        finally:
            self.stop_robot()
        return self.finish()

    def stop_robot(self) -> None:
        """Command zero velocity (on the way out, whatever stopped the node)."""
        self._publish_cmd(Twist2D(), self._last_stamp_s, math.isfinite(self._last_stamp_s))

    def target_problem(self) -> str | None:
        """Why no target is locked now, for a person to read (None: one is, or the stack does not say)."""
        c = self.config
        stack = self.slot.stack
        if stack is None:
            if self.slot.builder.building:
                return f"the stack is being built for the map ({self.slot.builder.building_for_s():.1f} s so far)"
            return f"no map on /{self.node.resolve(c.map_topic)} yet"
        if self._first_scan_s is None:
            return "no scans yet on " + ", ".join(f"/{self.node.resolve(t)}" for t in c.scan_topics)
        if self._stopped_for is not None:
            return f"the robot is stopped ({self._stopped_for})"
        return stack.target_problem() if isinstance(stack, Attending) else None

    def _report_target(self, now: float) -> None:
        """Log why no target is locked, every ``target_warn_period_s``; once when one is locked again."""
        problem = self.target_problem()
        if problem is None:
            if self._target_missing:
                TARGET_LOG.info("target locked")
            self._target_missing = False
            return
        self._target_missing = True
        if now - self._target_warned_s >= self.config.target_warn_period_s:
            self._target_warned_s = now
            TARGET_LOG.warning("no target locked: %s", problem)

    def finish(self) -> AttendantRunSummary:
        """The run's summary, with the per-topic input timings filled in."""
        self.summary.inputs = {s.topic: s.stats.mean_us() for s in self.node.subscriptions if s.stats.received}
        return self.summary

    def close(self) -> None:
        """Leave the DDS graph."""
        self.node.close()
