"""The Foxglove live view: the loop's frames on Foxglove WebSocket channels, and the same channels to MCAP.

Foxglove connects to ``ws://HOST:PORT`` (default port 8765) without ROS; the shipped layout
(``serve/static/foxglove_layout.json``) shows every channel. The same channels written with
``--record FILE.mcap`` open in Foxglove with the same layout. Channels, their rates (wall
clock, Hz; a channel is published on the first frame after its period ran out) and contents:

| topic | schema | Hz | what |
| --- | --- | --- | --- |
| ``/scan/<scanner>`` (four) | ``foxglove.LaserScan`` | 20 | each scanner's ranges (frame ``base_link``, pose = mount, z = height) |
| ``/tf`` | ``foxglove.FrameTransforms`` | 20 | ``map`` -> ``base_link`` from the attendant's pose estimate |
| ``/map`` | ``foxglove.Grid`` | 1 | the occupancy grid (``occupancy``: 0 free, 100 occupied, 255 unknown) |
| ``/tracks`` | ``foxglove.SceneUpdate`` | 10 | every track as a cylinder with its id; the target red with its state |
| ``/robot`` | ``foxglove.SceneUpdate`` | 10 | the robot's footprint and the registered seats |
| ``/target/state`` | JSON | 10 | ``{stamp_s, target_id, state, lock, action, stopped_by, note, override}`` |
| ``/plan`` | ``foxglove.PosesInFrame`` | 5 | the trajectory followed (``map``) |
| ``/goal`` | ``foxglove.PoseInFrame`` | 5 | where the robot is heading (none while holding) |
| ``/waiting_position`` | ``foxglove.PoseInFrame`` | 5 | the chosen waiting position (only while the target sits) |
| ``/score_map`` | ``foxglove.Grid`` | 2 | the waiting position's total score ``f`` (float32, only while the target sits) |
| ``/events`` | JSON | each event | every control event: requests, refusals, stops obeyed (:class:`~attendant.serve.controls.Event`) |

Times in messages are the wall clock of the frame (s since the epoch, as Foxglove expects
for a live source).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove.channels import (
    FrameTransformsChannel,
    GridChannel,
    LaserScanChannel,
    PoseInFrameChannel,
    PosesInFrameChannel,
    SceneUpdateChannel,
)
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    Grid,
    LaserScan,
    PackedElementField,
    PackedElementFieldNumericType,
    Pose,
    PoseInFrame,
    PosesInFrame,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    TextPrimitive,
    Timestamp,
    Vector2,
    Vector3,
)

from attendant.serve.controls import Event
from attendant.serve.loop import LoopFrame
from attendant.types import LaserScan as LaserScan_
from attendant.types import Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

RATES_HZ: dict[str, float] = {
    "/scan": 20.0,
    "/tf": 20.0,
    "/map": 1.0,
    "/tracks": 10.0,
    "/robot": 10.0,
    "/target/state": 10.0,
    "/plan": 5.0,
    "/goal": 5.0,
    "/waiting_position": 5.0,
    "/score_map": 2.0,
}
"""Each channel's rate (Hz, wall clock); ``/scan`` stands for the four scanner channels."""

STATE_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "stamp_s": {"type": "number"},
        "target_id": {"type": ["integer", "null"]},
        "state": {"type": "string"},
        "lock": {"type": "string"},
        "action": {"type": "string"},
        "stopped_by": {"type": "string"},
        "note": {"type": "string"},
        "override": {"type": "string"},
    },
}
"""The JSON schema of ``/target/state``."""

EVENT_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {"wall_s": {"type": "number"}, "kind": {"type": "string"}, "source": {"type": "string"}},
    "additionalProperties": True,
}
"""The JSON schema of ``/events`` (each event's details besides these three)."""


def _stamp(wall_s: float) -> Timestamp:
    sec = math.floor(wall_s)
    return Timestamp(int(sec), int((wall_s - sec) * 1e9))


def _quat(yaw_rad: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw_rad / 2.0), w=math.cos(yaw_rad / 2.0))


def _pose(pose: Pose2D, z_m: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=pose.x_m, y=pose.y_m, z=z_m), orientation=_quat(pose.yaw_rad))


def _grid(
    wall_s: float, origin: Pose2D, values: np.ndarray[Any, Any], cell_m: tuple[float, float], field: str, kind: Any
) -> Grid:
    cols = values.shape[1]
    data = np.ascontiguousarray(values).tobytes()
    stride = values.dtype.itemsize
    return Grid(
        timestamp=_stamp(wall_s),
        frame_id="map",
        pose=_pose(origin),
        column_count=cols,
        cell_size=Vector2(x=cell_m[0], y=cell_m[1]),
        row_stride=cols * stride,
        cell_stride=stride,
        fields=[PackedElementField(name=field, offset=0, type=kind)],
        data=data,
    )


