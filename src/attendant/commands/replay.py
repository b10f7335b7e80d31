"""``attendant replay``: the stack on a recorded ROS 1 / ROS 2 bag, its outputs optionally recorded."""

from __future__ import annotations

import argparse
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

# ------------------------------------------------------------------------------


def _add_replay(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="ROS 1 .bag, ROS 2 bag directory, .mcap or .db3")
    parser.add_argument(
        "--scan-topic", action="append", default=None, metavar="TOPIC", help="scan topic (repeatable; default /scan)"
    )
    parser.add_argument("--odom-topic", default="/odom", help="odometry topic, or 'none' (default /odom)")
    parser.add_argument(
        "--mount",
        action="append",
        default=[],
        metavar="FRAME=X,Y,YAW_DEG,HEIGHT",
        help="a scanner's pose in base_link (m, deg) and height (m) when the bag has no /tf_static (repeatable)",
    )
    parser.add_argument("--scenario", default=None, help="scenario giving the map and seats")
    parser.add_argument("--map", type=Path, default=None, help="map_server YAML (instead of a scenario)")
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
    from attendant.io.ros2.replay import ReplayConfig, replay_bag
    from attendant.io.ros2.stack import DEFAULT_STACK, load_stack_factory
    from attendant.sim import default_scanners
    from attendant.world.grid import load_map

    if (args.scenario is None) == (args.map is None):
        raise AttendantError("replay needs exactly one of --scenario or --map (the stack needs a map)")
    config = ReplayConfig(
        scan_topics=tuple(args.scan_topic or ["/scan"]),
        odom_topic=None if args.odom_topic.lower() == "none" else args.odom_topic,
        mounts={**{s.name: (s.mount, s.height_m) for s in default_scanners()}, **_parse_mounts(args.mount)},
    )
    factory = load_stack_factory(args.stack or DEFAULT_STACK)
    scenario = load_scenario(args.scenario) if args.scenario else None
    grid = scenario.grid if scenario is not None else load_map(args.map)
    seats = scenario.seats if scenario is not None else ()
    stack = factory(grid, seats, args.config)
    recorder = open_recorder(args.record)
    try:
        summary = replay_bag(args.bag, stack, config, recorder)
    finally:
        if recorder is not None:
            recorder.close()
    emit({"bag": str(args.bag), **summary.as_dict()}, args.json)
    return 0


COMMANDS = [
    Command(
        ("replay",),
        "run the stack on a recorded ROS 1 / ROS 2 bag and optionally record its outputs",
        _add_replay,
        _run_replay,
    ),
]
