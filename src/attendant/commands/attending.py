"""``attendant demo``, ``attendant experiment attending`` and ``attendant bench pipeline``."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from attendant.commands.common import (
    ENGINE_EPILOG,
    Command,
    add_engine_options,
    add_scenario_options,
    check_scenario_choice,
    opened_engine,
    positive_int,
    scenario_groups,
    scenario_paths,
    scenario_source,
    seed,
)
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts
from attendant.errors import AttendantError

if TYPE_CHECKING:
    from attendant.experiments.attending import ExperimentConfig, Recordings, Resume
    from attendant.experiments.trial import TrialResult


RECOGNISER_NAMES = ("hcrf", "hcrf-hard", "trees")
"""The names ``--recogniser`` takes (``attendant.recognition.recognisers.RECOGNISERS``; kept here so that
parsing the command line does not import the models' code)."""


def _add_recogniser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--recogniser",
        default="hcrf-hard",
        metavar="|".join(RECOGNISER_NAMES),
        help="the adaptive attendant's window model, with the state-machine thresholds chosen for it: hcrf-hard "
        "(the hard benchmark's HCRF, trained on its train split: the default), hcrf (the Table I analogue's HCRF), "
        "trees (the hard benchmark's gradient-boosted trees)",
    )


def _recogniser(args: argparse.Namespace) -> str:
    """``--recogniser``, checked: an unknown name is a user error naming the known ones."""
    from attendant.recognition.recognisers import recogniser_choice

    try:
        return recogniser_choice(args.recogniser).name
    except ValueError as exc:
        raise AttendantError(f"--recogniser: {exc}") from None


def _recordings(out: Path) -> Recordings:
    """Each trial recorded as a rosbag2 (MCAP) folder in ``out/recordings``."""
    from attendant.experiments.attending import Recordings
    from attendant.io.trial_recording import open_trial_recording

    return Recordings(out / "recordings", open_trial_recording)


def _trial_lines(bar: ProgressBar) -> Callable[[int, int, TrialResult], None]:
    """One line per finished trial, above ``bar`` (plain on a log file, none with ``--quiet``)."""

    def line(done: int, total: int, result: TrialResult) -> None:
        cond = "with" if result.adaptive else "without"
        m = result.measures
        bar.line(
            f"[{done:3d}/{total}] {result.scenario} subject {result.subject:2d} {cond:7s}: {result.outcome:16s} "
            f"final distance error {m['final_distance_error_m']:.2f} m, face time {m['face_time_s']:.1f} s, "
            f"{result.sim_s:.0f} s simulated in {result.wall_s:.1f} s"
        )

    return line


def _resume(args: argparse.Namespace) -> Resume:
    """The experiment's results file, ``OUT/results.jsonl``, under the arguments that decide its trials."""
    from attendant.experiments.attending import Resume
    from attendant.experiments.results_file import RESULTS_NAME

    arguments = {
        "subjects": args.subjects,
        "seed": args.seed,
        "scenario": args.scenario,
        "family": args.family,
        "scenario_dir": None if args.scenario_dir is None else str(args.scenario_dir),
        "record": args.record,
        "recogniser": args.recogniser,
    }
    return Resume(args.out / RESULTS_NAME, "experiment attending", arguments, store=args.store)


def _demo_resume(args: argparse.Namespace) -> Resume:
    """The demo's results file, ``OUT/results.jsonl``: an interrupted demo run again continues where it stopped."""
    from attendant.experiments.attending import Resume
    from attendant.experiments.results_file import RESULTS_NAME

    return Resume(args.out / RESULTS_NAME, "demo", {"seed": args.seed, "record": args.record})


def _write(
    folder: Path, paths: list[Path], title: str, intro: str, summary: dict[str, Any], results: list[TrialResult]
) -> Path:
    from attendant.viz.report import write_report
    from attendant.world.scenario import load_scenario

    scenarios = {sc.name: sc for sc in (load_scenario(p) for p in paths)}
    return write_report(folder, title, summary, results, scenarios, intro)


