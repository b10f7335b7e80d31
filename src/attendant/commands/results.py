"""``attendant results summarise STORE``: the tables and paired tests of every run in a results store."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from attendant.commands.common import Command


def _add(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("store", type=Path, metavar="STORE", help="a results store folder (--store of a run)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.epilog = (
        "Per run (an experiment, each point of a sweep): trials kept and planned, outcomes, and Table II per "
        "scenario or family:split with the paired t-tests, computed from the trials in the store as the run "
        "computes them. The store is Parquet: any reader (DuckDB, pandas, pyarrow) queries STORE/trials/*.parquet."
    )


def _run(args: argparse.Namespace) -> int:
    from attendant.experiments.store_summary import summarise_store, text_lines

    report = summarise_store(args.store)
    print(json.dumps(report, allow_nan=False) if args.json else "\n".join(text_lines(report)))
    return 0


COMMANDS = [
    Command(
        ("results", "summarise"),
        "the tables and paired tests of every run in a results store (Parquet, one row per trial)",
        _add,
        _run,
    )
]
