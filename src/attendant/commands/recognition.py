"""``attendant experiment recognition``: the paper's Table I on simulated people, or the hard benchmark (``--benchmark hard``)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.commands.common import Command, positive_int, seed
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.recognition.features import FeatureConfig
    from attendant.recognition.online import WindowConfig


def _add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--benchmark",
        choices=("table1", "hard"),
        default="table1",
        help="table1: the paper's sit / pass-by windows in random scenes (default); hard: events in the generated "
        "families, baselines, held-out family (docs/recognition.md)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the episodes, windows and learners (default 0)")
    parser.add_argument(
        "--features",
        choices=("pipeline", "truth"),
        default="pipeline",
        help="features from the perception + tracking pipeline (default) or from the ground truth",
    )
    parser.add_argument(
        "--orientation",
        choices=("facing", "bearing"),
        default="facing",
        help="angle to the seat: body yaw vs the seat's facing (default), or heading vs the bearing to the seat",
    )
    parser.add_argument("--period", type=float, default=0.2, help="time between window frames, s (default 0.2 = 5 Hz)")
    parser.add_argument("--jobs", type=positive_int, default=1, help="processes simulating episodes (default 1)")
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="also cross-validate window rates (10, 5, 2.5 Hz) and both orientation angles on the training episodes",
    )
    parser.add_argument("--save-model", type=Path, default=None, help="write the trained HCRF to this JSON file")
    for split, default in (("train", 24), ("validation", 10), ("test", 12), ("heldout", 20)):
        parser.add_argument(
            f"--{split}-count",
            type=positive_int,
            default=default,
            help=f"hard benchmark: scenarios per family in the {split} split (default {default})",
        )
    parser.add_argument(
        "--family",
        action="append",
        metavar="NAME",
        help="hard benchmark: a family to train, tune and test on (repeatable; default: every family but the held-out)",
    )
    parser.add_argument(
        "--heldout",
        action="append",
        metavar="NAME",
        help="hard benchmark: a family kept out of training and tuning, tested once (repeatable; default open_room)",
    )
    parser.add_argument("--no-pyhcrf", action="store_true", help="hard benchmark: leave out the (slow) pyhcrf peer")
    parser.add_argument(
        "--no-test",
        action="store_true",
        help="hard benchmark: score the validation split in the test's place and read neither the test split nor "
        "the held-out family (iterations while designing)",
    )
    parser.add_argument(
        "--save-trees", type=Path, default=None, help="hard benchmark: write the boosted-trees baseline to this .npz"
    )
    parser.add_argument("--markdown", type=Path, default=None, help="also write the tables as Markdown to this file")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout (progress on stderr)")


def _run(args: argparse.Namespace) -> int:
    from attendant.evaluation.recognition.records import FeatureSource
    from attendant.experiments.recognition import run_recognition_experiment
    from attendant.experiments.recognition_config import RecognitionExperimentConfig
    from attendant.experiments.recognition_report import markdown
    from attendant.recognition.features import FeatureConfig, OrientationKind
    from attendant.recognition.online import RecognizerConfig, WindowConfig
    from attendant.recognition.state_machine import StateMachineConfig

    if not 0.025 <= args.period <= 2.0:
        raise AttendantError(f"--period must be in [0.025, 2.0] s, got {args.period}")
    window = WindowConfig(period_s=args.period)
    features = FeatureConfig(orientation=OrientationKind(args.orientation))
    if args.benchmark == "hard":
        return _run_hard(args, window, features)
    if args.family or args.heldout:
        raise AttendantError("--family and --heldout choose the families of --benchmark hard")
    cfg = RecognitionExperimentConfig(
        seed=args.seed,
        source=FeatureSource(args.features),
        jobs=args.jobs,
        window=window,
        features=features,
        machine=StateMachineConfig(recognizer=RecognizerConfig(window=window), features=features),
    )

    try:
        result = run_recognition_experiment(cfg, progress=_progress, sweep=args.sweep, save_model=args.save_model)
    except OSError as exc:
        raise AttendantError(f"cannot write the model: {exc}") from None
    return _emit(result, markdown(result), args)


def _run_hard(args: argparse.Namespace, window: WindowConfig, features: FeatureConfig) -> int:
    from attendant.experiments.recognition_hard import run_hard_benchmark
    from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
    from attendant.experiments.recognition_hard_report import hard_markdown

    if args.features != "pipeline" or args.sweep:
        raise AttendantError("--benchmark hard runs on pipeline features and has no --sweep")
    families, heldout = _hard_families(args)
    cfg = HardBenchmarkConfig(
        families=families,
        heldout=heldout,
        train_count=args.train_count,
        validation_count=args.validation_count,
        test_count=args.test_count,
        heldout_count=args.heldout_count,
        seed=args.seed,
        jobs=args.jobs,
        window=window,
        features=features,
        pyhcrf=not args.no_pyhcrf,
        read_test=not args.no_test,
    )
    try:
        result = run_hard_benchmark(cfg, progress=_progress, save_model=args.save_model, save_trees=args.save_trees)
    except OSError as exc:
        raise AttendantError(f"cannot write the model: {exc}") from None
    return _emit(result, hard_markdown(result), args)


def _hard_families(args: argparse.Namespace) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The families of ``--family`` and ``--heldout`` (their defaults when not given), checked."""
    from attendant.experiments.recognition_hard_config import HELDOUT_FAMILIES, TRAIN_FAMILIES
    from attendant.scenarios.families import family

    chosen: list[tuple[str, ...]] = []
    for option, given, default in (
        ("--family", args.family, TRAIN_FAMILIES),
        ("--heldout", args.heldout, HELDOUT_FAMILIES),
    ):
        names = tuple(dict.fromkeys(given)) if given else default
        for name in names:
            if ":" in name:
                raise AttendantError(
                    f"{option} {name}: the benchmark reads every split of a family itself (train and validation to "
                    "train and tune, test once); give the family's name alone"
                )
            family(name)
        chosen.append(names)
    families, heldout = chosen
    both = sorted(set(families) & set(heldout))
    if both:
        raise AttendantError(f"a family cannot be both trained on and held out: {', '.join(both)}")
    return families, heldout


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _emit(result: dict[str, Any], text: str, args: argparse.Namespace) -> int:
    if args.markdown is not None:
        try:
            args.markdown.write_text(text)
        except OSError as exc:
            raise AttendantError(f"cannot write {args.markdown}: {exc}") from None
    if args.json:
        print(json.dumps(result))
    else:
        print(text, end="")
    return 0


COMMANDS = [
    Command(
        path=("experiment", "recognition"),
        help="the paper's recognition experiment (Table I): HCRF sit vs pass-by, baselines, online latency; "
        "--benchmark hard: events in generated worlds",
        add_arguments=_add_arguments,
        run=_run,
    )
]
