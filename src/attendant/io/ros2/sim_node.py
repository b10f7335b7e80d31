"""The built-in simulator as a ROS 2 node.

Per step it publishes, stamped with simulated time (s since the episode start; also
on ``clock`` for ``use_sim_time``):

===========================  ==========================  ===========  =========================================
topic                        type                        QoS          content
===========================  ==========================  ===========  =========================================
``scan/<scanner>``           sensor_msgs/LaserScan       sensor data  one per scanner, ``frame_id`` = scanner
``odom``                     nav_msgs/Odometry           sensor data  ``odom`` -> ``base_link`` (noisy)
``tf``                       tf2_msgs/TFMessage          tf           ``odom`` -> ``base_link``; ``map`` -> ``odom`` (true;
                                                                      off with ``map_tf=False``)
``tf_static``                tf2_msgs/TFMessage          latched      ``base_link`` -> each scanner (z = height)
``map``                      nav_msgs/OccupancyGrid      latched      the scenario's map, once
``seats``                    std_msgs/String (JSON)      latched      the registered seats, once
                                                                      (:mod:`~attendant.io.ros2.seats`)
``ground_truth/people``      geometry_msgs/PoseArray     default      every person's true pose (``map``)
``ground_truth/target``      geometry_msgs/PoseStamped   default      the target's true pose
``ground_truth/robot``       geometry_msgs/PoseStamped   default      the robot's true pose
``clock``                    rosgraph_msgs/Clock         clock        simulated time
===========================  ==========================  ===========  =========================================

and obeys ``cmd_vel`` (geometry_msgs/Twist, base frame): the newest command is applied
at each step; a command older than ``cmd_timeout_s`` (or none) stops the robot. Time
runs at ``rate_factor`` times real time, or in lockstep: each step waits for the
command answering the last frame (its DDS source timestamp is the frame's stamp), at
most ``cmd_timeout_s`` of wall time, and answers to earlier frames are dropped.

The first frame waits for its answer (at most ``first_answer_timeout_s`` of wall time)
in lockstep, and in real time too with ``hold_start``: the scenario's people stand still
until the attendant's stack has run, however late it was started or however long it
took to build. Meanwhile the frame's scans and odometry are sent again every step period
(a reader that joined late, or whose stack was not ready, gets them; they are not
recorded again), and real time starts when the answer arrives.
"""

from __future__ import annotations

import logging
import math
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from attendant.io.recording import McapRecorder
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2 import msgs
from attendant.io.ros2.node import Node, NodeConfig, Publisher
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.seats import SEATS_TOPIC, seats_to_ros
from attendant.rolling import RollingStats
from attendant.sim import GroundTruth, Observation, SimConfig, SimEnv
from attendant.types import Twist2D
from attendant.validation import require_positive
from attendant.world.scenario import Scenario

LOG = logging.getLogger("attendant.ros2.sim")

SENT_FRAMES_KEPT = 4096
"""Frames whose send time :attr:`SimNode.frames_sent_s` keeps, the latest (102 s at 40 Hz).

A command answering an older frame is not matched to it: it neither counts as an answer
nor, in lockstep, as late (it drives the robot as a command without source timestamp).
"""


@dataclass(frozen=True)
class SimNodeConfig:
    """Timing, topics and frames of the simulator node.

    Attributes:
        rate_factor: simulated seconds per wall-clock second (1 = real time).
        lockstep: wait for the command answering each frame instead of a fixed rate.
        cmd_timeout_s: a command older than this (s of simulated time; wall time in
            lockstep) no longer drives the robot, which stops.
        first_answer_timeout_s: how long (wall s) the first frame waits for its command
            in lockstep, and in real time with ``hold_start`` (a stack may still be building).
        hold_start: in real time too, hold the first frame until a command answers it.
        duration_s: simulated time to run (s); None: the scenario's duration.
        scan_topic_prefix: scans go to ``<prefix>/<scanner name>``.
        map_tf: publish the true ``map`` -> ``odom`` on ``tf`` (leave it off when the
            attendant's localiser publishes it: a transform has one owner).
    """

    rate_factor: float = 1.0
    lockstep: bool = False
    cmd_timeout_s: float = 0.5
    first_answer_timeout_s: float = 10.0
    hold_start: bool = False
    duration_s: float | None = None
    scan_topic_prefix: str = "scan"
    odom_topic: str = "odom"
    cmd_topic: str = "cmd_vel"
    map_topic: str = "map"
    seats_topic: str = SEATS_TOPIC
    people_topic: str = "ground_truth/people"
    target_topic: str = "ground_truth/target"
    robot_topic: str = "ground_truth/robot"
    base_frame: str = "base_link"
    odom_frame: str = "odom"
    map_frame: str = "map"
    map_tf: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate_factor) and self.rate_factor > 0):
            raise ValueError(f"rate_factor must be positive, got {self.rate_factor}")
        require_positive(self, "cmd_timeout_s", "first_answer_timeout_s")
        if self.duration_s is not None and not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ValueError(f"duration_s must be positive, got {self.duration_s}")


