"""The registered seats on the wire: ``seats`` (std_msgs/String, latched) holding them as JSON.

ROS 2 has no message for a registry of chairs and benches, so the simulator node publishes
the scenario's seats once, latched like the map, as one ``std_msgs/String`` whose
``data`` is a JSON object (lengths in m, angles in rad, ``map`` frame)::

    {"frame_id": "map",
     "seats": [{"id": "chair1", "kind": "chair", "pose": [9.0, 4.1, -1.5708],
                "width_m": 0.45, "depth_m": 0.45, "seat_height_m": 0.45,
                "backrest_height_m": 0.85, "leg_radius_m": 0.02}]}

``pose`` is the seat's centre and the direction a seated person faces
(:class:`~attendant.world.furniture.Seat`). The attendant node takes its seats from
this topic when it is not given them (``ros2 run`` without ``--scenario``); any node
or a one-line ``ros2 topic pub --qos-durability transient_local`` can publish them for
a real robot's map.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from attendant.io.ros2.conversions import MessageFamily, string_to_ros
from attendant.types import Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.scenario import MAX_SEATS

SEATS_TOPIC = "seats"
"""The topic of the registered seats (latched)."""

MAX_SEATS_BYTES = 1_000_000
"""Longest ``data`` accepted (bytes): far more than :data:`~attendant.world.scenario.MAX_SEATS` seats take."""

_SIZES = ("width_m", "depth_m", "seat_height_m", "backrest_height_m", "leg_radius_m")


def seats_to_json(seats: Sequence[Seat], frame_id: str = "map") -> str:
    """The JSON text of ``seats`` (the format of the module docstring)."""
    items = [
        {
            "id": s.seat_id,
            "kind": s.kind.value,
            "pose": [s.pose.x_m, s.pose.y_m, s.pose.yaw_rad],
            **{k: float(getattr(s, k)) for k in _SIZES},
        }
        for s in seats
    ]
    return json.dumps({"frame_id": frame_id, "seats": items}, separators=(",", ":"))


def seats_to_ros(seats: Sequence[Seat], family: MessageFamily, frame_id: str = "map") -> Any:
    """``std_msgs/String`` holding ``seats`` as JSON."""
    return string_to_ros(seats_to_json(seats, frame_id), family)


def seats_from_json(text: str, frame_id: str = "map") -> tuple[Seat, ...]:
    """The seats of a JSON text as :func:`seats_to_json` writes it.

    Raises:
        ValueError: too long, not JSON, another frame than ``frame_id``, more than
            :data:`~attendant.world.scenario.MAX_SEATS` seats, a missing or unknown field,
            a number that is not finite, a size out of range, or two seats of one id.
    """
    if len(text) > MAX_SEATS_BYTES:
        raise ValueError(f"seats: {len(text)} bytes, more than {MAX_SEATS_BYTES}")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"seats: not JSON ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("seats"), list):
        raise ValueError("seats: expected an object with a list 'seats'")
    frame = str(doc.get("frame_id", frame_id)).strip("/")
    if frame not in ("", frame_id):
        raise ValueError(f"seats: in frame {frame!r}, not {frame_id!r}")
    items = doc["seats"]
    if len(items) > MAX_SEATS:
        raise ValueError(f"seats: {len(items)} seats, more than {MAX_SEATS}")
    seats = tuple(_seat(item, i) for i, item in enumerate(items))
    ids = [s.seat_id for s in seats]
    if len(set(ids)) != len(ids):
        raise ValueError(f"seats: ids are not unique: {ids}")
    return seats


def seats_from_ros(msg: Any, frame_id: str = "map") -> tuple[Seat, ...]:
    """The seats of a ``std_msgs/String`` (see :func:`seats_from_json`)."""
    return seats_from_json(str(msg.data), frame_id)


def _number(item: dict[str, Any], key: str, where: str) -> float:
    value = item[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where}.{key}: expected a finite number, got {value!r}")
    return float(value)


def _seat(item: Any, index: int) -> Seat:
    where = f"seats[{index}]"
    if not isinstance(item, dict):
        raise ValueError(f"{where}: expected an object")
    unknown = set(item) - {"id", "kind", "pose", *_SIZES}
    missing = {"id", "kind", "pose"} - set(item)
    if unknown or missing:
        raise ValueError(f"{where}: unknown fields {sorted(unknown)}, missing {sorted(missing)}")
    try:
        kind = SeatKind(item["kind"])
    except ValueError:
        raise ValueError(f"{where}.kind: expected 'chair' or 'bench', got {item['kind']!r}") from None
    pose = item["pose"]
    if not isinstance(pose, list) or len(pose) != 3:
        raise ValueError(f"{where}.pose: expected [x_m, y_m, yaw_rad]")
    x, y, yaw = (_number({"pose": v}, "pose", where) for v in pose)
    sizes = {k: _number(item, k, where) for k in _SIZES if k in item}
    try:
        return Seat(str(item["id"]), kind, Pose2D(x, y, yaw), **sizes)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
