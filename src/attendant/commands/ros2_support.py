"""What the ROS 2 commands share: Cyclone DDS check, logging, graph options, node settings."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path
from typing import Any

from attendant.errors import AttendantError

STACK_HELP = "stack factory as module:callable (default attendant.system:build_stack)"


def setup_logging() -> None:
    root = logging.getLogger()
    if not root.handlers:
        logging.basicConfig(
            level=logging.INFO, stream=sys.stderr, format="attendant %(name)s: %(levelname)s: %(message)s"
        )


def require_cyclonedds() -> None:
    try:
        import cyclonedds  # noqa: F401
    except ImportError as exc:
        raise AttendantError(f"ROS 2 commands need Cyclone DDS: pip install 'attendant[ros2]' ({exc})") from None


def _default_domain_id() -> int:
    value = os.environ.get("ROS_DOMAIN_ID", "0")
    try:
        return int(value)
    except ValueError:
        raise AttendantError(f"ROS_DOMAIN_ID must be an integer, got {value!r}") from None


def add_address_options(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--domain-id`` and ``--remap``: where a node lives on the DDS graph (:func:`node_config` reads them)."""
    parser.add_argument(
        "--domain-id", type=int, default=None, help="DDS domain (default: $ROS_DOMAIN_ID, else 0); 0-232"
    )
    parser.add_argument(
        "--remap",
        action="append",
        default=[],
        metavar="FROM:=TO",
        help="rename a topic (repeatable), e.g. odom:=base/odom",
    )


def add_attendant_node_options(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--scan-topic``, ``--initial-pose`` and ``--no-tf`` of the attendant's node (``ros2 run``, ``serve --ros2``)."""
    parser.add_argument(
        "--scan-topic",
        action="append",
        default=None,
        metavar="TOPIC",
        help="scan topic (repeatable; default the four of the simulator's rig)",
    )
    parser.add_argument(
        "--initial-pose",
        type=float,
        nargs=3,
        default=None,
        metavar=("X_M", "Y_M", "YAW_RAD"),
        help="the robot's start in the map (m, m, rad); later /initialpose messages (RViz) move it",
    )
    parser.add_argument(
        "--no-tf", action="store_true", help="do not publish map -> odom on tf (another node owns it, e.g. amcl)"
    )


def add_graph_options(parser: argparse.ArgumentParser) -> None:
    """:func:`add_address_options` and ``--record``."""
    add_address_options(parser)
    parser.add_argument(
        "--record",
        type=Path,
        metavar="BAG",
        help="record what the node sends and receives into the rosbag2 folder BAG (MCAP; BAG.mcap: the folder BAG)",
    )


def node_config(name: str, args: argparse.Namespace) -> Any:
    from attendant.io.ros2.names import parse_remaps
    from attendant.io.ros2.node import NodeConfig

    try:
        remaps = tuple(parse_remaps(args.remap).items())
        domain = args.domain_id if args.domain_id is not None else _default_domain_id()
        return NodeConfig(name=name, domain_id=domain, remaps=remaps)
    except ValueError as exc:
        raise AttendantError(str(exc)) from None


def open_recorder(path: Path | None) -> Any:
    if path is None:
        return None
    from attendant.io.recording import McapRecorder

    return McapRecorder.open(path)


def load_scenario(name: str) -> Any:
    from attendant.world.scenario import load_scenario, resolve_scenario

    return load_scenario(resolve_scenario(name))