def _add_experiment(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--subjects",
        type=int,
        default=15,
        help="simulated subjects per scenario; with --family, scenarios of the family (default 15)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the subjects (default 0)")
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel processes (default 2)")
    add_scenario_options(
        parser,
        "scenario name or file (repeatable; default: the four shipped)",
        "generate --subjects scenarios of a family (split default test, from its first seed) into "
        "OUT/scenarios and run each once per condition",
        "run every scenario file of a folder once per condition",
    )
    parser.add_argument(
        "--out", type=Path, default=Path("report/attending"), help="report folder (default report/attending)"
    )
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")
    parser.add_argument(
        "--record", action="store_true", help="also record each trial as a rosbag2 (MCAP) folder in OUT/recordings"
    )
    _add_recogniser(parser)
    add_engine_options(parser)
    add_quiet(parser)
    parser.epilog = EXPERIMENT_EPILOG + " " + ENGINE_EPILOG


EXPERIMENT_EPILOG = (
    "Each finished trial is kept in OUT/results.jsonl: the same command after an interruption (Ctrl-C, a killed "
    "process, a full disk) runs only the trials still missing and ends with the same figures (--jobs may differ). "
    "A results file of another command, version or arguments is refused, never overwritten."
)


def _run_experiment(args: argparse.Namespace) -> int:
    from attendant.experiments.attending import ExperimentConfig

    if args.subjects < 2:
        raise AttendantError(f"--subjects must be at least 2 for paired t-tests, got {args.subjects}")
    cfg = ExperimentConfig(subjects=args.subjects, seed=args.seed, recogniser=_recogniser(args))
    check_scenario_choice(args)
    if args.store is not None:  # a foreign store is refused before anything starts
        from attendant.experiments.trial_store import open_store

        open_store(args.store)
    with interrupts():
        if args.family is not None or args.scenario_dir is not None:
            return _run_groups(args, cfg)
        return _run_shipped(args, cfg)


