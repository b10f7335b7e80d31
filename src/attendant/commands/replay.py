"""``attendant replay``: the stack on a recorded ROS 1 / ROS 2 bag, its outputs optionally recorded.

By default everything comes from the recording: its LaserScan topics, ``/odom``, ``/map``,
``/seats`` and the robot's first pose (``/initialpose``, ``/robot_pose`` or
``/ground_truth/robot``); ``--scan-topic``, ``--odom-topic``, ``--map``, ``--scenario`` and
``--initial-pose`` say otherwise. The map is checked against the first frame's scans
(:mod:`attendant.io.ros2.map_check`) before the stack runs.
"""

from __future__ import annotations

import argparse
import logging
import math
from pathlib import Path
from typing import Any

from attendant.commands.common import Command, emit
from attendant.commands.ros2_support import (
    STACK_HELP,
    load_scenario,
    open_recorder,
    setup_logging,
)
from attendant.errors import AttendantError

LOG = logging.getLogger("attendant.replay")

# ------------------------------------------------------------------------------


def _add_replay(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="ROS 1 .bag, ROS 2 bag directory, .mcap or .db3")
    parser.add_argument(
        "--scan-topic",
        action="append",
        default=None,
        metavar="TOPIC",
        help="scan topic (repeatable; default: every sensor_msgs/LaserScan topic of the bag)",
    )
    parser.add_argument(
        "--odom-topic", default=None, help="odometry topic, or 'none' (default: /odom, else the bag's only one)"
    )
    parser.add_argument(
        "--mount",
        action="append",
        default=[],
        metavar="FRAME=X,Y,YAW_DEG,HEIGHT",
        help="a scanner's pose in base_link (m, deg) and height (m) when the bag has no /tf_static (repeatable)",
    )
    parser.add_argument(
        "--scenario", default=None, help="scenario giving the seats (and the map when the bag has no /map)"
    )
    parser.add_argument("--map", type=Path, default=None, help="map_server YAML (default: the bag's /map)")
    parser.add_argument(
        "--initial-pose",
        type=float,
        nargs=3,
        default=None,
        metavar=("X_M", "Y_M", "YAW_RAD"),
        help="the robot's start in the map (default: the bag's first pose, else where the map check puts it)",
    )
    parser.add_argument("--stack", default=None, help=STACK_HELP)
    parser.add_argument("--config", type=Path, default=None, help="configuration file of the stack")
    parser.add_argument(
        "--record", type=Path, metavar="BAG", help="record inputs and the stack's outputs into the rosbag2 folder BAG"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout")


def _parse_mounts(items: list[str]) -> dict[str, Any]:

    from attendant.types import Pose2D

    out: dict[str, Any] = {}
    for item in items:
        frame, sep, values = item.partition("=")
        parts = values.split(",")
        try:
            x, y, yaw_deg, height = (float(v) for v in parts)
        except ValueError:
            raise AttendantError(f"--mount {item!r} must be FRAME=X,Y,YAW_DEG,HEIGHT") from None
        if not sep or not frame or not all(math.isfinite(v) for v in (x, y, yaw_deg, height)):
            raise AttendantError(f"--mount {item!r} must be FRAME=X,Y,YAW_DEG,HEIGHT with finite numbers")
        out[frame] = (Pose2D(x, y, math.radians(yaw_deg)), height)
    return out


def _run_replay(args: argparse.Namespace) -> int:
    setup_logging()
    from attendant.io.ros2.attendant_stack import node_stack
    from attendant.io.ros2.map_check import check_map
    from attendant.io.ros2.replay import ReplayConfig, first_frame, replay_bag
    from attendant.io.ros2.replay_inputs import bag_inputs
    from attendant.io.ros2.stack import DEFAULT_STACK, Localizing, load_stack_factory
    from attendant.io.ros2.stack_builder import same_grid
    from attendant.sim import default_scanners
    from attendant.types import Pose2D
    from attendant.world.grid import load_map

    if args.scenario is not None and args.map is not None:
        raise AttendantError("replay takes --scenario or --map, not both (the scenario's map would be unused)")
    inputs = bag_inputs(args.bag)
    listing = ", ".join(f"{t} ({k})" for t, k in sorted(inputs.topics.items())) or "no topics"
    scan_topics = tuple(args.scan_topic) if args.scan_topic else inputs.scan_topics
    if not scan_topics:
        raise AttendantError(f"{args.bag}: no sensor_msgs/LaserScan topic in the bag; it has: {listing}")
    odom_topic = inputs.odom_topic if args.odom_topic is None else args.odom_topic
    if odom_topic is not None and odom_topic.lower() == "none":
        odom_topic = None
    config = ReplayConfig(
        scan_topics=scan_topics,
        odom_topic=odom_topic,
        mounts={**{s.name: (s.mount, s.height_m) for s in default_scanners()}, **_parse_mounts(args.mount)},
    )
    factory = load_stack_factory(args.stack or DEFAULT_STACK)
    scenario = load_scenario(args.scenario) if args.scenario else None
    if args.map is not None:
        grid, map_source = load_map(args.map), str(args.map)
    elif inputs.grid is not None:
        grid, map_source = inputs.grid, f"{args.bag} /map"
    elif scenario is not None:
        grid, map_source = scenario.grid, f"scenario {scenario.name}"
    else:
        raise AttendantError(f"{args.bag}: the bag has no /map; give --map MAP.yaml or --scenario S")
    if scenario is not None and inputs.grid is not None and args.map is None and not same_grid(grid, scenario.grid):
        LOG.warning("the bag's /map is not the map of %s: the bag's is used (--map chooses another)", scenario.name)
    if scenario is not None:
        seats, seats_source = scenario.seats, f"scenario {scenario.name}"
    elif inputs.seats is not None:
        seats, seats_source = inputs.seats, f"{args.bag} /seats"
    else:
        seats, seats_source = (), "none"
        LOG.warning("no registered seats (no /seats in the bag, no --scenario): sitting cannot be recognised")
    scans = first_frame(args.bag, config)
    hint = inputs.first_pose[1] if inputs.first_pose is not None else None
    check = check_map(grid, scans, hint=hint)
    _say_map_check(check, map_source, hint)
    if args.initial_pose is not None:
        initial, pose_source = Pose2D(*args.initial_pose), "--initial-pose"
    elif inputs.first_pose is not None:
        initial, pose_source = inputs.first_pose[1], f"{args.bag} {inputs.first_pose[0]}"
    elif check.matches and not check.ambiguous and check.pose is not None:
        initial, pose_source = check.pose, "map check"
    else:
        initial, pose_source = None, "none (global localisation)"
    stack = node_stack(factory(grid, seats, args.config))
    if initial is not None and isinstance(stack, Localizing):
        try:
            stack.relocalize(initial, None, None)
        except ValueError as exc:
            LOG.warning("initial pose %s not taken: %s", initial, exc)
    recorder = open_recorder(args.record)
    try:
        summary = replay_bag(args.bag, stack, config, recorder)
    finally:
        if recorder is not None:
            recorder.close()
    pose = [round(v, 3) for v in (initial.x_m, initial.y_m, initial.yaw_rad)] if initial is not None else None
    result = {
        "bag": str(args.bag),
        "scan_topics": list(scan_topics),
        "odom_topic": odom_topic,
        "map": {"source": map_source, "cells": [grid.width, grid.height], "check": check.as_dict()},
        "seats": {"source": seats_source, "count": len(seats)},
        "initial_pose": {"source": pose_source, "pose": pose},
        **summary.as_dict(),
    }
    emit(result, args.json)
    return 0


def _say_map_check(check: Any, source: str, hint: Any) -> None:
    """Log the map check's verdict: a warning when the map does not match the scans or the recorded pose."""
    p = check.pose
    where = f"({p.x_m:.2f}, {p.y_m:.2f}) m, {math.degrees(p.yaw_rad):.0f} deg" if p is not None else "no pose"
    figures = (
        f"{check.fraction:.0%} of {check.points} scan end points of the first frame lie within "
        f"{check.near_m:.2f} m of an occupied cell and {check.through:.0%} of the beams cross one, at the best "
        f"pose {where}"
    )
    if not check.matches:
        LOG.warning(
            "the map (%s) does not match the scans: %s (a matching map: 80 %% or more, under 5 %%)", source, figures
        )
    elif hint is not None and check.hint_fraction is not None and check.hint_fraction < 0.5:
        LOG.warning(
            "the map (%s) matches the scans at %s but not at the pose the bag records (%.2f, %.2f) m: "
            "only %.0f%% of end points there; is the map's origin the recording's?",
            source,
            where,
            hint.x_m,
            hint.y_m,
            100 * check.hint_fraction,
        )
    else:
        LOG.info("the map (%s) matches the scans: %s", source, figures)


COMMANDS = [
    Command(
        ("replay",),
        "run the stack on a recorded ROS 1 / ROS 2 bag and optionally record its outputs",
        _add_replay,
        _run_replay,
    ),
]
