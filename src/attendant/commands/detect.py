"""Perception commands: ``detect``, ``eval detection``, ``eval orientation``, ``train detector``, ``bench perception``."""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.commands.common import (
    ChosenScenarios,
    Command,
    add_engine_options,
    add_scenario_options,
    chosen_scenarios,
    opened_engine,
    seed,
)
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.evaluation.perception.sim_data import SimDataConfig
    from attendant.evaluation.perception.training import BagPart, ClassifierChoice
    from attendant.perception.detector import LegDetector

DEFAULT_SIM_SCANS = 1500
"""Simulated shin scans added to the real recordings by ``train detector`` and ``eval detection-lobo``
(chosen by leave-one-bag-out and the simulated tracking: see ``docs/perception.md``)."""
DEFAULT_TREES = 150
DEFAULT_TREE_DEPTH: int | None = 5
DEFAULT_TREE_LEAVES: int | None = None
"""These three: the boosted trees' size for ``train detector`` and ``eval detection-lobo`` (number,
maximum depth, maximum leaves; ``None``: no limit), chosen by leave-one-bag-out on positive_1-3;
``evaluation.perception.training.TreeShape``'s defaults, kept here so that building the parser imports no
training code (a test keeps them equal)."""


DEFAULT_MODEL_OUT = "leg_model.npz"
"""Where ``train detector`` writes its model by default: this file in the current folder."""

FAMILY_COUNT = 4
"""Scenarios of ``--family`` the simulated scans of ``train detector`` and ``eval detection-lobo`` are drawn from
(unless ``--count`` says; as many as the shipped ones)."""
TRAINING_SPLIT = "train"
"""The split of ``--family`` when none is given: training and tuning use train or validation seeds, never test."""


def _detector(model: Path | None, threshold: float | None) -> LegDetector:
    from attendant.evaluation.perception.detectors import leg_detector

    if threshold is not None and not 0.0 <= threshold <= 1.0:
        raise AttendantError(f"--threshold must be in [0, 1], got {threshold}")
    return leg_detector(model, threshold)


def _add_detect(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="ROS 1 or ROS 2 bag (or .bag.zip)")
    parser.add_argument("--scan-topic", required=True, help="sensor_msgs/LaserScan topic")
    parser.add_argument("--level", choices=("legs", "people"), default="legs", help="legs (default) or people")
    parser.add_argument("--out", type=Path, help="CSV file to write (default: stdout)")
    parser.add_argument("--model", type=Path, help="leg classifier .npz (default: the shipped one)")
    parser.add_argument("--threshold", type=float, help="leg probability threshold (default: the model's)")


