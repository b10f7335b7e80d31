"""What a recording offers a replay: its scan and odometry topics, its map and seats, the robot's first pose.

The project's recordings (``attendant demo --record``, ``ros2 sim --record``, ``ros2 run
--record``) hold the scans of the four scanners on ``/scan/<scanner>``, ``/odom`` and the
``/map`` (the simulator's also ``/seats`` and ``/ground_truth/robot``, the attendant's its
``/robot_pose``); :func:`bag_inputs` finds them, so that ``attendant replay BAG`` needs no
flags for them.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attendant.io import bags
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.attendant_node_config import DEFAULT_SCAN_TOPICS
from attendant.io.ros2.seats import seats_from_ros
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.replay")

LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
STRING = "std_msgs/msg/String"

POSE_TOPICS = (
    ("/initialpose", "geometry_msgs/msg/PoseWithCovarianceStamped"),
    ("/robot_pose", "geometry_msgs/msg/PoseWithCovarianceStamped"),
    ("/ground_truth/robot", "geometry_msgs/msg/PoseStamped"),
)
"""Where a recording gives the robot's pose in the map, in the order they are trusted."""


@dataclass(frozen=True)
class BagInputs:
    """What :func:`bag_inputs` found in a recording.

    Attributes:
        topics: every topic and its message type.
        scan_topics: the LaserScan topics, the simulator's rig first in its order, then by name.
        odom_topic: ``/odom`` if it carries odometry, else the only Odometry topic (None: none or several).
        grid: the first map on ``/map`` (None: no map).
        seats: the seats on ``/seats`` (None: no such topic).
        first_pose: the first pose on one of :data:`POSE_TOPICS` and its topic (None: none).
    """

    topics: dict[str, str]
    scan_topics: tuple[str, ...]
    odom_topic: str | None
    grid: OccupancyGrid | None
    seats: tuple[Seat, ...] | None
    first_pose: tuple[str, Pose2D] | None


def scan_topics_of(topics: dict[str, str]) -> tuple[str, ...]:
    """The LaserScan topics of a bag's ``topics``: the rig's (``/scan/front_shin`` ...) first, then by name."""
    scans = [t for t, kind in topics.items() if kind == LASER_SCAN]
    rig = [f"/{t}" for t in DEFAULT_SCAN_TOPICS if f"/{t}" in scans]
    return (*rig, *sorted(t for t in scans if t not in rig))


def _first(path: str | Path, topic: str, kind: str) -> Any | None:
    for _, _, msg in bags.read_messages(path, [topic], {topic: kind}):
        return msg
    return None


def bag_inputs(path: str | Path) -> BagInputs:
    """Scan topics, odometry topic, map, seats and the robot's first pose of the recording at ``path``.

    A map or seats message that cannot be read is logged and left out.
    """
    topics = bags.bag_topics(path)
    odoms = sorted(t for t, kind in topics.items() if kind == ODOMETRY)
    odom = "/odom" if "/odom" in odoms else (odoms[0] if len(odoms) == 1 else None)
    grid: OccupancyGrid | None = None
    if topics.get("/map") == OCCUPANCY_GRID:
        msg = _first(path, "/map", OCCUPANCY_GRID)
        try:
            grid = cv.occupancy_grid_from_ros(msg) if msg is not None else None
        except ValueError as exc:
            LOG.warning("%s: its /map cannot be read (%s); left out", path, exc)
    seats: tuple[Seat, ...] | None = None
    if topics.get("/seats") == STRING:
        msg = _first(path, "/seats", STRING)
        try:
            seats = seats_from_ros(msg) if msg is not None else None
        except ValueError as exc:
            LOG.warning("%s: its /seats cannot be read (%s); left out", path, exc)
    first_pose: tuple[str, Pose2D] | None = None
    for topic, kind in POSE_TOPICS:
        if topics.get(topic) != kind:
            continue
        msg = _first(path, topic, kind)
        if msg is None:
            continue
        try:
            stamped = kind == "geometry_msgs/msg/PoseStamped"
            pose = cv.pose_stamped_from_ros(msg) if stamped else cv.pose2d_from_ros(msg.pose.pose)
        except ValueError:
            continue
        first_pose = (topic, pose)
        break
    return BagInputs(topics, scan_topics_of(topics), odom, grid, seats, first_pose)
