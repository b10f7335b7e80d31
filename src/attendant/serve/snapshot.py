"""The state the pages show and ``GET /api/state`` returns: one JSON-ready dict per frame.

Keys (positions in metres in the map frame, angles in radians, speeds in m/s, times in s):

- ``stamp_s``: simulated time of the frame; ``wall_s``: when it was made (epoch);
  ``phase``: the loop's (:data:`~attendant.serve.runner.PHASES`); ``error``; ``trial``;
  ``rtf``: the loop's real-time factor; ``scenario``; ``condition`` (``adaptive`` /
  ``follow_only``);
- ``robot`` ``{x_m, y_m, yaw_rad}``: where the simulated robot is (beside the ROS 2 node,
  which has no ground truth: the attendant's estimate, else the odometry pose);
  ``robot_estimate``: where the attendant believes it is (None before its first estimate);
  ``robot_speed_mps``: its true speed (on the node: the odometry's); ``cmd`` ``{vx_mps,
  vy_mps, wz_radps}``: what the base was commanded;
- ``people`` ``[{id, x_m, y_m, vx_mps, vy_mps, state, coasting}]``: the attendant's tracks;
  ``state`` is the recognised state for the target (``initial``, ``walking``, ``standing``,
  ``sitting``) and ``tracked`` for everyone else; ``true_people`` ``[{id, x_m, y_m,
  state}]``: the simulator's people;
- ``target_id``, ``target_state``, ``lock`` (``none``, ``locked``, ``coasting``, ``lost``),
  ``action``, ``note``: the behaviour's reason;
- ``stopped_by``: why the robot is stopped ("" when it is not): ``software stop``, the screen's
  ``go away`` reason, or the safety layer's;
- ``software_stop``, ``paused``, ``go_away``, ``staff_called``: the controls;
- ``goal`` and ``waiting_position`` ``{x_m, y_m, yaw_rad}`` or None; ``plan``: ``[[x_m, y_m],
  ...]`` of the trajectory followed (at most :data:`PLAN_POINTS`); ``score_map``: ``{id,
  extent_m}`` of the waiting position's score map when one exists (``GET
  /api/scoremap.png?id=...``), else None;
- ``events``: the last :data:`EVENTS_SHOWN` recorded control events.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from attendant.serve.controls import Controls
from attendant.serve.loop import LoopFrame, ServedLoop
from attendant.types import Pose2D, Track, Twist2D

PLAN_POINTS = 40
"""At most this many points of the plan are sent."""

EVENTS_SHOWN = 12
"""The snapshot carries this many of the latest events."""


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def pose_json(pose: Pose2D | None) -> dict[str, float | None] | None:
    """``{x_m, y_m, yaw_rad}`` (non-finite values None), or None."""
    if pose is None:
        return None
    return {"x_m": _finite(pose.x_m), "y_m": _finite(pose.y_m), "yaw_rad": _finite(pose.yaw_rad)}


def _track_json(track: Track, state: str) -> dict[str, Any]:
    return {
        "id": track.track_id,
        "x_m": _finite(track.x_m),
        "y_m": _finite(track.y_m),
        "vx_mps": _finite(track.vx_mps),
        "vy_mps": _finite(track.vy_mps),
        "state": state,
        "coasting": track.coasting,
    }


def score_map_id(frame: LoopFrame) -> int | None:
    """An id of the frame's waiting-position result (the same object keeps its id), None without maps."""
    waiting = frame.report.waiting
    if waiting is None or waiting.maps is None:
        return None
    return id(waiting)


def frame_json(frame: LoopFrame) -> dict[str, Any]:
    """The part of the snapshot that comes from one loop frame."""
    report, truth = frame.report, frame.truth
    odometry = frame.observation.odometry
    target_id = report.target.track_id if report.target is not None else None
    state = report.state.value
    people = [_track_json(t, state if t.track_id == target_id else "tracked") for t in report.tracks]
    plan: list[list[float]] = []
    if report.trajectory is not None:
        pts = report.trajectory.positions
        step = max(1, math.ceil(len(pts) / PLAN_POINTS))
        plan = [[float(x), float(y)] for x, y in np.asarray(pts[::step], dtype=np.float64) if math.isfinite(x + y)]
    waiting = report.waiting
    maps_id = score_map_id(frame)
    stopped_by = frame.override if frame.override and frame.cmd == Twist2D() else report.stopped_by
    return {
        "stamp_s": frame.stamp_s,
        "wall_s": frame.wall_s,
        "trial": frame.trial,
        "rtf": _finite(frame.rtf),
        "robot": pose_json(truth.robot if truth is not None else report.robot_pose or odometry.pose),
        "robot_estimate": pose_json(report.robot_pose),
        "robot_speed_mps": (
            math.hypot(truth.robot_twist.vx_mps, truth.robot_twist.vy_mps)
            if truth is not None
            else math.hypot(odometry.twist.vx_mps, odometry.twist.vy_mps)
        ),
        "cmd": {"vx_mps": frame.cmd.vx_mps, "vy_mps": frame.cmd.vy_mps, "wz_radps": frame.cmd.wz_radps},
        "people": people,
        "true_people": [
            {"id": p.person_id, "x_m": p.pose.x_m, "y_m": p.pose.y_m, "state": p.state.value, "target": p.is_target}
            for p in (truth.people if truth is not None else ())
        ],
        "target_id": target_id,
        "target_state": state,
        "lock": report.lock.value,
        "action": report.action.value,
        "note": report.note,
        "override": frame.override,
        "stopped_by": stopped_by,
        "goal": pose_json(report.goal),
        "waiting_position": pose_json(waiting.pose) if waiting is not None and waiting.found else None,
        "plan": plan,
        "score_map": (
            None
            if maps_id is None or waiting is None or waiting.maps is None
            else {"id": maps_id, "extent_m": list(waiting.maps.extent_m)}
        ),
    }


def clean(value: Any) -> Any:
    """``value`` with every non-finite float made None, through dicts and lists (JSON has no NaN)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    return value


def snapshot(runner: ServedLoop, controls: Controls) -> dict[str, Any]:
    """The whole state (see the module docstring); before the first frame, only the loop's phase and the controls."""
    view = controls.view()
    out: dict[str, Any] = {
        "phase": runner.phase,
        "error": runner.error,
        "scenario": runner.scenario.name,
        "condition": "adaptive" if runner.adaptive else "follow_only",
        "software_stop": view.software_stop,
        "paused": view.paused,
        "go_away": view.go_away,
        "staff_called": view.staff_called,
        "events": controls.events()[-EVENTS_SHOWN:],
    }
    frame = runner.latest()
    if frame is None:
        out.update({"stamp_s": None, "robot": None, "people": [], "target_id": None, "target_state": None})
        out.update({"action": None, "stopped_by": "", "lock": None})
        return out
    out.update(frame_json(frame))
    return dict(clean(out))