def _run_detect(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.detectors import scan_detector
    from attendant.io.bags import read_scan_stamps_ns
    from attendant.io.detections_csv import CSV_HEADER, detection_row

    detect = scan_detector(_detector(args.model, args.threshold), args.level)
    stream = read_scan_stamps_ns(args.bag, args.scan_topic)
    first = next(stream, None)  # a missing topic or a bad file fails here, before any output
    out = open(args.out, "w", encoding="utf-8") if args.out else sys.stdout  # noqa: SIM115
    rows = 0
    scans = 0
    try:
        out.write(CSV_HEADER + "\n")
        if first is not None:
            for stamp_ns, scan in itertools.chain([first], stream):
                found = detect(scan)
                for d in found:
                    out.write(detection_row(stamp_ns, d))
                rows += len(found)
                scans += 1
        out.flush()
    except BrokenPipeError:
        # The reader of stdout went away (e.g. `| head`): stop quietly, and keep the
        # interpreter's final flush of stdout from failing again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        if args.out:
            out.close()
    print(f"{scans} scans, {rows} {args.level} detections", file=sys.stderr)
    return 0


def _add_eval(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--positive", nargs="+", default=[], metavar="BAG", help="labelled bags (BAG or BAG@START:END fractions)"
    )
    parser.add_argument(
        "--negative", nargs="+", default=[], metavar="BAG", help="bags without people (BAG or BAG@START:END)"
    )
    parser.add_argument("--model", type=Path, help="leg classifier .npz (default: the shipped one)")
    parser.add_argument("--threshold", type=float, help="leg probability threshold (default: the model's)")
    parser.add_argument(
        "--unlabelled-as-negative",
        action="store_true",
        help="count unlabelled clusters of the positive bags as non-legs (default: leave them out)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _parts(texts: list[str]) -> list[BagPart]:
    from attendant.evaluation.perception.training import parse_bag_part

    try:
        return [parse_bag_part(t) for t in texts]
    except ValueError as exc:
        raise AttendantError(str(exc)) from None


def _run_eval(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.labelled_scores import score_labelled_bags
    from attendant.io.leg_bags import LEG_BAGS

    if not args.positive and not args.negative:
        raise AttendantError("give --positive and/or --negative bags")
    det = _detector(args.model, args.threshold)
    positive, negative = _parts(args.positive), _parts(args.negative)
    _emit(score_labelled_bags(det, positive, negative, args.unlabelled_as_negative, LEG_BAGS), args.json)
    return 0


def _emit(result: dict[str, Any], as_json: bool) -> None:
    if as_json:  # an undefined figure (NaN) is null: JSON has no NaN
        print(json.dumps({k: None if isinstance(v, float) and math.isnan(v) else v for k, v in result.items()}))
    else:
        for k, v in result.items():
            print(f"{k}: {v:.4f}" if isinstance(v, float) else f"{k}: {v}")


def _add_eval_csv(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("csv", type=Path, help="detections as `attendant detect` writes them: stamp_ns,x_m,y_m,score")
    parser.add_argument("--bag", type=Path, required=True, help="the bag with the scans and their labels")
    parser.add_argument("--scan-topic", required=True, help="sensor_msgs/LaserScan topic the CSV was made from")
    parser.add_argument(
        "--label-topic", default="/leg_cluster_positions", help="geometry_msgs/PoseArray labels (default %(default)s)"
    )
    parser.add_argument("--radius", type=float, default=0.15, help="match radius in m (default %(default)s)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_eval_csv(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.labelled_scores import score_detections_at_labels
    from attendant.io.bags import read_labelled_scans
    from attendant.io.detections_csv import read_detections_csv

    if not (math.isfinite(args.radius) and args.radius > 0):
        raise AttendantError(f"--radius must be a positive number of metres, got {args.radius}")
    detections = read_detections_csv(args.csv)
    scans = read_labelled_scans(args.bag, args.scan_topic, args.label_topic)
    match = score_detections_at_labels(detections, scans, args.radius)
    if not match.labelled_scans:
        raise AttendantError(f"{args.bag}: no scan on {args.scan_topic} has labels on {args.label_topic}")
    if detections and not match.matched_stamps:
        raise AttendantError(
            f"{args.csv}: no stamp_ns matches a labelled scan of {args.bag} on {args.scan_topic} "
            "(is it the CSV of this bag and topic?)"
        )
    _emit(match.as_dict(), args.json)
    return 0


def _add_train(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        type=Path,
        default=Path(DEFAULT_MODEL_OUT),
        help=f"model file to write (default ./{DEFAULT_MODEL_OUT}; never inside the installed package)",
    )
    parser.add_argument(
        "--positive",
        nargs="+",
        metavar="BAG",
        help="labelled bags (default: leg_tracker positive_1-3 in the shared data folder)",
    )
    parser.add_argument(
        "--negative", nargs="+", metavar="BAG", help="bags without people (default: negative_2.bag@0:0.7)"
    )
    parser.add_argument("--real", choices=("yes", "no"), default="yes", help="use the real recordings (default yes)")
    parser.add_argument(
        "--ignore-unlabelled",
        action="store_true",
        help="leave the unlabelled clusters of the positive bags out (default: they are non-legs)",
    )
    _add_model_options(parser)
    add_engine_options(parser, store=False)
    parser.epilog = (
        "--workers N or --cluster ADDRESS simulate the --sim-scans episodes on a Dask cluster (`cluster` extra, "
        "docs/cluster.md): the same scans, so the same model."
    )


def _add_model_options(parser: argparse.ArgumentParser) -> None:
    """The options ``train detector`` and ``eval detection-lobo`` share: what is trained, and how."""
    parser.add_argument(
        "--sim-scans",
        type=int,
        default=DEFAULT_SIM_SCANS,
        help=f"simulated shin scans to add (default {DEFAULT_SIM_SCANS}; 0: none)",
    )
    parser.add_argument("--classifier", choices=("boosted_trees", "rbf_svm"), default="boosted_trees")
    parser.add_argument(
        "--features",
        help="comma-separated feature names (default: the shipped model's, all but the range-dependent ones)",
    )
    parser.add_argument("--negative-ratio", type=float, default=10.0, help="max non-legs per leg (default 10)")
    parser.add_argument("--trees", type=int, default=DEFAULT_TREES, help=f"boosted trees (default {DEFAULT_TREES})")
    parser.add_argument(
        "--tree-depth",
        type=_optional_int,
        default=DEFAULT_TREE_DEPTH,
        help=f"maximum depth of a tree, 'none' for no limit (default {_or_none(DEFAULT_TREE_DEPTH)})",
    )
    parser.add_argument(
        "--tree-leaves",
        type=_optional_int,
        default=DEFAULT_TREE_LEAVES,
        help=f"maximum leaves of a tree, grown best-first, 'none' for no limit (default {_or_none(DEFAULT_TREE_LEAVES)})",
    )
    add_scenario_options(
        parser,
        "scenario name or file the simulated scans come from (repeatable; default: the four shipped)",
        "the simulated scans come from generated worlds of a family: --count of them from the split's first seed "
        "(split train or validation, default train; never test)",
        "the simulated scans come from every scenario file of a folder (none of the test split)",
        count_help=f"scenarios of --family (default {FAMILY_COUNT}; episodes take them in turn until --sim-scans are made)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the simulated scans and the learner (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_quiet(parser)


def _optional_int(text: str) -> int | None:
    """An integer option value, or ``none``."""
    if text.strip().lower() == "none":
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer or 'none', got {text!r}") from None


def _or_none(value: int | None) -> str:
    return "none" if value is None else str(value)


def _sim_scenarios(args: argparse.Namespace) -> AbstractContextManager[ChosenScenarios]:
    """The scenarios of the simulated scans (a context manager: ``--family`` is generated into a temporary folder).

    The test split is refused (also a folder's or a file's recorded one), and so is a scenario
    option with ``--sim-scans 0``, before anything is read or trained.
    """
    chosen = args.scenario is not None or args.family is not None or args.scenario_dir is not None
    if args.sim_scans == 0 and chosen:
        raise AttendantError("--scenario, --family and --scenario-dir choose the simulated scans: give --sim-scans > 0")
    return chosen_scenarios(args, None, FAMILY_COUNT, default_split=TRAINING_SPLIT, tuning=True)


def _model_choice(args: argparse.Namespace, scenarios: ChosenScenarios) -> tuple[ClassifierChoice, SimDataConfig]:
    """The classifier choice and the simulated data of the model options (see :func:`_add_model_options`)."""
    from attendant.evaluation.perception.sim_data import SimDataConfig
    from attendant.evaluation.perception.training import DEFAULT_FEATURES, ClassifierChoice, TreeShape

    if args.sim_scans < 0:
        raise AttendantError(f"--sim-scans must be >= 0, got {args.sim_scans}")
    features = tuple(args.features.split(",")) if args.features else DEFAULT_FEATURES
    try:
        shape = TreeShape(args.trees, args.tree_depth, args.tree_leaves)
    except ValueError as exc:
        raise AttendantError(f"tree options: {exc}") from None
    given = args.scenario is not None or args.family is not None or args.scenario_dir is not None
    sim = SimDataConfig(scans=args.sim_scans, seed=args.seed, scenarios=scenarios.names if given else ())
    return ClassifierChoice(args.classifier, features, shape), sim


def _run_train(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.training import TrainingConfig, fit_training_data
    from attendant.evaluation.perception.training_runs import (
        fit_message,
        gather_training_data_steps,
        model_metadata,
        training_bags,
        training_summary,
    )
    from attendant.io.leg_bags import LEG_BAGS
    from attendant.perception.classifier import save_classifier
    from attendant.perception.features import FEATURE_NAMES

    out = _model_out(args.out)
    positive, negative = training_bags(args.real == "yes", args.positive, args.negative)
    with _sim_scenarios(args) as scenarios:
        try:
            choice, sim = _model_choice(args, scenarios)
            config = TrainingConfig(
                positive=tuple(_parts(positive)),
                negative=tuple(_parts(negative)),
                sim=sim,
                choice=choice,
                unlabelled_as_negative=not args.ignore_unlabelled,
                negative_ratio=args.negative_ratio,
                seed=args.seed,
            )
            with interrupts():
                with ProgressBar("reading data", args.quiet, estimate=False) as bar:
                    bar.line(f"reading {len(positive) + len(negative)} bags and simulating {sim.scans} scans ...")
                    if args.workers is not None or args.cluster is not None:
                        data = _gather_on_engine(args, config, bar)
                    else:
                        data = gather_training_data_steps(config, LEG_BAGS, bar)
                with ProgressBar("trees", args.quiet) as bar:
                    bar.line(fit_message(config, data))
                    result = fit_training_data(data, config, bar)
        except ValueError as exc:
            raise AttendantError(str(exc)) from None
    source = scenarios.source if sim.scans > 0 else None
    try:
        metadata = model_metadata(config, result, positive, negative, source)
        save_classifier(out, result.classifier, FEATURE_NAMES, metadata)
    except OSError as exc:
        raise AttendantError(f"{out}: cannot write the model: {exc}") from None
    print(f"wrote the model to {out.resolve()} (use it with --model {out})", file=sys.stderr)
    _emit(training_summary(out, result, source), args.json)
    return 0


def _gather_on_engine(args: argparse.Namespace, config: Any, bar: ProgressBar) -> Any:
    """The training data with the simulated episodes run on the engine of ``--workers`` / ``--cluster``."""
    from functools import partial

    from attendant.evaluation.perception.training_runs import gather_training_data_steps
    from attendant.experiments.detector_data import simulated_clusters_on
    from attendant.io.leg_bags import LEG_BAGS

    with opened_engine(args, bar.line) as engine:
        return gather_training_data_steps(config, LEG_BAGS, bar, partial(simulated_clusters_on, engine=engine))


def _model_out(path: Path) -> Path:
    """Where ``train detector`` writes its model: ``path``, refused inside the installed package (checked first)."""
    import attendant

    package = Path(attendant.__file__).resolve().parent
    target = path.resolve()
    if target == package or package in target.parents:
        raise AttendantError(
            f"{path}: lies inside the installed package ({package}); the shipped model is never replaced, "
            "write the model elsewhere (default ./" + DEFAULT_MODEL_OUT + ")"
        )
    if not target.parent.is_dir():
        raise AttendantError(f"{path}: the folder {target.parent} does not exist")
    return path


def _add_lobo(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--positive", nargs="+", metavar="BAG", help="labelled bags (default: leg_tracker positive_1-4)"
    )
    parser.add_argument("--negative", metavar="BAG", help="bag without people (default: leg_tracker negative_2)")
    parser.add_argument(
        "--train-fraction", type=float, default=0.7, help="first part of the negative bag to train on (default 0.7)"
    )
    _add_model_options(parser)


def _run_lobo(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.training import TrainingConfig
    from attendant.evaluation.perception.training_runs import leave_one_bag_out_steps, lobo_bags, lobo_figures
    from attendant.io.leg_bags import LEG_BAGS

    positive, negative = lobo_bags(args.positive, args.negative)
    with _sim_scenarios(args) as scenarios:
        try:
            choice, sim = _model_choice(args, scenarios)
            config = TrainingConfig(
                sim=sim,
                choice=choice,
                negative_ratio=args.negative_ratio,
                seed=args.seed,
            )
            pos_parts, neg_part = _parts(positive), _parts([negative])[0]
            with interrupts(), ProgressBar("folds", args.quiet) as bar:
                bar.line(f"leave-one-bag-out over {len(positive)} bags ...")
                folds = leave_one_bag_out_steps(
                    pos_parts, neg_part, args.train_fraction, config, LEG_BAGS, bar, bar.line
                )
        except ValueError as exc:
            raise AttendantError(str(exc)) from None
    result: dict[str, Any] = lobo_figures(folds)
    if sim.scans > 0:
        result["source"] = scenarios.source
    if args.json:
        print(json.dumps(result))
    else:
        for f in result["folds"]:
            print(f"{f['held_out']}: precision {f['precision']:.3f} recall {f['recall']:.3f} f1 {f['f1']:.3f}")
        print(f"f1_mean: {result['f1_mean']:.4f}  f1_pooled: {result['f1_pooled']:.4f}")
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--repeats", type=int, default=500, help="timed runs (default 500)")
    parser.add_argument("--model", type=Path, help="leg classifier .npz (default: the shipped one)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_bench(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.simulated import perception_bench

    if args.repeats < 1:
        raise AttendantError(f"--repeats must be >= 1, got {args.repeats}")
    _emit(perception_bench(_detector(args.model, None), args.repeats), args.json)
    return 0


def _add_orientation(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--frames", type=int, default=400, help="simulated rig frames (default 400)")
    parser.add_argument("--seed", type=seed, default=3, help="episode seed (default 3; training uses 0)")
    parser.add_argument("--model", type=Path, help="leg classifier .npz (default: the shipped one)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_orientation(args: argparse.Namespace) -> int:
    from attendant.evaluation.perception.simulated import orientation_scores

    if args.frames < 1:
        raise AttendantError(f"--frames must be >= 1, got {args.frames}")
    _emit(orientation_scores(_detector(args.model, None), args.frames, args.seed).as_dict(), args.json)
    return 0


COMMANDS = [
    Command(
        path=("detect",),
        help="detect legs or people in a bag's laser scans; CSV rows stamp_ns,x_m,y_m,score",
        add_arguments=_add_detect,
        run=_run_detect,
    ),
    Command(
        path=("eval", "detection"),
        help="cluster-level precision, recall and F1 of the leg classifier on labelled bags",
        add_arguments=_add_eval,
        run=_run_eval,
    ),
    Command(
        path=("eval", "detections-csv"),
        help="precision, recall and F1 of a `detect` CSV against a bag's labelled leg positions (within --radius)",
        add_arguments=_add_eval_csv,
        run=_run_eval_csv,
    ),
    Command(
        path=("eval", "detection-lobo"),
        help="leave-one-bag-out F1 of the leg classifier over the labelled bags (trains one model per fold)",
        add_arguments=_add_lobo,
        run=_run_lobo,
    ),
    Command(
        path=("train", "detector"),
        help="train the leg classifier from the real recordings and simulated scans",
        add_arguments=_add_train,
        run=_run_train,
    ),
    Command(
        path=("bench", "perception"),
        help="time segmentation + features + classification of one 1081-beam scan",
        add_arguments=_add_bench,
        run=_run_bench,
    ),
    Command(
        path=("eval", "orientation"),
        help="body-yaw error (modulo pi) of the people detector on simulated walking people",
        add_arguments=_add_orientation,
        run=_run_orientation,
    ),
]
