"""``attendant scenarios list / generate / show / bench``: the generated scenario families."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

from attendant.commands.common import Command, positive_int, seed

SPLIT_NAMES = ("train", "validation", "test")
"""The splits ``--split`` takes (``attendant.scenarios.families.SPLITS``)."""


def _add_list(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _run_list(args: argparse.Namespace) -> int:
    from attendant.scenarios.families import FAMILIES, SPLITS

    if args.json:
        print(
            json.dumps(
                {
                    "families": {f.name: f.description for f in FAMILIES.values()},
                    "splits": {k: [r.first, r.last] for k, r in SPLITS.items()},
                }
            )
        )
        return 0
    width = max(len(n) for n in FAMILIES)
    for f in FAMILIES.values():
        print(f"{f.name:{width}s}  {f.description}")
    print("splits (every family): " + ", ".join(f"{k} {r}" for k, r in SPLITS.items()))
    return 0


def _add_generate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("family", metavar="FAMILY", help="family name (`attendant scenarios list`)")
    parser.add_argument("--count", type=positive_int, default=1, help="scenarios to write (default 1)")
    parser.add_argument("--split", choices=SPLIT_NAMES, default="train", help="seed range (default train)")
    parser.add_argument("--seed", type=seed, default=None, help="first seed, within the split (default its first)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (must be new or empty)")
    parser.add_argument("--force", action="store_true", help="write into an existing non-empty folder")


@contextlib.contextmanager
def _one_line_warnings() -> Iterator[None]:
    """Print the generator's warnings (real walking paths not available) as one ``attendant: warning:`` line each."""
    from attendant.scenarios.replay import ReplayUnavailable

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ReplayUnavailable)
        try:
            yield
        finally:
            for w in caught:
                if issubclass(w.category, ReplayUnavailable):
                    print(f"attendant: warning: {w.message}", file=sys.stderr)
                else:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def _run_generate(args: argparse.Namespace) -> int:
    from attendant.scenarios.families import family, seeds
    from attendant.scenarios.generate import check_out_folder, generate, write_scenario

    family(args.family)
    seed_range = seeds(args.split, args.seed, args.count)
    check_out_folder(args.out, args.force)
    slots = replayed = 0
    with _one_line_warnings():
        for s in seed_range:
            gen = generate(args.family, args.split, s)
            slots += gen.draft.replay_slots
            replayed += len(gen.draft.replayed)
            write_scenario(gen, args.out)
    real = f"; {replayed} of {slots} walker(s) drawn to walk a real ETH/UCY path do" if slots else ""
    print(
        f"wrote {len(seed_range)} {args.family} scenario(s), {args.split} seeds "
        f"{seed_range.start}-{seed_range.stop - 1}, to {args.out}{real}",
        file=sys.stderr,
    )
    return 0


def _add_show(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", metavar="FILE", help="scenario YAML file (or a shipped name)")
    parser.add_argument("--out", type=Path, required=True, help="PNG file to write")


def _run_show(args: argparse.Namespace) -> int:
    from attendant.viz.scenario_sheet import plot_scenario
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario(args.scenario))
    print(plot_scenario(scenario, args.out))
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--count", type=positive_int, default=1000, help="scenarios per family (default 1000)")
    parser.add_argument("--no-write", action="store_true", help="time the generation only, not the files")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _run_bench(args: argparse.Namespace) -> int:
    from attendant.scenarios.bench import run_generation_benchmark

    if args.count > 10000:
        from attendant.errors import AttendantError

        raise AttendantError(f"--count must be at most 10000 (the train split), got {args.count}")
    with _one_line_warnings():
        result = run_generation_benchmark(args.count, write=not args.no_write)
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))
    return 0


COMMANDS = [
    Command(
        ("scenarios", "list"), "list the scenario families, one line each, and the splits' seeds", _add_list, _run_list
    ),
    Command(
        ("scenarios", "generate"),
        "write scenario files (and their maps) of a family for seeds of a split",
        _add_generate,
        _run_generate,
    ),
    Command(("scenarios", "show"), "draw a scenario: map, seats and facing, scripted paths", _add_show, _run_show),
    Command(("scenarios", "bench"), "time generating 1000 scenarios of each family", _add_bench, _run_bench),
]
