"""Recording a run without DDS (in-process, replay) under the ROS 2 nodes' topic names and QoS."""

from __future__ import annotations

from collections.abc import Sequence

from attendant.io.mcap_recorder import McapRecorder
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.qos import QosProfile
from attendant.io.ros2.stack import StackOutput
from attendant.types import LaserScan, Odometry
from attendant.world.grid import OccupancyGrid


class RunRecorder:
    """Records a run's frames (scans, odometry, the stack's outputs) under the ROS 2 nodes' topic names.

    For runs without DDS (in-process, replay): messages are built with the ``rosbags``
    typestore of ``recorder``. Topics: ``scan/<frame_id>``, ``odom``, ``map``, ``cmd_vel``,
    ``people``, ``target/state``, ``goal``, as :mod:`attendant.io.ros2` publishes them.
    """

    def __init__(self, recorder: McapRecorder) -> None:
        self.recorder = recorder
        self._family = cv.rosbags_family(recorder.config.typestore)

    def map(self, grid: OccupancyGrid, stamp_s: float = 0.0) -> None:
        """Record the map (latched)."""
        msg = cv.occupancy_grid_to_ros(grid, stamp_s, self._family)
        self.recorder.write("map", msg, _ns(stamp_s), QosProfile.LATCHED)

    def scan(self, scan: LaserScan, topic: str | None = None) -> None:
        """Record one scan on ``topic`` (default ``scan/<frame_id>``) at its stamp."""
        name = topic if topic is not None else f"scan/{scan.frame_id}"
        self.recorder.write(name, cv.laser_scan_to_ros(scan, self._family), _ns(scan.stamp_s), QosProfile.SENSOR_DATA)

    def odometry(self, odom: Odometry, topic: str = "odom") -> None:
        """Record odometry at its stamp."""
        self.recorder.write(topic, cv.odometry_to_ros(odom, self._family), _ns(odom.stamp_s), QosProfile.SENSOR_DATA)

    def outputs(self, stamp_s: float, output: StackOutput) -> None:
        """Record what the stack decided at ``stamp_s``: command, people, state, goal."""
        f, ns = self._family, _ns(stamp_s)
        self.recorder.write("cmd_vel", cv.twist_to_ros(output.cmd, f), ns)
        self.recorder.write("people", cv.tracks_to_ros(output.tracks, stamp_s, output.frame_id, f), ns)
        if output.target_state is not None:
            self.recorder.write("target/state", cv.human_state_to_ros(output.target_state, f), ns)
        if output.goal is not None:
            self.recorder.write("goal", cv.pose_stamped_to_ros(output.goal, stamp_s, output.frame_id, f), ns)

    def frame(self, stamp_s: float, scans: Sequence[LaserScan], odometry: Odometry, output: StackOutput) -> None:
        """Record one whole frame: its scans, odometry and the stack's outputs."""
        for scan in scans:
            self.scan(scan)
        self.odometry(odometry)
        self.outputs(stamp_s, output)


def _ns(stamp_s: float) -> int:
    return round(stamp_s * 1e9)
