"""``attendant sweep CONFIG.yaml``: the attending experiment over a grid or random draws of named parameters."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from attendant.commands.common import ENGINE_EPILOG, Command, add_engine_options, opened_engine, positive_int
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts


def _add(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", type=Path, metavar="CONFIG.yaml", help="the sweep file (docs/cluster.md)")
    parser.add_argument(
        "--store",
        type=Path,
        default=Path("report/sweep"),
        metavar="PATH",
        help="results store folder the trials are appended to, resumable (default report/sweep)",
    )
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel processes (default 2)")
    parser.add_argument(
        "--dry-run", action="store_true", help="check the file and print the points and trials it would run"
    )
    parser.add_argument("--json", action="store_true", help="print the store's summary of the sweep as one JSON object")
    add_engine_options(parser, store=False)
    add_quiet(parser)
    parser.epilog = (
        "The sweep file names parameters of the experiment's configuration by their dotted path "
        "(trial.attendant.follow.distance_m) with a list of values each (grid: every combination) or ranges "
        "(random: draws); families NAME:SPLIT (train or validation) or scenarios; subjects. Each point is one run of "
        "the attending experiment, both conditions. " + ENGINE_EPILOG
    )


def _run(args: argparse.Namespace) -> int:
    from attendant.experiments.store_summary import text_lines
    from attendant.experiments.sweep import run_sweep, sweep_cost
    from attendant.experiments.sweep_config import load_sweep
    from attendant.experiments.trial_store import open_store

    cfg = load_sweep(args.config)
    cost = sweep_cost(cfg)
    if args.dry_run:
        out = {"file": str(args.config), "kind": cfg.kind, "parameters": list(cfg.parameters), **cost}
        out["points_list"] = list(cfg.points)
        print(json.dumps(out) if args.json else "\n".join(f"{k}: {v}" for k, v in out.items()))
        return 0
    open_store(args.store)  # a foreign store is refused before anything starts
    print(f"sweep: {cost['points']} point(s) x {cost['trials_per_point']} trials into {args.store}", file=sys.stderr)
    with interrupts(), ProgressBar("trials", args.quiet) as bar, opened_engine(args, bar.line) as engine:
        report = run_sweep(cfg, args.store, engine, bar, bar.line)
    if args.json:
        print(json.dumps(report, allow_nan=False))
    else:
        print("\n".join(text_lines(report)))
    return 0


COMMANDS = [
    Command(
        ("sweep",),
        "the attending experiment over a grid or random draws of named parameters, into a results store (resumable)",
        _add,
        _run,
    )
]
