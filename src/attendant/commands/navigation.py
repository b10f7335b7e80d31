"""Navigation commands: ``attendant eval localization`` and ``attendant bench planning``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from attendant.commands.common import Command, jsonable, seed
from attendant.errors import AttendantError


def _print(result: dict[str, Any], as_json: bool) -> None:
    clean = jsonable(result)
    if as_json:
        print(json.dumps(clean))
        return
    for key, value in clean.items():
        if isinstance(value, dict):
            print(f"{key}:")
            for k, v in value.items():
                print(f"  {k}: {v}")
        else:
            print(f"{key}: {value}")


def _add_eval_localization(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file or shipped scenario name")
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
    parser.add_argument(
        "--duration", type=float, default=None, help="episode length in seconds (default: the scenario's)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_eval_localization(args: argparse.Namespace) -> int:
    from attendant.evaluation.navigation.runs import evaluate_localization
    from attendant.navigation.localization import MclConfig
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario(args.scenario))
    duration = float(scenario.duration_s if args.duration is None else args.duration)
    if not (math.isfinite(duration) and duration > 1.0):
        raise AttendantError(f"--duration must be a number of seconds above 1, got {duration}")
    print(f"localisation: {scenario.name}, seed {args.seed}, {duration:.0f} s x 3 episodes", file=sys.stderr)
    _print(evaluate_localization(scenario, args.seed, duration, MclConfig()), args.json)
    return 0


def _add_bench_planning(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--problems-per-map", type=int, default=20, help="seeded problems per map (default 20)")
    parser.add_argument("--seed", type=seed, default=0, help="problem seed (default 0)")
    parser.add_argument("--replans", type=int, default=3, help="warm replans per problem (default 3)")
    parser.add_argument(
        "--budget-ms",
        type=float,
        default=200.0,
        help="RRT*'s fixed wall-clock budget per plan in ms, besides ours on each problem (default 200)",
    )
    parser.add_argument("--no-ompl", action="store_true", help="skip the OMPL RRT* baseline")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_bench_planning(args: argparse.Namespace) -> int:
    from attendant.evaluation.navigation.benchmark import run_planning_benchmark

    if args.problems_per_map < 1 or args.replans < 0 or not args.budget_ms > 0:
        raise AttendantError("--problems-per-map must be >= 1, --replans >= 0, --budget-ms > 0")
    print(
        f"planning benchmark: {args.problems_per_map} problems x 3 maps, {args.replans} replans; "
        f"RRT* in space-time with our cold plan's time and with {args.budget_ms:.0f} ms",
        file=sys.stderr,
    )
    result = run_planning_benchmark(
        args.problems_per_map, args.seed, args.replans, args.budget_ms / 1e3, not args.no_ompl
    )
    _print(result, args.json)
    return 0


COMMANDS = [
    Command(
        path=("eval", "localization"),
        help="Monte Carlo localisation in the simulator: RMSE, update time, recovery from a wrong pose",
        add_arguments=_add_eval_localization,
        run=_run_eval_localization,
    ),
    Command(
        path=("bench", "planning"),
        help="kinodynamic planner (closed-loop settings) vs OMPL RRT* in space-time on seeded problems with moving people",
        add_arguments=_add_bench_planning,
        run=_run_bench_planning,
    ),
]
