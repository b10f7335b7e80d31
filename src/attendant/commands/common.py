"""What every command module shares: the :class:`Command` record, ``argparse`` types, and the scenario options.

Command modules import this, never :mod:`attendant.cli` (which imports them). The scenario
options (:func:`add_scenario_options`): ``--scenario NAME|FILE``, ``--family NAME[:SPLIT]``
(generated worlds of a family's split, :mod:`attendant.scenarios.families`) and
``--scenario-dir DIR`` (every scenario file of a folder), at most one of them;
:func:`chosen_scenarios` resolves them to files and to the ``source`` a result records
(family, split and seeds). Building the parser imports nothing past the standard library
and :mod:`attendant.errors`; the scenario code is imported when a command resolves them.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attendant.errors import AttendantError


@dataclass(frozen=True)
class Command:
    """One command: where it sits, its help, how it adds its arguments and how it runs.

    ``run`` returns the process exit status.
    """

    path: tuple[str, ...]
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _int_at_least(text: str, minimum: int, kind: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a {kind} integer, got {text}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected a {kind} integer, got {value}")
    return value


def seed(text: str) -> int:
    """An ``argparse`` type for seeds: a non-negative integer (numpy's generators take no other)."""
    return _int_at_least(text, 0, "non-negative")


def positive_int(text: str) -> int:
    """An ``argparse`` type for counts such as ``--jobs``: an integer of at least 1."""
    return _int_at_least(text, 1, "positive")


def emit(result: Mapping[str, Any], as_json: bool) -> None:
    """Print a command's result: one JSON object on stdout, or one ``key: value`` line per entry."""
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")


# ---- the scenario a command runs on: --scenario, --family NAME[:SPLIT] or --scenario-dir DIR

SCENARIO_CHOICE_ERROR = "give at most one of --scenario, --family and --scenario-dir"
"""The one-line error when more than one of the three scenario options is given."""

TEST_SPLIT = "test"
"""The split results are reported on: a tuning command (``tuning=True`` below) refuses it."""


def add_scenario_options(
    parser: argparse.ArgumentParser,
    scenario_help: str,
    family_help: str,
    dir_help: str,
    repeatable: bool = True,
    count_help: str | None = None,
) -> None:
    """Add ``--scenario`` (repeatable unless told), ``--family NAME[:SPLIT]``, ``--scenario-dir DIR`` (and ``--count``).

    All default to None, so that :func:`check_scenario_choice` can tell which were given; a
    command's own default (the shipped scenarios, ``scenario2``) is applied when it resolves
    them. ``--count`` (with ``count_help``): how many scenarios ``--family`` generates.
    """
    parser.add_argument("--scenario", action="append" if repeatable else "store", help=scenario_help)
    parser.add_argument("--family", metavar="NAME[:SPLIT]", help=family_help)
    parser.add_argument("--scenario-dir", type=Path, help=dir_help)
    if count_help is not None:
        parser.add_argument("--count", type=positive_int, help=count_help)


def check_scenario_choice(args: argparse.Namespace) -> None:
    """Refuse more than one of ``--scenario``, ``--family`` and ``--scenario-dir``, and ``--count`` without ``--family``."""
    if sum(getattr(args, name) is not None for name in ("family", "scenario_dir", "scenario")) > 1:
        raise AttendantError(SCENARIO_CHOICE_ERROR)
    if getattr(args, "count", None) is not None and args.family is None:
        raise AttendantError("--count is the number of scenarios of --family: give --family NAME[:SPLIT] too")


def family_split(spec: str, default_split: str = TEST_SPLIT, tuning: bool = False) -> tuple[str, str]:
    """``NAME[:SPLIT]`` as ``(name, split)``, both checked (an unknown one lists the known ones).

    ``tuning``: the command chooses or trains something, so the test split is refused.
    """
    from attendant.scenarios.families import family, split_range

    name, _, split = spec.partition(":")
    split = split or default_split
    family(name)
    split_range(split)
    if tuning and split == TEST_SPLIT:
        raise AttendantError(
            f"--family {spec}: training and tuning never see test seeds; use {name}:train or {name}:validation"
        )
    return name, split


def scenario_paths(names: Sequence[str] | None) -> list[Path]:
    """The files of scenario names or paths (none: the shipped ones); a missing one is a user error."""
    from attendant.world.scenario import resolve_scenario, shipped_scenarios

    if not names:
        return shipped_scenarios()
    paths = [resolve_scenario(n) for n in names]
    for p in paths:
        if not p.exists():
            raise AttendantError(f"{p}: no such scenario file or shipped scenario")
    return paths


def scenario_groups(
    args: argparse.Namespace, count: int, out: Path, default_split: str = TEST_SPLIT, tuning: bool = False
) -> dict[Path, str]:
    """The files of ``--family`` or ``--scenario-dir`` -> ``family:split`` (or the folder's name); {} for neither.

    ``--family NAME[:SPLIT]``: ``count`` scenarios generated into ``out/scenarios`` from the
    split's first seed; ``--scenario-dir DIR``: every ``*.yaml`` of the folder.
    """
    from attendant.experiments.groups import family_groups, folder_groups

    if args.family is not None:
        name, split = family_split(args.family, default_split, tuning)
        return family_groups(f"{name}:{split}", count, out)
    if args.scenario_dir is not None:
        return folder_groups(args.scenario_dir)
    return {}


def scenario_seeds(paths: Iterable[Path]) -> dict[str, list[int]]:
    """``family:split`` -> seeds of the generated files among ``paths`` (as recorded in them), in order."""
    from attendant.scenarios.generate import provenance
    from attendant.world.scenario import load_scenario

    seeds: dict[str, list[int]] = {}
    for path in paths:
        tag = provenance(load_scenario(path).description)
        if tag is not None:
            seeds.setdefault(f"{tag[0]}:{tag[1]}", []).append(tag[2])
    return seeds


def scenario_source(args: argparse.Namespace, paths: Iterable[Path]) -> dict[str, Any]:
    """Where a run's scenarios came from: ``family`` (as given), ``scenario_dir`` and ``seeds`` per ``family:split``."""
    return {
        "family": args.family,
        "scenario_dir": None if args.scenario_dir is None else str(args.scenario_dir),
        "seeds": scenario_seeds(paths),
    }


@dataclass(frozen=True)
class ChosenScenarios:
    """The scenario files a command runs, and its result's ``source``: :func:`scenario_source` and their names."""

    paths: tuple[Path, ...]
    source: dict[str, Any]

    @property
    def names(self) -> tuple[str, ...]:
        """The paths as the evaluation functions take them (a file's path as text)."""
        return tuple(str(p) for p in self.paths)


@contextmanager
def chosen_scenarios(
    args: argparse.Namespace,
    default: Sequence[str] | None,
    default_count: int,
    default_split: str = TEST_SPLIT,
    tuning: bool = False,
) -> Iterator[ChosenScenarios]:
    """The scenarios of :func:`add_scenario_options` while the ``with`` block runs.

    ``--scenario`` (one or a list), else ``--family`` (``--count`` or ``default_count``
    scenarios generated into a temporary folder, removed after), else ``--scenario-dir``, else
    ``default`` (names; None: the shipped scenarios). A tuning command refuses the test split,
    also in a folder's or a file's recorded provenance. Every option is checked before
    anything is generated or run.
    """
    check_scenario_choice(args)
    with tempfile.TemporaryDirectory(prefix="attendant-scenarios-") as tmp:
        if args.family is not None or args.scenario_dir is not None:
            count = args.count if getattr(args, "count", None) is not None else default_count
            paths = list(scenario_groups(args, count, Path(tmp), default_split, tuning))
        else:
            given = args.scenario if args.scenario is None or isinstance(args.scenario, list) else [args.scenario]
            paths = scenario_paths(given if given is not None else default)
        source = scenario_source(args, paths)
        if tuning:
            tested = [
                f"{label} seeds {', '.join(map(str, seeds))}"
                for label, seeds in source["seeds"].items()
                if label.endswith(f":{TEST_SPLIT}")
            ]
            if tested:
                raise AttendantError(
                    f"scenarios of the test split ({'; '.join(tested)}): training and tuning never see test seeds"
                )
        source["scenarios"] = [p.stem for p in paths]
        yield ChosenScenarios(tuple(paths), source)


def jsonable(value: Any) -> Any:
    """``value`` with every float that is not finite made None, through dicts, lists and tuples (JSON has no inf/nan)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


# ---- where the trials run and where they are kept: --workers N, --cluster ADDRESS, --store PATH

ENGINE_EPILOG = (
    "--workers N runs the trials on a local Dask cluster of N worker processes, started and stopped by the "
    "command; --cluster ADDRESS joins a running one (tcp://HOST:8786); both need the `cluster` extra "
    "(docs/cluster.md). --store PATH appends each finished trial as a Parquet row to a results store that "
    "analysts query directly (`attendant results summarise PATH`); the same command run again skips the "
    "trials already there."
)
"""What the engine options do, for a command's epilog."""


def add_engine_options(parser: argparse.ArgumentParser, store: bool = True) -> None:
    """Add ``--workers N``, ``--cluster ADDRESS``, ``--cluster-timeout S`` (and ``--store PATH``).

    Without ``--workers`` and ``--cluster`` a command runs on its process pool (``--jobs``).
    """
    parser.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="run on a local Dask cluster of N worker processes instead of --jobs processes (`cluster` extra)",
    )
    parser.add_argument(
        "--cluster",
        metavar="ADDRESS",
        default=None,
        help="run on the running Dask cluster whose scheduler is at ADDRESS, e.g. tcp://10.0.0.5:8786 "
        "(`cluster` extra)",
    )
    parser.add_argument(
        "--cluster-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="how long joining --cluster may take before it is an error (s, default 10)",
    )
    if store:
        parser.add_argument(
            "--store",
            type=Path,
            default=None,
            metavar="PATH",
            help="append each finished trial to the results store folder PATH (Parquet, one row per trial); "
            "resumable from it",
        )


@contextmanager
def opened_engine(args: argparse.Namespace, note: Callable[[str], None] | None = None) -> Iterator[Any]:
    """The engine of :func:`add_engine_options`' options (and ``--jobs``) while the ``with`` block runs; stopped after.

    Yields an :class:`attendant.experiments.engine.Engine`. An unreachable cluster, or the
    distributed engine not installed, is a user error (one line).
    """
    from attendant.experiments.engine import EngineChoice, open_engine

    if args.cluster_timeout <= 0:
        raise AttendantError(f"--cluster-timeout must be positive, got {args.cluster_timeout}")
    choice = EngineChoice(
        jobs=getattr(args, "jobs", None) or 1,
        workers=args.workers,
        cluster=args.cluster,
        connect_timeout_s=args.cluster_timeout,
    )
    engine = open_engine(choice, note)
    try:
        yield engine
    finally:
        engine.close()