def _run_shipped(args: argparse.Namespace, cfg: ExperimentConfig) -> int:
    """The experiment over the shipped scenarios (or ``--scenario`` files) with simulated subjects."""
    from attendant.experiments.attending import run_attending_experiment

    paths = scenario_paths(args.scenario)
    record_dir = _recordings(args.out) if args.record else None
    with ProgressBar("trials", args.quiet) as bar, opened_engine(args, bar.line) as engine:
        summary, results = run_attending_experiment(
            cfg, args.jobs, paths, _trial_lines(bar), record_dir, None, _resume(args), bar, bar.line, engine
        )
    intro = (
        f"The paper's Sec. IV-C design over simulated subjects: {args.subjects} subjects x "
        f"{len({r.scenario for r in results})} scenarios x 2 conditions (with adaptive attendance / "
        "without: follow only), paired two-sided t-tests per scenario and measure. A subject is the "
        "scenario with its own walking speed, body, approach path, place on a bench and bystander "
        f"position, drawn from its seed; the target's path keeps at least {cfg.subject.min_passing_m:g} m "
        "from a standing bystander. "
        f"Recognition: {cfg.choice.summary} (`--recogniser {cfg.recogniser}`)."
    )
    report = _write(args.out, paths, "Attending experiment", intro, summary, results)
    print(f"report: {report}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    return 0


def _run_groups(args: argparse.Namespace, cfg: ExperimentConfig) -> int:
    """The experiment over generated scenarios (``--family``) or a folder of them (``--scenario-dir``)."""
    from attendant.experiments.attending import run_attending_experiment

    groups = scenario_groups(args, args.subjects, args.out)
    record_dir = _recordings(args.out) if args.record else None
    with ProgressBar("trials", args.quiet) as bar, opened_engine(args, bar.line) as engine:
        summary, results = run_attending_experiment(
            cfg, args.jobs, [], _trial_lines(bar), record_dir, groups, _resume(args), bar, bar.line, engine
        )
    summary["source"] = scenario_source(args, groups)
    labels = sorted(set(groups.values()))
    intro = (
        f"The attending experiment on {len(groups)} scenario file(s) of {', '.join(labels)}: each file is one "
        "simulated subject, run as it is with adaptive attendance and without (follow only); paired two-sided "
        "t-tests per family and split over its files. Every file, with its family, split and seed, is listed "
        "under Groups and can be opened, edited and rerun (`attendant simulate FILE`). "
        f"Recognition: {cfg.choice.summary} (`--recogniser {cfg.recogniser}`)."
    )
    report = _write(args.out, list(groups), "Attending experiment on generated scenarios", intro, summary, results)
    print(f"report: {report}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    return 0


def _add_demo(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("report/demo"), help="report folder (default report/demo)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the simulated people (default 0)")
    parser.add_argument("--jobs", type=positive_int, default=2, help="parallel processes (default 2)")
    parser.add_argument(
        "--record", action="store_true", help="also record each trial as a rosbag2 (MCAP) folder in OUT/recordings"
    )
    add_quiet(parser)
    parser.epilog = EXPERIMENT_EPILOG + " To run every trial afresh, give another --out or delete OUT/results.jsonl."


def _run_demo(args: argparse.Namespace) -> int:
    from attendant.experiments.attending import ExperimentConfig, run_design, summarise

    print(
        "attendant demo: the full stack on the built-in simulator, four scenarios, with and without adaptation",
        file=sys.stderr,
    )
    start = time.perf_counter()
    cfg = ExperimentConfig(subjects=1, seed=args.seed)
    paths = scenario_paths(None)
    record_dir = _recordings(args.out) if args.record else None
    with interrupts():
        with ProgressBar("trials", args.quiet) as bar:
            run = run_design(
                paths,
                cfg,
                args.jobs,
                _trial_lines(bar),
                record_dir,
                resume=_demo_resume(args),
                steps=bar,
                note=bar.line,
            )
        results = run.results
        summary = summarise(results, run.wall_s, args.jobs)
    summary.pop("scenarios")
    intro = (
        "One simulated subject per scenario, with adaptive attendance and without (follow only). "
        "For the statistics over 15 subjects run `attendant experiment attending`."
    )
    report = _write(args.out, paths, "attendant demo", intro, summary, results)
    print(f"done in {time.perf_counter() - start:.0f} s; report: {report.resolve()}", file=sys.stderr)
    print(report.resolve())
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="scenario2", help="scenario (default scenario2)")
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    _add_recogniser(parser)


def _run_bench(args: argparse.Namespace) -> int:
    import numpy as np

    from attendant.experiments.attending import ExperimentConfig
    from attendant.experiments.profile import profile_episode
    from attendant.experiments.trial import run_trial
    from attendant.experiments.warmup import warm_up
    from attendant.world.scenario import load_scenario

    cfg = ExperimentConfig(recogniser=_recogniser(args))
    trial_cfg = cfg.trial_config()
    scenario = load_scenario(scenario_paths([args.scenario])[0])
    model = cfg.choice.load()
    warm_up(trial_cfg, lambda message: print(message, file=sys.stderr), model)
    cold = run_trial(scenario, args.seed, True, model, trial_cfg)  # the process's first episode: one-off set-up
    result = run_trial(scenario, args.seed, True, model, trial_cfg)
    print("timing each stage over a third episode ...", file=sys.stderr)
    profile = profile_episode(scenario, args.seed, model, trial_cfg.attendant).as_dict()
    ms = result.cycle_ms
    out = {
        "scenario": scenario.name,
        "recogniser": cfg.recogniser,
        "cycles": int(ms.size),
        "pipeline_ms_median": float(np.median(ms)),
        "pipeline_ms_p95": float(np.percentile(ms, 95)),
        "pipeline_ms_max": float(ms.max()),
        "realtime_factor": result.sim_s / result.wall_s,
        "cold_realtime_factor": cold.sim_s / cold.wall_s,
        "sim_s": result.sim_s,
        "wall_s": result.wall_s,
        "outcome": result.outcome,
        "stages_ms_per_sim_s": profile["ms_per_sim_s"],
        "stages_ms_per_call": profile["ms_per_call"],
        "profiled_realtime_factor": profile["realtime_factor"],
        "note": "pipeline_ms: one attendant cycle (40 Hz frame: 4 scans + odometry), simulator excluded; "
        "realtime_factor: simulated over wall time of the whole closed-loop episode, simulator included, "
        "run a second time in the process (cold_realtime_factor: the first run, with the one-off set-up of "
        "caches; the compiled kernels are warmed up before either, so neither includes compiling); stages: wall ms per simulated second in each stage over a third, timed "
        "episode (the whole "
        "scenario; a real-time factor of 10 is a budget of 100 ms per simulated second)",
    }
    print(json.dumps(out) if args.json else json.dumps(out, indent=2))
    return 0


COMMANDS = [
    Command(
        ("demo",),
        "run the attendant on the built-in simulator in the paper's four scenarios; write a report; resumable",
        _add_demo,
        _run_demo,
    ),
    Command(
        ("experiment", "attending"),
        "the paper's attending experiment: scenarios x simulated subjects x with/without adaptation, paired "
        "t-tests; resumable",
        _add_experiment,
        _run_experiment,
    ),
    Command(
        ("bench", "pipeline"), "time one cycle of the whole stack and a closed-loop episode", _add_bench, _run_bench
    ),
]
