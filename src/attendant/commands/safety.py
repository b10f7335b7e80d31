"""``attendant bench safety``: contacts, stand-ups and the shipped scenarios against their targets."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from attendant.commands.common import (
    ENGINE_EPILOG,
    Command,
    add_engine_options,
    jsonable,
    opened_engine,
    positive_int,
    seed,
)
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts


def _add(parser: argparse.ArgumentParser) -> None:
    from attendant.scenarios.families import FAMILIES, SPLITS

    parser.add_argument(
        "--split", choices=list(SPLITS), default="validation", help="the families' seed split (default validation)"
    )
    parser.add_argument(
        "--per-family",
        type=positive_int,
        default=16,
        help="scenarios per family, from the split's first seed (default 16)",
    )
    parser.add_argument(
        "--family",
        action="append",
        choices=list(FAMILIES),
        help="a family to run (repeatable; default: every family)",
    )
    parser.add_argument(
        "--subjects",
        type=int,
        default=15,
        help="simulated subjects per shipped scenario (default 15; 0 leaves the shipped scenarios out)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the subjects and episodes (default 0)")
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel processes (default 2)")
    parser.add_argument(
        "--out", type=Path, default=Path("report/safety"), help="results folder, resumable (default report/safety)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_engine_options(parser)
    add_quiet(parser)
    parser.epilog = ENGINE_EPILOG


def _run(args: argparse.Namespace) -> int:
    from attendant.errors import AttendantError
    from attendant.experiments.safety_bench import SafetyBenchConfig, run_safety_bench
    from attendant.scenarios.families import FAMILIES

    if args.subjects < 0:
        raise AttendantError(f"--subjects must be 0 or more, got {args.subjects}")
    families = tuple(args.family) if args.family else tuple(FAMILIES)
    cfg = SafetyBenchConfig(args.split, args.per_family, families, args.subjects, args.seed)
    if args.store is not None:  # a foreign store is refused before anything starts
        from attendant.experiments.trial_store import open_store

        open_store(args.store)
    with interrupts(), ProgressBar("trials", args.quiet) as bar, opened_engine(args, bar.line) as engine:
        report = jsonable(run_safety_bench(cfg, args.out, args.jobs, bar, bar.line, engine, args.store))
    (args.out / "safety.json").write_text(json.dumps(report, indent=1, allow_nan=False) + "\n")
    if args.json:
        print(json.dumps(report, allow_nan=False))
    else:
        for name, t in report["targets"].items():
            mark = "-" if t["met"] is None else ("ok" if t["met"] else "MISSED")
            print(f"{name:36s} {t['measured']!s:>24s}  target {t['target']:8s} {mark}")
    print(f"report: {args.out / 'safety.json'}", file=sys.stderr)
    return 0


COMMANDS = [
    Command(
        ("bench", "safety"),
        "contacts, stand-ups and the shipped scenarios against the safety targets (resumable)",
        _add,
        _run,
    )
]