@dataclass
class SimRunSummary:
    """What happened in one run of the simulator node.

    ``latencies_ms``: for each frame answered by a command (matched by the command's
    source timestamp, which the attendant sets to the frame's stamp), the wall time (ms)
    from handing the frame's first scan to DDS to receiving the command. ``late_commands``: in
    lockstep, answers to an earlier frame that arrived after the step went on without them;
    ``repeated_commands``: in lockstep, commands for a frame already answered (the attendant
    repeats zero velocity while its inputs are silent), ignored.
    ``scan_publish_ms``: per frame, the wall time (ms) to build and write its scans (part of the latency).
    ``start_wait_s``: wall time (s) the first frame waited for its answer (None: it did not wait);
    ``start_answered``: whether the answer came.
    Both are :class:`~attendant.rolling.RollingStats`: memory stays fixed in a run of any
    length; counts are of the whole run, medians and percentiles of its last
    :data:`~attendant.rolling.DEFAULT_WINDOW` (4096) values, about 102 s at 40 Hz.
    """

    steps: int = 0
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    commands: int = 0
    stale_steps: int = 0
    late_commands: int = 0
    repeated_commands: int = 0
    latencies_ms: RollingStats = field(default_factory=RollingStats)
    scan_publish_ms: RollingStats = field(default_factory=RollingStats)
    final_truth: GroundTruth | None = None
    min_target_distance_m: float = math.inf
    start_wait_s: float | None = None
    start_answered: bool | None = None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready figures: ``frames_answered`` of the whole run; latency median and 95th
        percentile and the scan publishing median (ms) over the last 4096 frames (all of a
        run up to 102 s at 40 Hz)."""
        lat, pub = self.latencies_ms, self.scan_publish_ms
        out: dict[str, object] = {
            "steps": self.steps,
            "sim_time_s": round(self.sim_time_s, 3),
            "wall_time_s": round(self.wall_time_s, 3),
            "commands_received": self.commands,
            "stale_command_steps": self.stale_steps,
            "late_commands_dropped": self.late_commands,
            "repeated_commands_ignored": self.repeated_commands,
            "frames_answered": lat.count,
            "scan_to_cmd_latency_median_ms": _round_ms(lat.median()),
            "scan_to_cmd_latency_p95_ms": _round_ms(lat.percentile(0.95)),
            "sim_scan_publish_median_ms": _round_ms(pub.median()),
        }
        if self.final_truth is not None:
            robot, target = self.final_truth.robot, self.final_truth.target
            out["final_robot_pose"] = [round(robot.x_m, 3), round(robot.y_m, 3), round(robot.yaw_rad, 3)]
            out["final_target_pose"] = [round(target.pose.x_m, 3), round(target.pose.y_m, 3)]
            out["final_target_state"] = target.state.value
            out["final_robot_target_distance_m"] = round(robot.distance_to(target.pose), 3)
            out["min_robot_target_distance_m"] = round(self.min_target_distance_m, 3)
        if self.start_wait_s is not None:
            out["start_wait_s"] = round(self.start_wait_s, 3)
            out["start_answered"] = self.start_answered
        return out


class SimNode:
    """Runs a :class:`~attendant.sim.SimEnv` episode on the DDS graph."""

    def __init__(
        self,
        scenario: Scenario,
        node_config: NodeConfig,
        config: SimNodeConfig | None = None,
        sim_config: SimConfig | None = None,
        recorder: McapRecorder | None = None,
    ) -> None:
        self.scenario = scenario
        self.config = config or SimNodeConfig()
        self.env = SimEnv(scenario, sim_config)
        self.node = Node(node_config, recorder)
        self.family = msgs.idl_family()
        c = self.config
        self._scan_pubs = {
            s.name: self.node.publisher(f"{c.scan_topic_prefix}/{s.name}", msgs.LaserScan, QosProfile.SENSOR_DATA)
            for s in self.env.config.rig.scanners
        }
        self._odom_pub = self.node.publisher(c.odom_topic, msgs.Odometry, QosProfile.SENSOR_DATA)
        self._tf_pub = self.node.publisher("tf", msgs.TFMessage, QosProfile.TF)
        self._tf_static_pub = self.node.publisher("tf_static", msgs.TFMessage, QosProfile.LATCHED)
        self._map_pub = self.node.publisher(c.map_topic, msgs.OccupancyGrid, QosProfile.LATCHED)
        self._seats_pub = self.node.publisher(c.seats_topic, msgs.String, QosProfile.LATCHED)
        self._people_pub = self.node.publisher(c.people_topic, msgs.PoseArray)
        self._target_pub = self.node.publisher(c.target_topic, msgs.PoseStamped)
        self._robot_pub = self.node.publisher(c.robot_topic, msgs.PoseStamped)
        self._clock_pub = self.node.publisher("clock", msgs.Clock, QosProfile.CLOCK, record=False)
        self.node.subscribe(c.cmd_topic, msgs.Twist, self._on_cmd, QosProfile.DEFAULT)
        self._cmd: Twist2D | None = None
        self._cmd_wall_s = -math.inf
        self._cmd_stamp_s = -math.inf
        self._answered = True
        self._answered_ns = -1
        self._stamp_s = 0.0
        self.summary = SimRunSummary()
        self.frames_sent_s: OrderedDict[int, float] = OrderedDict()
        """Wall time (``time.monotonic``, s) just before each frame's first scan was sent, by frame stamp (ns).

        The latest :data:`SENT_FRAMES_KEPT` frames, oldest first."""

    def _on_cmd(self, msg: msgs.Twist) -> None:
        cmd = cv.twist_from_ros(msg)
        now = time.monotonic()
        self.summary.commands += 1
        if self.node.recorder is not None:
            self.node.recorder.write_cdr(
                self.node.resolve(self.config.cmd_topic), "geometry_msgs/msg/Twist", _ns(self._stamp_s), msg.serialize()
            )
        # The attendant sets a command's source timestamp to the frame it answers.
        source_ns = int(getattr(getattr(msg, "sample_info", None), "source_timestamp", -1))
        sent = self.frames_sent_s.get(source_ns)
        if sent is not None and source_ns == _ns(self._stamp_s) and not self._answered:
            self.summary.latencies_ms.add((now - sent) * 1e3)
            self._answered = True
            self._answered_ns = source_ns
        elif self.config.lockstep and sent is not None:
            # in lockstep, an answer to an earlier frame is stale; a command for a frame already
            # answered is the attendant repeating zero velocity while its inputs are silent
            if source_ns <= self._answered_ns:
                self.summary.repeated_commands += 1
            else:
                self.summary.late_commands += 1
            return
        self._cmd, self._cmd_wall_s, self._cmd_stamp_s = cmd, now, self._stamp_s

    def _publish_static(self) -> None:
        f = self.family
        self._seats_pub.publish(seats_to_ros(self.scenario.seats, f, self.config.map_frame), 0)
        self._map_pub.publish(cv.occupancy_grid_to_ros(self.scenario.grid, 0.0, f), 0)
        mounts = [
            cv.FrameTransform(0.0, self.config.base_frame, s.name, s.mount, s.height_m)
            for s in self.env.config.rig.scanners
        ]
        self._tf_static_pub.publish(cv.tf_message_to_ros(mounts, f), 0)

    def _publish_frame(self, obs: Observation, truth: GroundTruth) -> None:
        f, c, t = self.family, self.config, obs.stamp_s
        ns = _ns(t)
        odom = obs.odometry
        transforms = [cv.FrameTransform(t, c.odom_frame, c.base_frame, odom.pose)]
        if c.map_tf:
            map_to_odom = truth.robot.compose(odom.pose.inverse())
            transforms.append(cv.FrameTransform(t, c.map_frame, c.odom_frame, map_to_odom))
        self._clock_pub.publish(cv.clock_to_ros(t, f), ns)
        self._odom_pub.publish(cv.odometry_to_ros(odom, f, c.odom_frame, c.base_frame), ns)
        self._tf_pub.publish(cv.tf_message_to_ros(transforms, f), ns)
        self._people_pub.publish(cv.poses_to_ros([p.pose for p in truth.people], t, c.map_frame, f), ns)
        self._target_pub.publish(cv.pose_stamped_to_ros(truth.target.pose, t, c.map_frame, f), ns)
        self._robot_pub.publish(cv.pose_stamped_to_ros(truth.robot, t, c.map_frame, f), ns)
        # Timed from before the first scan is sent: a conservative start that a context
        # switch to the woken receiver cannot push later.
        sent = time.monotonic()
        for scan in obs.scans:
            self._scan_pubs[scan.frame_id].publish(cv.laser_scan_to_ros(scan, f, self.env.dt_s), ns)
        self.summary.scan_publish_ms.add((time.monotonic() - sent) * 1e3)
        self.frames_sent_s[ns] = sent
        if len(self.frames_sent_s) > SENT_FRAMES_KEPT:
            self.frames_sent_s.popitem(last=False)
        self._answered = False

    def _send_again(self, obs: Observation) -> None:
        """Send the frame ``obs`` (odometry and scans) again, unrecorded; its send time becomes now."""
        f, ns = self.family, _ns(obs.stamp_s)
        c = self.config
        self._odom_pub.publish(cv.odometry_to_ros(obs.odometry, f, c.odom_frame, c.base_frame), ns, record=False)
        self.frames_sent_s[ns] = time.monotonic()
        for scan in obs.scans:
            self._scan_pubs[scan.frame_id].publish(cv.laser_scan_to_ros(scan, f, self.env.dt_s), ns, record=False)

    def _hold_first_frame(self, obs: Observation) -> None:
        """Wait (wall time) for the command answering the first frame, sending the frame again every step period."""
        c = self.config
        t0 = time.monotonic()
        deadline = t0 + c.first_answer_timeout_s
        period = self.env.dt_s / c.rate_factor
        if c.hold_start:
            LOG.info(
                "holding %s at t=0 until a command on /%s answers its first frame (at most %.0f s): "
                "start the attendant (attendant ros2 run)",
                self.scenario.name,
                self.node.resolve(c.cmd_topic),
                c.first_answer_timeout_s,
            )
        again = t0 + period
        while not self._answered:
            now = time.monotonic()
            if now >= deadline:
                break
            if now >= again:
                self._send_again(obs)
                again = now + period
            self.node.spin_once(max(0.0, min(deadline, again) - now))
        s = self.summary
        s.start_wait_s, s.start_answered = time.monotonic() - t0, self._answered
        if not c.hold_start:
            return
        if self._answered:
            LOG.info("the first frame was answered after %.1f s: %s starts", s.start_wait_s, self.scenario.name)
        else:
            LOG.warning(
                "no command answered the first frame in %.0f s: %s starts anyway",
                c.first_answer_timeout_s,
                self.scenario.name,
            )

    def _command(self) -> Twist2D:
        lockstep = self.config.lockstep
        age_s = time.monotonic() - self._cmd_wall_s if lockstep else self._stamp_s - self._cmd_stamp_s
        if self._cmd is None or age_s > self.config.cmd_timeout_s:
            self.summary.stale_steps += 1
            return Twist2D()
        return self._cmd

    def wait_for_subscribers(self, timeout_s: float) -> bool:
        """Wait (wall time) until the scans, odometry, map and tf_static have subscribers; True if they did."""
        deadline = time.monotonic() + timeout_s
        pubs: list[Publisher[Any]] = [*self._scan_pubs.values(), self._odom_pub, self._map_pub, self._tf_static_pub]
        while time.monotonic() < deadline:
            if all(p.matched_subscriptions > 0 for p in pubs):
                return True
            self.node.spin_once(0.05)
        return False

    def run(self, seed: int, observer: Callable[[GroundTruth], bool] | None = None) -> SimRunSummary:
        """Run one episode; returns its summary (also in :attr:`summary`).

        ``observer`` sees the ground truth after every step; the episode ends early when
        it returns True.
        """
        c = self.config
        duration = c.duration_s if c.duration_s is not None else self.scenario.duration_s
        steps = round(duration / self.env.dt_s)
        period_wall_s = self.env.dt_s / c.rate_factor
        obs = self.env.reset(seed)
        truth = self.env.truth()
        self._publish_static()
        start = time.monotonic()
        for k in range(steps):
            self._stamp_s = obs.stamp_s
            self._publish_frame(obs, truth)
            target = truth.target.pose
            self.summary.min_target_distance_m = min(
                self.summary.min_target_distance_m, truth.robot.distance_to(target)
            )
            if k == 0 and (c.lockstep or c.hold_start):
                self._hold_first_frame(obs)
                start = time.monotonic() - period_wall_s  # real time starts now, with the first step
            elif c.lockstep:
                deadline = time.monotonic() + c.cmd_timeout_s
                while not self._answered and time.monotonic() < deadline:
                    self.node.spin_once(deadline - time.monotonic())
            else:
                deadline = start + (k + 1) * period_wall_s
                while True:
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        break
                    self.node.spin_once(remaining)
            obs, truth = self.env.step(self._command())
            self.summary.steps = k + 1
            if observer is not None and observer(truth):
                break
        self.summary.sim_time_s = obs.stamp_s
        self.summary.wall_time_s = time.monotonic() - start
        self.summary.final_truth = truth
        return self.summary

    def close(self) -> None:
        """Leave the DDS graph."""
        self.node.close()


def _ns(stamp_s: float) -> int:
    return round(stamp_s * 1e9)


def _round_ms(value: float | None) -> float | None:
    return round(value, 3) if value is not None else None
