"""Commands of the attending behaviours: ``waiting-position``, ``follow-demo``, ``bench behaviour``."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.commands.common import Command, emit
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.world.scenario import Scenario


def _add_waiting(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenario",
        nargs="+",
        help="scenario YAML (or a shipped name such as scenario2) whose target ends seated; several give "
        "an overview figure",
    )
    parser.add_argument(
        "--plot",
        type=Path,
        help="write a PNG: the score maps (paper's Fig. 6) for one scenario, an overview (Fig. 9) for several",
    )
    parser.add_argument(
        "--config",
        type=Path,
        help="the attendant's configuration YAML whose 'waiting' section the search uses (default: the attendant's "
        "defaults, as in the loop)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _load(name: str) -> Scenario:
    from attendant.world.scenario import load_scenario, resolve_scenario

    return load_scenario(resolve_scenario(name))


def _plot_path(path: Path | None) -> None:
    """Reject an unusable ``--plot`` path before any work is done (a user error, exit 2)."""
    if path is None:
        return
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise AttendantError(f"--plot {path}: the file name must end in .png, .pdf or .svg")
    if not path.parent.is_dir():
        raise AttendantError(f"--plot {path}: folder {path.parent} does not exist")


def _note(message: str) -> None:
    print(f"attendant: {message}", file=sys.stderr)


def _run_waiting(args: argparse.Namespace) -> int:
    from attendant.evaluation.behaviour.waiting import solve_waiting_position
    from attendant.system.config import AttendantConfig, load_config

    _plot_path(args.plot)
    config = AttendantConfig() if args.config is None else load_config(args.config)
    source = "the attendant's defaults (AttendantConfig)" if args.config is None else str(args.config)
    solved = [solve_waiting_position(_load(name), _note, config, source) for name in args.scenario]
    outs = [item.figures for item in solved]
    out: dict[str, Any] = outs[0] if len(outs) == 1 else {"scenarios": outs}
    if args.plot is not None:
        from attendant.viz.score_maps import WaitingScene, plot_score_maps, plot_waiting_overview

        scenes = [
            WaitingScene(
                s.scenario.name,
                s.scenario.grid,
                tuple(s.scenario.seats),
                s.target,
                s.others,
                s.scenario.robot_start,
                s.result,
            )
            for s in solved
        ]
        if len(scenes) == 1:
            one = scenes[0]
            plot_score_maps(
                args.plot,
                one.result,
                one.grid,
                one.seats,
                one.target,
                one.others,
                one.robot,
                title=f"{one.name}: waiting position",
            )
        else:
            plot_waiting_overview(args.plot, scenes)
        out["plot"] = str(args.plot)
    if len(outs) > 1 and not args.json:
        for o in outs:
            emit(o, False)
            print()
        if args.plot is not None:
            print(f"plot: {args.plot}")
        return 0
    emit(out, args.json)
    return 0


def _add_follow(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML (or a shipped name) whose target walks first")
    parser.add_argument("--plot", type=Path, help="write the follow destinations (paper's Fig. 5 style) to this PNG")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--dwell-s", type=float, default=3.0, help="seconds the target stands still at the end")


def _run_follow(args: argparse.Namespace) -> int:
    from attendant.evaluation.behaviour.follow import follow_demo

    _plot_path(args.plot)
    if not (math.isfinite(args.dwell_s) and args.dwell_s >= 0):
        raise AttendantError(f"--dwell-s must be a finite number >= 0, got {args.dwell_s}")
    scenario = _load(args.scenario)
    demo = follow_demo(scenario, args.dwell_s)
    out = dict(demo.figures)
    if args.plot is not None:
        from attendant.viz.score_maps import plot_follow

        plot_follow(
            args.plot,
            demo.trace,
            demo.config,
            demo.snapshot,
            scenario.grid,
            scenario.seats,
            title=f"{scenario.name}: following",
        )
        out["plot"] = str(args.plot)
    emit(out, args.json)
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--repeats", type=int, default=200, help="solves per case (default 200)")


def _run_bench(args: argparse.Namespace) -> int:
    from attendant.evaluation.behaviour.bench import behaviour_bench

    if args.repeats < 1:
        raise AttendantError(f"--repeats must be >= 1, got {args.repeats}")
    emit(behaviour_bench(args.repeats), args.json)
    return 0


COMMANDS = [
    Command(
        path=("waiting-position",),
        help="the waiting position beside the scenario's seated target as the attendant finds it in the loop "
        "(paper's Eq. 1-4): its configuration, around the tracked legs (0.45 m in front of the hips)",
        add_arguments=_add_waiting,
        run=_run_waiting,
    ),
    Command(
        path=("follow-demo",),
        help="follow the scenario target's scripted walk with an ideal robot (paper's Fig. 5)",
        add_arguments=_add_follow,
        run=_run_follow,
    ),
    Command(
        path=("bench", "behaviour"),
        help="time the waiting position (8 m x 8 m at 5 cm) and the follower",
        add_arguments=_add_bench,
        run=_run_bench,
    ),
]
