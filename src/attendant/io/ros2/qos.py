"""ROS 2 QoS conventions, as Cyclone DDS QoS objects.

=================  ============  ===============  ============  =====================================
profile            reliability   durability       history       used for
=================  ============  ===============  ============  =====================================
``SENSOR_DATA``    best effort   volatile         keep last 5   scans, odometry (``rclcpp::SensorDataQoS``)
``DEFAULT``        reliable      volatile         keep last 10  cmd_vel, people, state, goal, ground truth
``LATCHED``        reliable      transient local  keep last 1   map, tf_static (late joiners get the last one)
``TF``             reliable      volatile         keep last 100 tf (``tf2_ros`` dynamic broadcaster)
``CLOCK``          best effort   volatile         keep last 1   clock (``rclcpp`` ClockQoS)
=================  ============  ===============  ============  =====================================

A best-effort reader matches a reliable writer; a reliable reader does not match a
best-effort writer, and a transient-local reader does not match a volatile writer
(DDS request/offer rules). Readers here ask for no more than the writers offer.

This module imports ``cyclonedds`` only in :func:`cyclone_qos`: recordings use the
profiles (:func:`rosbag2_offered_qos`) without it.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cyclonedds.qos import Qos


class QosProfile(enum.Enum):
    """The QoS profiles of ROS 2 used by the nodes."""

    SENSOR_DATA = "sensor_data"
    DEFAULT = "default"
    LATCHED = "latched"
    TF = "tf"
    CLOCK = "clock"


@dataclass(frozen=True)
class QosSettings:
    """The policies of one profile: reliable (else best effort), transient local (else volatile), keep-last depth."""

    reliable: bool
    transient_local: bool
    depth: int


SETTINGS: dict[QosProfile, QosSettings] = {
    QosProfile.SENSOR_DATA: QosSettings(reliable=False, transient_local=False, depth=5),
    QosProfile.DEFAULT: QosSettings(reliable=True, transient_local=False, depth=10),
    QosProfile.LATCHED: QosSettings(reliable=True, transient_local=True, depth=1),
    QosProfile.TF: QosSettings(reliable=True, transient_local=False, depth=100),
    QosProfile.CLOCK: QosSettings(reliable=False, transient_local=False, depth=1),
}
"""The module table as data."""

RELIABLE_MAX_BLOCKING_MS = 100
"""How long a reliable write may block on a full history (ms)."""

_INFINITE = "    sec: 9223372036\n    nsec: 854775807\n"


def rosbag2_offered_qos(profile: QosProfile) -> str:
    """rosbag2's ``offered_qos_profiles`` text for a writer with ``profile`` (a YAML list of one profile).

    Numbers as ``rmw_qos_profile_t`` enumerates them (history 1 keep last; reliability 1
    reliable, 2 best effort; durability 1 transient local, 2 volatile; liveliness 1
    automatic); deadline, lifespan and lease duration infinite, as ``ros2 bag record`` writes them.
    """
    s = SETTINGS[profile]
    return (
        f"- history: 1\n  depth: {s.depth}\n  reliability: {1 if s.reliable else 2}\n"
        f"  durability: {1 if s.transient_local else 2}\n"
        f"  deadline:\n{_INFINITE}  lifespan:\n{_INFINITE}  liveliness: 1\n"
        f"  liveliness_lease_duration:\n{_INFINITE}  avoid_ros_namespace_conventions: false\n"
    )


def profile_of_offered_qos(text: str) -> QosProfile:
    """The profile whose :func:`rosbag2_offered_qos` is ``text`` (DEFAULT for any other text)."""
    for profile in QosProfile:
        if rosbag2_offered_qos(profile) == text:
            return profile
    return QosProfile.DEFAULT


def cyclone_qos(profile: QosProfile) -> Qos:
    """The Cyclone DDS QoS of ``profile`` (see the module table)."""
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.util import duration

    s = SETTINGS[profile]
    reliability = (
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=RELIABLE_MAX_BLOCKING_MS))
        if s.reliable
        else Policy.Reliability.BestEffort
    )
    durability = Policy.Durability.TransientLocal if s.transient_local else Policy.Durability.Volatile
    return Qos(reliability, durability, Policy.History.KeepLast(s.depth))
