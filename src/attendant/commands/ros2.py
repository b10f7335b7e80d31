"""ROS 2 commands: ``ros2 sim``, ``ros2 run``, ``ros2 recover``, ``replay`` and ``bench ros2``.

``ros2 sim`` and ``ros2 run`` join a ROS 2 graph over Cyclone DDS (the ``ros2`` extra),
on the loopback interface unless ``CYCLONEDDS_URI`` says otherwise (docs/ros2.md).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import random
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from attendant.cli import Command, seed
from attendant.errors import AttendantError

TRIAL_LOCKSTEP_CMD_TIMEOUT_S = 2.0
"""Wall time the simulator waits for each answer in a lockstep ``bench ros2 --trial``."""

LOCKSTEP_FRAME_WINDOW_S = 0.5
"""Frame window (wall s) of the attendant in a lockstep bench: a loaded host may pause the simulator between scans."""

_STACK_HELP = "stack factory as module:callable (default attendant.system:build_stack)"


def _setup_logging() -> None:
    root = logging.getLogger()
    if not root.handlers:
        logging.basicConfig(
            level=logging.INFO, stream=sys.stderr, format="attendant %(name)s: %(levelname)s: %(message)s"
        )


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _stop_on_signals() -> None:
    """SIGINT and SIGTERM stop a node as Ctrl-C does.

    Also when it was started in the background of a script, where SIGINT is ignored, and
    by ``ros2 launch``, ``docker stop`` or systemd (SIGTERM): the node then stops the robot
    and prints its summary.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)


def _require_cyclonedds() -> None:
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


