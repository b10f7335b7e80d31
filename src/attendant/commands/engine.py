"""``attendant bench engine``: the engines' throughput, per-trial overhead and a killed worker, as JSON."""

from __future__ import annotations

import argparse
import json
import sys

from attendant.commands.common import Command, positive_int
from attendant.errors import AttendantError


def _add(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--trials", type=positive_int, default=200, help="trials per engine (both conditions; default 200)"
    )
    parser.add_argument(
        "--trial-s", type=float, default=3.0, help="simulated time of each trial (s, default 3: short trials)"
    )
    parser.add_argument("--no-kill", action="store_true", help="leave out the run with a worker killed")
    parser.add_argument(
        "--overhead-only",
        action="store_true",
        help="only the serial run and the engines' own cost per trial (jobs of a trial's size that do nothing)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.epilog = (
        "Runs the same short trials in this process, on a local Dask cluster of 1 and of 2 workers, on the "
        "process pool of 2, and on 2 workers with one killed part-way; needs the `cluster` extra. Read every "
        "figure with the load average beside it: on a shared machine the throughput ratio is the machine's too."
    )


def _run(args: argparse.Namespace) -> int:
    if args.trial_s <= 0:
        raise AttendantError(f"--trial-s must be positive, got {args.trial_s}")
    try:
        import distributed  # noqa: F401  (the check only)
    except ImportError:
        from attendant.experiments.engine import CLUSTER_EXTRA_HINT

        raise AttendantError(f"bench engine runs the distributed engine: {CLUSTER_EXTRA_HINT}") from None
    from attendant.experiments.engine_bench import engine_bench

    report = engine_bench(
        args.trials, args.trial_s, lambda m: print(m, file=sys.stderr), not args.no_kill, args.overhead_only
    )
    print(json.dumps(report) if args.json else json.dumps(report, indent=2))
    return 0


COMMANDS = [
    Command(
        ("bench", "engine"),
        "throughput and per-trial overhead of the process pool and the Dask engine, and a killed worker",
        _add,
        _run,
    )
]
