"""``attendant experiment recognition``: the paper's Table I on simulated people."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from attendant.commands.common import Command, positive_int, seed
from attendant.errors import AttendantError


def _add_arguments(parser: argparse.ArgumentParser) -> None:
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
    cfg = RecognitionExperimentConfig(
        seed=args.seed,
        source=FeatureSource(args.features),
        jobs=args.jobs,
        window=window,
        features=features,
        machine=StateMachineConfig(recognizer=RecognizerConfig(window=window), features=features),
    )

    def progress(message: str) -> None:
        print(message, file=sys.stderr, flush=True)

    try:
        result = run_recognition_experiment(cfg, progress=progress, sweep=args.sweep, save_model=args.save_model)
    except OSError as exc:
        raise AttendantError(f"cannot write the model: {exc}") from None
    text = markdown(result)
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
        help="the paper's recognition experiment (Table I): HCRF sit vs pass-by, baselines, online latency",
        add_arguments=_add_arguments,
        run=_run,
    )
]