def _add_graph_options(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument(
        "--record",
        type=Path,
        metavar="BAG",
        help="record what the node sends and receives into the rosbag2 folder BAG (MCAP; BAG.mcap: the folder BAG)",
    )


def _node_config(name: str, args: argparse.Namespace) -> Any:
    from attendant.io.ros2.names import parse_remaps
    from attendant.io.ros2.node import NodeConfig

    try:
        remaps = tuple(parse_remaps(args.remap).items())
        domain = args.domain_id if args.domain_id is not None else _default_domain_id()
        return NodeConfig(name=name, domain_id=domain, remaps=remaps)
    except ValueError as exc:
        raise AttendantError(str(exc)) from None


def _open_recorder(path: Path | None) -> Any:
    if path is None:
        return None
    from attendant.io.recording import McapRecorder

    return McapRecorder.open(path)


def _load_scenario(name: str) -> Any:
    from attendant.world.scenario import load_scenario, resolve_scenario

    return load_scenario(resolve_scenario(name))


def _emit(result: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")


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
    _add_graph_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout")


def _run_sim(args: argparse.Namespace) -> int:
    _require_cyclonedds()
    _setup_logging()
    _stop_on_signals()
    from attendant.io.ros2.sim_node import SimNode, SimNodeConfig

    scenario = _load_scenario(args.scenario)
    try:
        config = SimNodeConfig(
            rate_factor=args.rate_factor,
            lockstep=args.lockstep,
            duration_s=args.duration,
            map_tf=not args.no_map_tf,
            cmd_timeout_s=args.cmd_timeout,
        )
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    node_config = _node_config("attendant_sim", args)
    recorder = _open_recorder(args.record)
    sim = SimNode(scenario, node_config, config, recorder=recorder)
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
    result = {"scenario": scenario.name, "seed": args.seed, "domain_id": node_config.domain_id, **summary.as_dict()}
    if interrupted:
        result["interrupted"] = True
    if recorder is not None:
        result["recorded_messages"] = recorder.message_count
        result["recording"] = str(args.record)
    _emit(result, args.json)
    return 0


# --- ros2 run ----------------------------------------------------------------------------


def _add_run(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help="configuration file of the stack")
    parser.add_argument("--stack", default=None, help=_STACK_HELP)
    parser.add_argument(
        "--scenario",
        default=None,
        help="scenario YAML or shipped name giving the registered seats (and the map if none is published)",
    )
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
    parser.add_argument(
        "--frame-window",
        type=float,
        default=0.05,
        metavar="S",
        help="longest wait (wall s) for the other scanners once a frame's first scan is in (default 0.05)",
    )
    parser.add_argument("--duration", type=float, default=None, help="wall seconds to run (default: until Ctrl-C)")
    _add_graph_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout at exit")


def _run_run(args: argparse.Namespace) -> int:
    _require_cyclonedds()
    _setup_logging()
    _stop_on_signals()
    from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS, AttendantNode, AttendantNodeConfig
    from attendant.io.ros2.stack import DEFAULT_STACK, load_stack_factory

    factory = load_stack_factory(args.stack or DEFAULT_STACK)
    scenario = _load_scenario(args.scenario) if args.scenario else None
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
    node_config = _node_config("attendant", args)
    recorder = _open_recorder(args.record)
    node = AttendantNode(
        node_config,
        factory,
        seats=scenario.seats if scenario is not None else (),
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
    result = {"domain_id": node_config.domain_id, **summary.as_dict()}
    if recorder is not None:
        result["recorded_messages"] = recorder.message_count
    _emit(result, args.json)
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
    _require_cyclonedds()
    _setup_logging()
    _stop_on_signals()
    if args.save is None and not args.spawn:
        raise AttendantError("ros2 view needs --save FILE.rrd and/or --spawn")
    try:
        from attendant.io.ros2.live_view import LiveView, open_stream
    except ImportError as exc:
        raise AttendantError(f"the live view needs Rerun: pip install 'attendant[viz]' ({exc})") from None
    from attendant.io.ros2.attendant_node import DEFAULT_SCAN_TOPICS

    scans = tuple(args.scan_topic or DEFAULT_SCAN_TOPICS)
    view = LiveView(_node_config("attendant_view", args), open_stream(args.save, args.spawn), scans)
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


# --- replay ------------------------------------------------------------------------------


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
    parser.add_argument("--stack", default=None, help=_STACK_HELP)
    parser.add_argument("--config", type=Path, default=None, help="configuration file of the stack")
    parser.add_argument(
        "--record", type=Path, metavar="BAG", help="record inputs and the stack's outputs into the rosbag2 folder BAG"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON summary object on stdout")


def _parse_mounts(items: list[str]) -> dict[str, Any]:
    import math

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
    _setup_logging()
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
    scenario = _load_scenario(args.scenario) if args.scenario else None
    grid = scenario.grid if scenario is not None else load_map(args.map)
    seats = scenario.seats if scenario is not None else ()
    stack = factory(grid, seats, args.config)
    recorder = _open_recorder(args.record)
    try:
        summary = replay_bag(args.bag, stack, config, recorder)
    finally:
        if recorder is not None:
            recorder.close()
    _emit({"bag": str(args.bag), **summary.as_dict()}, args.json)
    return 0


# --- bench ros2 --------------------------------------------------------------------------


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="scenario1", help="scenario (default scenario1)")
    parser.add_argument(
        "--duration", type=float, default=None, help="simulated seconds (default 10; with --trial the scenario's)"
    )
    parser.add_argument("--stack", default=None, help=f"{_STACK_HELP}; falls back to the stop stack if absent")
    parser.add_argument("--config", type=Path, default=None, help="configuration file of the stack")
    parser.add_argument("--lockstep", action="store_true", help="lockstep instead of real time")
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
    parser.add_argument(
        "--initial-pose",
        action="store_true",
        help="give the attendant the scenario's robot start (--trial always does)",
    )
    parser.add_argument(
        "--compare-in-process",
        action="store_true",
        help="also run the same stack in-process and report how far the final poses differ",
    )
    parser.add_argument(
        "--trial",
        action="store_true",
        help="run the scenario as a trial (initial pose, ends AFTER_SEATED s after the target sits) over DDS and "
        "in-process (attendant.experiments.trial.run_trial); report both outcomes",
    )
    parser.add_argument(
        "--after-seated", type=float, default=None, metavar="S", help="with --trial: seconds after the target sat"
    )
    parser.add_argument(
        "--domain-id",
        type=int,
        default=None,
        help="DDS domain of the two processes, 0-232 (default: a random one in 100-199, away from a robot's)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _in_process(scenario: Any, factory: Any, config: Path | None, seed: int, steps: int, initial: bool) -> Any:
    """Final ground truth of the closed loop run in one process (the reference for the DDS loop)."""
    from attendant.io.ros2.attendant_stack import node_stack
    from attendant.io.ros2.stack import Localizing
    from attendant.sim import SimEnv

    env = SimEnv(scenario)
    obs = env.reset(seed)
    truth = env.truth()
    stack = node_stack(factory(scenario.grid, scenario.seats, config))
    if initial and isinstance(stack, Localizing):
        stack.relocalize(scenario.robot_start, None, None)
    for _ in range(steps):
        obs, truth = env.step(stack.step(obs.scans, obs.odometry, obs.stamp_s).cmd)
    return truth


def _trial_config(args: argparse.Namespace) -> Any:
    from attendant.experiments.trial import TrialConfig
    from attendant.system.config import AttendantConfig, load_config

    attendant = load_config(args.config) if args.config is not None else AttendantConfig()
    try:
        if args.after_seated is None:
            return TrialConfig(attendant=attendant)
        return TrialConfig(after_seated_s=args.after_seated, attendant=attendant)
    except ValueError as exc:
        raise AttendantError(str(exc)) from None


def _latency(values: list[float], prefix: str) -> dict[str, Any]:
    lat = sorted(values)
    return {
        f"{prefix}_median_ms": round(statistics.median(lat), 3) if lat else None,
        f"{prefix}_p95_ms": round(lat[int(0.95 * (len(lat) - 1))], 3) if lat else None,
    }


def _run_bench(args: argparse.Namespace) -> int:
    _require_cyclonedds()
    _setup_logging()
    from attendant.io.ros2 import conversions as cv
    from attendant.io.ros2 import msgs
    from attendant.io.ros2.closed_loop import TruthLog, WireLog, compare, in_process_figures, wire_outcome
    from attendant.io.ros2.node import LOOPBACK_CONFIG, MAX_DOMAIN_ID, NodeConfig
    from attendant.io.ros2.sim_node import SimNode, SimNodeConfig
    from attendant.io.ros2.stack import DEFAULT_STACK, load_stack_factory

    stack = args.stack or DEFAULT_STACK
    try:
        factory = load_stack_factory(stack)
    except AttendantError as exc:
        if args.stack is not None or args.trial:
            raise
        print(f"attendant: {exc}; using the stop stack", file=sys.stderr)
        stack = "attendant.io.ros2.stack:stop_stack"
        factory = load_stack_factory(stack)
    scenario = _load_scenario(args.scenario)
    trial_cfg = _trial_config(args) if args.trial else None
    sim_config = None
    if trial_cfg is not None:
        from attendant.experiments.trial import sim_config_for

        sim_config = sim_config_for(trial_cfg.attendant)
    duration = args.duration if args.duration is not None else (scenario.duration_s if args.trial else 10.0)
    domain = args.domain_id
    if domain is None:
        domain = random.Random(os.getpid() ^ time.time_ns()).randrange(100, 200)
    elif not 0 <= domain <= MAX_DOMAIN_ID:
        raise AttendantError(f"--domain-id must be in 0-{MAX_DOMAIN_ID}, got {domain}")
    env = {**os.environ, "CYCLONEDDS_URI": os.environ.get("CYCLONEDDS_URI") or LOOPBACK_CONFIG}
    os.environ["CYCLONEDDS_URI"] = env["CYCLONEDDS_URI"]
    run_cmd = [sys.executable, "-m", "attendant.cli", "ros2", "run", "--stack", stack, "--domain-id", str(domain)]
    run_cmd += ["--scenario", args.scenario, "--json", "--duration", str(duration * 3 + 30)]
    if args.trial or args.initial_pose:
        start = scenario.robot_start
        run_cmd += ["--initial-pose", repr(start.x_m), repr(start.y_m), repr(start.yaw_rad)]
    if args.config is not None:
        run_cmd += ["--config", str(args.config)]
    if args.lockstep:  # the simulator waits for every answer: so may the attendant for every scan of a frame
        run_cmd += ["--frame-window", str(LOCKSTEP_FRAME_WINDOW_S)]
    child = subprocess.Popen(run_cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sim = SimNode(
        scenario,
        NodeConfig("attendant_sim", domain),
        # In a lockstep trial a slow frame (the waiting-position search) must not become a stop the
        # in-process run does not have: the simulator waits up to 2 s of wall time for each answer.
        SimNodeConfig(
            lockstep=args.lockstep,
            duration_s=duration,
            map_tf=False,
            cmd_timeout_s=TRIAL_LOCKSTEP_CMD_TIMEOUT_S if args.trial and args.lockstep else 0.5,
        ),
        sim_config,
    )
    people_received_s: dict[int, float] = {}
    wire = WireLog()
    truth_log = TruthLog(trial_cfg.after_seated_s if trial_cfg is not None else math.inf)

    def on_people(msg: Any) -> None:
        stamp = msg.header.stamp
        people_received_s.setdefault(stamp.sec * 1_000_000_000 + stamp.nanosec, time.monotonic())

    def on_state(msg: Any) -> None:
        wire.states[int(msg.sample_info.source_timestamp) * 1e-9] = cv.human_state_from_ros(msg)

    def on_goal(msg: Any) -> None:
        wire.goal_stamps_s.append(cv.time_from_ros(msg.header.stamp))

    sim.node.subscribe("people", msgs.PoseArray, on_people)
    sim.node.subscribe("target/state", msgs.String, on_state)
    sim.node.subscribe("goal", msgs.PoseStamped, on_goal)
    child_out, child_err = "", ""
    try:
        matched = sim.wait_for_subscribers(30.0)
        summary = sim.run(args.seed, truth_log.observe)
        sim.node.spin_once(0.1)  # the outputs of the last frame
    finally:
        sim.close()
        exited_early = child.poll() is not None
        child.send_signal(signal.SIGTERM)
        try:
            child_out, child_err = child.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            child.kill()
            child_out, child_err = child.communicate()
    matched_ms = [
        (people_received_s[ns] - sent) * 1e3 for ns, sent in sim.frames_sent_s.items() if ns in people_received_s
    ]
    result = {
        "bench": "ros2",
        "scenario": scenario.name,
        "stack": stack,
        "mode": "lockstep" if args.lockstep else "real time",
        "domain_id": domain,
        "attendant_connected": matched,
        **summary.as_dict(),
        "frames_with_outputs": len(matched_ms),
        **_latency(matched_ms, "scan_to_outputs_latency"),
    }
    try:
        result["attendant_node"] = json.loads(child_out.strip().splitlines()[-1])
    except (ValueError, IndexError):
        result["attendant_node"] = None
    if exited_early:
        lines = [ln for ln in child_err.splitlines() if ln.strip()]
        result["attendant_exited_early"] = lines[-1] if lines else "no message"
    if args.compare_in_process and summary.final_truth is not None:
        initial = args.initial_pose or args.trial
        ref = _in_process(scenario, factory, args.config, args.seed, summary.steps, initial)
        dds = summary.final_truth
        result["in_process_final_robot_pose"] = [
            round(ref.robot.x_m, 3),
            round(ref.robot.y_m, 3),
            round(ref.robot.yaw_rad, 3),
        ]
        result["in_process_final_target_state"] = ref.target.state.value
        result["in_process_final_robot_target_distance_m"] = round(ref.robot.distance_to(ref.target.pose), 3)
        result["final_robot_pose_difference_m"] = round(ref.robot.distance_to(dds.robot), 4)
    if trial_cfg is not None:
        from attendant.experiments.trial import run_trial

        adaptive = trial_cfg.attendant.adaptive
        dds_fig = wire_outcome(truth_log, wire, adaptive)
        print("attendant: running the same trial in-process", file=sys.stderr)
        ref_fig = in_process_figures(run_trial(scenario, args.seed, adaptive, cfg=trial_cfg))
        result["trial"] = {
            "condition": "with" if adaptive else "without",
            "after_seated_s": trial_cfg.after_seated_s,
            "dds": dds_fig,
            "in_process": ref_fig,
            **compare(dds_fig, ref_fig),
        }
    _emit(result, args.json)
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
    Command(
        ("replay",),
        "run the stack on a recorded ROS 1 / ROS 2 bag and optionally record its outputs",
        _add_replay,
        _run_replay,
    ),
    Command(
        ("bench", "ros2"),
        "two-process closed loop over DDS on loopback: scan-to-command latency; --trial: outcome vs in-process",
        _add_bench,
        _run_bench,
    ),
]