class FoxgloveLive:
    """The channels of the module docstring in their own ``foxglove.Context``; :meth:`frame` is a loop hook.

    Args:
        grid: the map; seats: the registered seats (drawn in ``/robot``).
        scanners: the scanner names, in the order of the frames' scans.
        footprint_m: the robot's radius (m).
    """

    def __init__(self, grid: OccupancyGrid, seats: tuple[Seat, ...], scanners: tuple[str, ...], footprint_m: float):
        self.context = foxglove.Context()
        ctx = self.context
        self._scans = [LaserScanChannel(f"/scan/{name}", context=ctx) for name in scanners]
        self._scan_by_name = dict(zip(scanners, self._scans, strict=True))
        self._tf = FrameTransformsChannel("/tf", context=ctx)
        self._map = GridChannel("/map", context=ctx)
        self._tracks = SceneUpdateChannel("/tracks", context=ctx)
        self._robot = SceneUpdateChannel("/robot", context=ctx)
        schema = foxglove.Schema(
            name="attendant.TargetState", encoding="jsonschema", data=json.dumps(STATE_SCHEMA).encode()
        )
        self._state = foxglove.Channel("/target/state", schema=schema, message_encoding="json", context=ctx)
        events = foxglove.Schema(
            name="attendant.ControlEvent", encoding="jsonschema", data=json.dumps(EVENT_SCHEMA).encode()
        )
        self._events = foxglove.Channel("/events", schema=events, message_encoding="json", context=ctx)
        self._plan = PosesInFrameChannel("/plan", context=ctx)
        self._goal = PoseInFrameChannel("/goal", context=ctx)
        self._waiting = PoseInFrameChannel("/waiting_position", context=ctx)
        self._score = GridChannel("/score_map", context=ctx)
        occupancy = np.where(grid.data < 0, 255, grid.data).astype(np.uint8)
        self._grid = grid
        self._occupancy = occupancy
        self._seats = seats
        self._footprint_m = footprint_m
        self._next: dict[str, float] = {}  # topic -> when it is due next (s, wall clock)
        self._server: Any = None
        self._writer: Any = None

    @property
    def topics(self) -> list[str]:
        """Every channel's topic."""
        return [c.topic() for c in self._scans] + [
            "/tf",
            "/map",
            "/tracks",
            "/robot",
            "/target/state",
            "/plan",
            "/goal",
            "/waiting_position",
            "/score_map",
            "/events",
        ]

    def serve(self, host: str, port: int) -> int:
        """Start the Foxglove WebSocket server (port 0: any free one); returns the bound port."""
        self._server = foxglove.start_server(name="attendant", host=host, port=port, context=self.context)
        return int(self._server.port)

    def record(self, path: Path) -> None:
        """Also write every channel to the MCAP file ``path`` (overwritten) until :meth:`close`."""
        self._writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=self.context)

    def close(self) -> None:
        """Stop the server and finish the recording."""
        if self._server is not None:
            self._server.stop()
            self._server = None
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def event(self, event: Event) -> None:
        """Publish one control event on ``/events`` (at its wall time)."""
        self._events.log(event.to_json(), log_time=int(event.wall_s * 1e9))

    def _due(self, key: str, wall_s: float) -> bool:
        """Whether ``key`` is due at ``wall_s``: on a schedule of its period, restarted when a period behind."""
        period = 1.0 / RATES_HZ[key]
        due = self._next.get(key)
        if due is not None and wall_s < due:
            return False
        self._next[key] = due + period if due is not None and wall_s - due < period else wall_s + period
        return True

    def _scan_channels(self, scans: Sequence[LaserScan_]) -> list[tuple[Any, LaserScan_]]:
        """Each scan with its channel: the one named as its ``frame_id``, else the one at its position.

        The simulator's scans come in rig order and are named as their scanners; on a ROS 2
        graph a frame may lack a scanner (a partial frame), and a scanner's frame is its name
        when the channels are named after it.
        """
        if all(scan.frame_id in self._scan_by_name for scan in scans):
            return [(self._scan_by_name[scan.frame_id], scan) for scan in scans]
        return list(zip(self._scans, scans, strict=False))

    def frame(self, frame: LoopFrame) -> None:
        """Publish what is due of one loop frame (called in the loop's thread)."""
        w = frame.wall_s
        report = frame.report
        pose = report.robot_pose or frame.observation.odometry.pose
        stamp = _stamp(w)
        if self._due("/scan", w):
            for channel, scan in self._scan_channels(frame.observation.scans):
                mount = scan.mount or Pose2D(0.0, 0.0, 0.0)
                ranges = np.where(np.isfinite(scan.ranges_m), scan.ranges_m, scan.range_max_m + 1.0)
                n = len(ranges)
                channel.log(
                    LaserScan(
                        timestamp=stamp,
                        frame_id="base_link",
                        pose=_pose(mount, scan.height_m or 0.0),
                        start_angle=scan.angle_min_rad,
                        end_angle=scan.angle_min_rad + scan.angle_increment_rad * max(n - 1, 0),
                        ranges=[float(r) for r in ranges],
                    )
                )
        if self._due("/tf", w):
            transform = FrameTransform(
                timestamp=stamp,
                parent_frame_id="map",
                child_frame_id="base_link",
                translation=Vector3(x=pose.x_m, y=pose.y_m, z=0.0),
                rotation=_quat(pose.yaw_rad),
            )
            self._tf.log(FrameTransforms(transforms=[transform]))
        if self._due("/map", w):
            res = self._grid.resolution_m
            self._map.log(
                _grid(
                    w, self._grid.origin, self._occupancy, (res, res), "occupancy", PackedElementFieldNumericType.Uint8
                )
            )
        if self._due("/tracks", w):
            self._tracks.log(self._people_scene(frame))
        if self._due("/robot", w):
            self._robot.log(self._robot_scene(frame))
        if self._due("/target/state", w):
            self._state.log(
                {
                    "stamp_s": report.stamp_s,
                    "target_id": report.target.track_id if report.target is not None else None,
                    "state": report.state.value,
                    "lock": report.lock.value,
                    "action": report.action.value,
                    "stopped_by": frame.override or report.stopped_by,
                    "note": report.note,
                    "override": frame.override,
                }
            )
        if self._due("/plan", w):
            poses = []
            if report.trajectory is not None:
                t = report.trajectory
                poses = [
                    _pose(Pose2D(float(x), float(y), math.atan2(float(vy), float(vx))))
                    for x, y, vx, vy in zip(t.x_m, t.y_m, t.vx_mps, t.vy_mps, strict=True)
                ]
            self._plan.log(PosesInFrame(timestamp=stamp, frame_id="map", poses=poses))
        if report.goal is not None and self._due("/goal", w):
            self._goal.log(PoseInFrame(timestamp=stamp, frame_id="map", pose=_pose(report.goal)))
        waiting = report.waiting
        if waiting is not None and waiting.found and self._due("/waiting_position", w):
            self._waiting.log(PoseInFrame(timestamp=stamp, frame_id="map", pose=_pose(waiting.pose)))
        if waiting is not None and waiting.maps is not None and self._due("/score_map", w):
            maps = waiting.maps
            x0, x1, y0, y1 = maps.extent_m
            rows, cols = maps.total.shape
            values = np.nan_to_num(maps.total, nan=0.0).astype(np.float32)
            cell = ((x1 - x0) / cols, (y1 - y0) / rows)
            self._score.log(_grid(w, Pose2D(x0, y0, 0.0), values, cell, "score", PackedElementFieldNumericType.Float32))

    def _people_scene(self, frame: LoopFrame) -> SceneUpdate:
        report = frame.report
        stamp = _stamp(frame.wall_s)
        target_id = report.target.track_id if report.target is not None else None
        entities = []
        for t in report.tracks:
            if not math.isfinite(t.x_m + t.y_m):
                continue
            is_target = t.track_id == target_id
            color = Color(r=0.9, g=0.1, b=0.1, a=0.9) if is_target else Color(r=0.2, g=0.4, b=0.9, a=0.8)
            label = f"{t.track_id} {report.state.value}" if is_target else str(t.track_id)
            where = Pose2D(t.x_m, t.y_m, 0.0)
            entities.append(
                SceneEntity(
                    timestamp=stamp,
                    frame_id="map",
                    id=f"track-{t.track_id}",
                    lifetime=None,
                    cylinders=[
                        CylinderPrimitive(
                            pose=_pose(where, 0.85),
                            size=Vector3(x=0.45, y=0.45, z=1.7),
                            bottom_scale=1.0,
                            top_scale=1.0,
                            color=color,
                        )
                    ],
                    texts=[
                        TextPrimitive(
                            pose=_pose(where, 1.9),
                            billboard=True,
                            font_size=14.0,
                            scale_invariant=True,
                            color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
                            text=label,
                        )
                    ],
                )
            )
        return SceneUpdate(entities=entities)

    def _robot_scene(self, frame: LoopFrame) -> SceneUpdate:
        stamp = _stamp(frame.wall_s)
        d = 2.0 * self._footprint_m
        robot = SceneEntity(
            timestamp=stamp,
            frame_id="base_link",
            id="robot",
            cylinders=[
                CylinderPrimitive(
                    pose=_pose(Pose2D(0.0, 0.0, 0.0), 0.5),
                    size=Vector3(x=d, y=d, z=1.0),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=Color(r=0.1, g=0.7, b=0.3, a=0.8),
                )
            ],
            texts=[
                TextPrimitive(
                    pose=_pose(Pose2D(0.0, 0.0, 0.0), 1.3),
                    billboard=True,
                    font_size=14.0,
                    scale_invariant=True,
                    color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
                    text=frame.report.action.value,
                )
            ],
        )
        seats = [
            SceneEntity(
                timestamp=stamp,
                frame_id="map",
                id=f"seat-{s.seat_id}",
                cubes=[
                    CubePrimitive(
                        pose=_pose(s.pose, s.seat_height_m / 2.0),
                        size=Vector3(x=s.depth_m, y=s.width_m, z=s.seat_height_m),
                        color=Color(r=0.6, g=0.45, b=0.3, a=0.9),
                    )
                ],
            )
            for s in self._seats
        ]
        return SceneUpdate(entities=[robot, *seats])
