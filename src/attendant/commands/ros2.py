"""ROS 2 commands: ``ros2 sim``, ``ros2 run``, ``ros2 recover``, ``replay`` and ``bench ros2``.

``ros2 sim`` and ``ros2 run`` join a ROS 2 graph over Cyclone DDS (the ``ros2`` extra),
on the loopback interface unless ``CYCLONEDDS_URI`` says otherwise (docs/ros2.md).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from attendant.commands.common import Command, emit, seed
from attendant.commands.long_run import stop_on_signals
from attendant.commands.ros2_support import (
    STACK_HELP,
    add_attendant_node_options,
    add_graph_options,
    load_scenario,
    node_config,
    open_recorder,
    require_cyclonedds,
    setup_logging,
)
from attendant.errors import AttendantError

# --- ros2 sim ----------------------------------------------------------------------------


def _add_sim(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML, or a shipped name such as scenario1")
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--rate-factor", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    parser.add_argument(
        "--lockstep", action="store_true", help="step when the command answering the last frame arrives"
    )
    parser.add_argument(
        "--wait-for-subscribers",
        type=float,
        default=0.0,
        metavar="S",
        help="wait up to S wall seconds for subscribers of the scans, odom, map and tf_static before starting",
    )
    parser.add_argument(
        "--wait-for-attendant",
        type=float,
        default=30.0,
        metavar="S",
        help="hold the scenario at t=0, its first frame sent again every step, until a command answers it "
        "(the attendant's stack ran), at most S wall seconds (default 30; 0: start at once)",
    )
    parser.add_argument(
        "--cmd-timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="a command older than S stops the robot (simulated s; wall s in lockstep; default 0.5)",
    )
    parser.add_argument(
        "--no-map-tf",
        action="store_true",
        help="do not publish the true map -> odom on tf (the attendant's localiser publishes it)",
    )
    add_graph_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout")


def _run_sim(args: argparse.Namespace) -> int:
    require_cyclonedds()
    setup_logging()
    stop_on_signals()
    from attendant.io.ros2.sim_node import SimNode, SimNodeConfig

    scenario = load_scenario(args.scenario)
    wait = args.wait_for_attendant
    if not (wait >= 0 and wait < float("inf")):
        raise AttendantError(f"--wait-for-attendant must be a finite number >= 0, got {wait}")
    try:
        config = SimNodeConfig(
            rate_factor=args.rate_factor,
            lockstep=args.lockstep,
            duration_s=args.duration,
            map_tf=not args.no_map_tf,
            cmd_timeout_s=args.cmd_timeout,
            hold_start=wait > 0,
            first_answer_timeout_s=wait if wait > 0 else args.cmd_timeout,
        )
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    graph = node_config("attendant_sim", args)
    recorder = open_recorder(args.record)
    sim = SimNode(scenario, graph, config, recorder=recorder)
    try:
        if args.wait_for_subscribers > 0 and not sim.wait_for_subscribers(args.wait_for_subscribers):
            logging.getLogger("attendant.ros2.sim").warning(
                "no subscriber to every scan topic after %.1f s; starting anyway", args.wait_for_subscribers
            )
        interrupted = False
        try:
            summary = sim.run(args.seed)
        except KeyboardInterrupt:  # Ctrl-C, SIGINT or SIGTERM: the run so far is the result
            summary, interrupted = sim.summary, True
    finally:
        sim.close()
        if recorder is not None:
            recorder.close()
    result = {"scenario": scenario.name, "seed": args.seed, "domain_id": graph.domain_id, **summary.as_dict()}
    if interrupted:
        result["interrupted"] = True
    if recorder is not None:
        result["recorded_messages"] = recorder.message_count
        result["recording"] = str(args.record)
    emit(result, args.json)
    return 0


# --- ros2 run ----------------------------------------------------------------------------


def _add_run(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help="configuration file of the stack")
    parser.add_argument("--stack", default=None, help=STACK_HELP)
    parser.add_argument(
        "--scenario",
        default=None,
        help="scenario YAML or shipped name giving the registered seats and the map now (default: both from the "
        "graph, /seats and /map, as ros2 sim publishes them)",
    )
    add_attendant_node_options(parser)
    parser.add_argument(
        "--frame-window",
        type=float,
        default=0.05,
        metavar="S",
        help="longest wait (wall s) for the other scanners once a frame's first scan is in (default 0.05)",
    )
    parser.add_argument("--duration", type=float, default=None, help="wall seconds to run (default: until Ctrl-C)")
    add_graph_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout at exit")


def _run_run(args: argparse.Namespace) -> int:
    require_cyclonedds()
    setup_logging()
    stop_on_signals()
    from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS, AttendantNode, AttendantNodeConfig
    from attendant.io.ros2.stack import DEFAULT_STACK, load_stack_factory

    factory = load_stack_factory(args.stack or DEFAULT_STACK)
    scenario = load_scenario(args.scenario) if args.scenario else None
    if args.config is not None and not args.config.exists():
        raise AttendantError(f"{args.config}: no such configuration file")
    if args.config is not None and (args.stack or DEFAULT_STACK) == DEFAULT_STACK:
        # the default stack is built only once the map arrives: check its file now, not then
        from attendant.system.config import load_config

        load_config(args.config)
    from attendant.types import Pose2D

    initial = Pose2D(*args.initial_pose) if args.initial_pose is not None else None
    try:
        config = AttendantNodeConfig(
            scan_topics=tuple(args.scan_topic or DEFAULT_SCAN_TOPICS),
            initial_pose=initial,
            publish_tf=not args.no_tf,
            frame_window_s=args.frame_window,
        )
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    graph = node_config("attendant", args)
    recorder = open_recorder(args.record)
    node = AttendantNode(
        graph,
        factory,
        seats=scenario.seats if scenario is not None else None,
        stack_config=args.config,
        config=config,
        recorder=recorder,
    )
    try:
        try:
            if scenario is not None:
                node.set_map(scenario.grid)
            summary = node.run(args.duration)
        except KeyboardInterrupt:  # Ctrl-C, SIGINT or SIGTERM: how a node is normally stopped
            node.stop_robot()
            summary = node.finish()
    finally:
        node.close()
        if recorder is not None:
            recorder.close()
    result = {"domain_id": graph.domain_id, **summary.as_dict()}
    if recorder is not None:
        result["recorded_messages"] = recorder.message_count
    emit(result, args.json)
    return 0


# --- ros2 view ---------------------------------------------------------------------------


def _add_view(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--save", type=Path, default=None, metavar="FILE.rrd", help="write the Rerun recording here")
    parser.add_argument("--spawn", action="store_true", help="open a Rerun viewer and stream to it")
    parser.add_argument(
        "--scan-topic",
        action="append",
        default=None,
        metavar="TOPIC",
        help="scan topic (repeatable; default the four of the simulator's rig)",
    )
    parser.add_argument("--duration", type=float, default=None, help="wall seconds to listen (default: until Ctrl-C)")
    parser.add_argument(
        "--domain-id", type=int, default=None, help="DDS domain (default: $ROS_DOMAIN_ID, else 0); 0-232"
    )
    parser.add_argument("--remap", action="append", default=[], metavar="FROM:=TO", help="rename a topic (repeatable)")


def _run_view(args: argparse.Namespace) -> int:
    require_cyclonedds()
    setup_logging()
    stop_on_signals()
    if args.save is None and not args.spawn:
        raise AttendantError("ros2 view needs --save FILE.rrd and/or --spawn")
    try:
        from attendant.io.ros2.live_view import LiveView, open_stream
    except ImportError as exc:
        raise AttendantError(f"the live view needs Rerun: pip install 'attendant[viz]' ({exc})") from None
    from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS

    scans = tuple(args.scan_topic or DEFAULT_SCAN_TOPICS)
    view = LiveView(node_config("attendant_view", args), open_stream(args.save, args.spawn), scans)
    try:
        if args.duration is None:
            while True:
                view.spin(1.0)
        else:
            view.spin(args.duration)
    except KeyboardInterrupt:
        pass
    finally:
        view.close()
    print(f"logged {view.logged} entities" + (f" to {args.save}" if args.save else ""), file=sys.stderr)
    return 0


# --- ros2 recover ------------------------------------------------------------------------


def _add_recover(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "recording",
        type=Path,
        help="a recording cut short (killed process, full disk): rosbag2 folder or .mcap; only read, never changed",
    )
    parser.add_argument(
        "output",
        type=Path,
        help="the complete rosbag2 folder to write (exact counts in metadata.yaml); a new path, not the recording, "
        "inside it or holding it",
    )
    parser.add_argument(
        "--force", action="store_true", help="replace an existing output (once the new bag is complete)"
    )


def _run_recover(args: argparse.Namespace) -> int:
    from attendant.io.recording import recover_recording

    count = recover_recording(args.recording, args.output, force=args.force)
    print(f"{args.output}: {count} messages recovered from {args.recording}")
    return 0


COMMANDS = [
    Command(
        ("ros2", "sim"),
        "run the simulator as a ROS 2 node (scans, odom, map, tf, ground truth; obeys cmd_vel)",
        _add_sim,
        _run_sim,
    ),
    Command(
        ("ros2", "run"),
        "run the attendant as a ROS 2 node (scans, odom, map, initialpose in; cmd_vel, people, state, goal, "
        "robot_pose, tf out)",
        _add_run,
        _run_run,
    ),
    Command(
        ("ros2", "view"),
        "live view of a run over DDS in Rerun (map, robot, scans, people, goal, state; needs attendant[viz])",
        _add_view,
        _run_view,
    ),
    Command(
        ("ros2", "recover"),
        "rewrite a recording cut short into a complete rosbag2 folder (index, summary, exact metadata.yaml)",
        _add_recover,
        _run_recover,
    ),
]
