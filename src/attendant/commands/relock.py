"""``attendant bench relock``: re-locking on the target after another person hid them for 2-5 s."""

from __future__ import annotations

import argparse
import sys

from attendant.commands.common import Command, emit, positive_int, seed
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts
from attendant.errors import AttendantError

SPLIT_NAMES = ("train", "validation", "test")
"""The splits ``--split`` takes (``attendant.scenarios.families.SPLITS``)."""


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--split",
        choices=SPLIT_NAMES,
        default="validation",
        help="seed range of the cases (default validation; tune on train and validation, report test once)",
    )
    parser.add_argument("--cases", type=positive_int, default=200, help="cases drawn, one per seed (default 200)")
    parser.add_argument("--seed", type=seed, default=None, help="first seed, within the split (default its first)")
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel processes (default 2)")
    parser.add_argument(
        "--within-s",
        type=float,
        default=None,
        help="a re-lock counts when on the target this soon after the occlusion ended (s, default 2.0)",
    )
    parser.add_argument("--cases-out", default=None, help="also write every case's figures to this JSON file")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object on stdout")
    add_quiet(parser)


def _run_bench(args: argparse.Namespace) -> int:
    import json
    from dataclasses import asdict
    from pathlib import Path

    from attendant.evaluation.tracking.relock import RelockConfig, case_seeds, run_relock_bench

    try:
        seeds = case_seeds(args.split, args.cases, args.seed)
        config = RelockConfig() if args.within_s is None else RelockConfig(within_s=args.within_s)
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    if not args.quiet:
        print(
            f"attendant: {len(seeds)} re-lock cases, {args.split} seeds {seeds.start}-{seeds.stop - 1}, "
            f"the whole stack closed-loop, {args.jobs} process(es)",
            file=sys.stderr,
        )
    with interrupts(), ProgressBar("cases", args.quiet) as bar:
        figures, results = run_relock_bench(seeds, config, bar, jobs=args.jobs)
    figures = {"split": args.split, "seeds": [seeds.start, seeds.stop - 1], **figures}
    if args.cases_out is not None:
        path = Path(args.cases_out)
        try:
            path.write_text(json.dumps([asdict(r) for r in results], indent=1) + "\n")
        except OSError as exc:
            raise AttendantError(f"{path}: cannot write: {exc}") from None
    emit(figures, args.json)
    return 0


COMMANDS = [
    Command(
        path=("bench", "relock"),
        help="re-lock after another person hides the target for 2-5 s: the whole stack on simulated "
        "occlusions (rate, wrong-target locks, time to re-lock, stop after the loss)",
        add_arguments=_add_bench,
        run=_run_bench,
    ),
]
