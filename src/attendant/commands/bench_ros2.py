"""``attendant bench ros2``: the two-process closed loop over DDS on loopback (:mod:`attendant.io.ros2.bench`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from attendant.commands.common import Command, emit, seed
from attendant.commands.ros2_support import (
    STACK_HELP,
    require_cyclonedds,
    setup_logging,
)

# --------------------------------------------------------------------------


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="scenario1", help="scenario (default scenario1)")
    parser.add_argument(
        "--duration", type=float, default=None, help="simulated seconds (default 10; with --trial the scenario's)"
    )
    parser.add_argument("--stack", default=None, help=f"{STACK_HELP}; falls back to the stop stack if absent")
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


def _run_bench(args: argparse.Namespace) -> int:
    require_cyclonedds()
    setup_logging()
    from attendant.io.ros2.bench import Ros2Bench, run_ros2_bench

    bench = Ros2Bench(
        scenario=args.scenario,
        stack=args.stack,
        config=args.config,
        lockstep=args.lockstep,
        seed=args.seed,
        initial_pose=args.initial_pose,
        compare_in_process=args.compare_in_process,
        trial=args.trial,
        after_seated=args.after_seated,
        duration=args.duration,
        domain_id=args.domain_id,
    )
    emit(run_ros2_bench(bench), args.json)
    return 0


COMMANDS = [
    Command(
        ("bench", "ros2"),
        "two-process closed loop over DDS on loopback: scan-to-command latency; --trial: outcome vs in-process",
        _add_bench,
        _run_bench,
    ),
]
