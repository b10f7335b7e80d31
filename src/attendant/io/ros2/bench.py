"""The two-process closed loop over DDS on loopback as a benchmark (``attendant bench ros2``).

The simulator runs as a node in this process and the attendant as ``attendant ros2 run`` in a
child process, on a DDS domain of their own. Figures: scan-to-outputs latency (wall ms, median
and p95 over the frames answered), the simulator's summary, the child's own summary; with
``compare_in_process`` the final robot pose against the same stack run in one process; with
``trial`` the outcome of a whole trial over DDS against :func:`attendant.experiments.trial.run_trial`.
"""

from __future__ import annotations

import json
import math
import os
import random
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attendant.errors import AttendantError
from attendant.world.scenario import load_scenario, resolve_scenario

TRIAL_LOCKSTEP_CMD_TIMEOUT_S = 2.0
"""Wall time the simulator waits for each answer in a lockstep trial."""

LOCKSTEP_FRAME_WINDOW_S = 0.5
"""Frame window (wall s) of the attendant in a lockstep bench: a loaded host may pause the simulator between scans."""


@dataclass(frozen=True)
class Ros2Bench:
    """One benchmark run.

    ``stack``: the attendant's stack factory (``module:callable``; ``None``: the default, or the
    stop stack when the default cannot be loaded and no trial is asked for). ``duration_s``:
    simulated seconds (``None``: 10, or the scenario's with ``trial``). ``domain_id``: the DDS
    domain (``None``: a random one in 100-199). ``after_seated_s``: with ``trial``, how long
    after the target sat the trial ends (``None``: the trial's default).
    """

    scenario: str = "scenario1"
    stack: str | None = None
    config: Path | None = None
    lockstep: bool = False
    seed: int = 0
    initial_pose: bool = False
    compare_in_process: bool = False
    trial: bool = False
    after_seated: float | None = None
    duration: float | None = None
    domain_id: int | None = None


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


def _trial_config(args: Ros2Bench) -> Any:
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


def run_ros2_bench(args: Ros2Bench) -> dict[str, Any]:
    """Run the simulator here and the attendant in a child process over DDS; the figures (see :class:`Ros2Bench`)."""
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
    scenario = load_scenario(resolve_scenario(args.scenario))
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
    return result
