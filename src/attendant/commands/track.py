"""``attendant track``, ``attendant eval tracking`` and ``attendant bench tracking``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from attendant.commands.common import (
    ENGINE_EPILOG,
    Command,
    add_engine_options,
    add_scenario_options,
    check_scenario_choice,
    chosen_scenarios,
    emit,
    opened_engine,
)
from attendant.commands.long_run import ProgressBar, add_quiet, interrupts
from attendant.errors import AttendantError
from attendant.evaluation.tracking.recorded_config import RecordedTrackingConfig

if TYPE_CHECKING:
    from attendant.evaluation.tracking.recorded import ClearMotScoring
    from attendant.evaluation.tracking.recording import TrackingRecording

CSV_HEADER = "stamp_ns,track_id,x_m,y_m,vx_mps,vy_mps,yaw_rad"
_DEFAULTS = RecordedTrackingConfig()


def _add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="ROS 1 or ROS 2 bag (a .bag.zip is unzipped into a cache)")
    parser.add_argument("--scan-topic", required=True, help="sensor_msgs/LaserScan topic")
    odom = parser.add_mutually_exclusive_group()
    odom.add_argument(
        "--odom-topic",
        default=None,
        help="nav_msgs/Odometry topic: track in its frame (default: the bag's odometry topic if it has one)",
    )
    odom.add_argument(
        "--no-odom", action="store_true", help="track in the scanner's frame even if the bag has odometry"
    )
    parser.add_argument("--tf-topic", default="/tf", help="transforms placing the scanner on the base (default /tf)")
    parser.add_argument(
        "--no-static-map",
        action="store_true",
        help="do not learn static structure online (with odometry, tracks do not start on walls by default)",
    )
    parser.add_argument("--model", type=Path, default=None, help="leg classifier model (default: the shipped one)")
    parser.add_argument(
        "--leg-threshold",
        type=float,
        default=_DEFAULTS.leg_threshold,
        help=f"legs scoring at least this update tracks (default {_DEFAULTS.leg_threshold}); tracks start from legs >= 0.5",
    )
    parser.add_argument(
        "--report-coast-s",
        type=float,
        default=_DEFAULTS.report_coast_s,
        help="report tracks not measured for up to this long (s, default: no limit)",
    )
    parser.add_argument(
        "--min-confidence",
        type=float,
        default=_DEFAULTS.min_confidence,
        help=f"report tracks whose probability of being a person is at least this (default {_DEFAULTS.min_confidence})",
    )
    parser.add_argument(
        "--confirm-hits",
        type=int,
        default=_DEFAULTS.confirm_hits,
        help=f"measurements that confirm a new track (default {_DEFAULTS.confirm_hits})",
    )


def _load(args: argparse.Namespace, gt_topic: str | None) -> TrackingRecording:
    from attendant.io.bags import bag_topics
    from attendant.io.tracking_bags import find_odometry_topic, load_recording

    odom_topic = None
    if not args.no_odom:
        odom_topic = args.odom_topic if args.odom_topic else find_odometry_topic(bag_topics(args.bag))
    recording = load_recording(args.bag, args.scan_topic, odom_topic, gt_topic, args.tf_topic)
    frame = f"odometry frame '{recording.fixed_frame}' ({odom_topic})" if odom_topic else "scanner frame (no odometry)"
    print(f"attendant: {len(recording.scans)} scans from {args.scan_topic}; tracking in the {frame}", file=sys.stderr)
    return recording


def _config(args: argparse.Namespace) -> RecordedTrackingConfig:
    """The tracking options of the command line, checked: a bad value names its option."""
    from attendant.evaluation.tracking.recorded import leg_detector_config, report_config, tracker_config

    config = RecordedTrackingConfig(
        model=args.model,
        leg_threshold=args.leg_threshold,
        report_coast_s=args.report_coast_s,
        min_confidence=args.min_confidence,
        confirm_hits=args.confirm_hits,
        static_map=not args.no_static_map,
    )
    checks = (
        ("--leg-threshold", leg_detector_config),
        ("--confirm-hits", tracker_config),
        ("--report-coast-s / --min-confidence", report_config),
    )
    for option, build in checks:
        try:
            build(config)
        except ValueError as exc:
            raise AttendantError(f"{option}: {exc}") from None
    return config


def _run_track(args: argparse.Namespace) -> int:
    import time

    from attendant.evaluation.tracking.recorded import track_recorded

    recording = _load(args, None)
    lines = [CSV_HEADER]
    for result in track_recorded(recording, _config(args), time.perf_counter):
        for t in result.tracks:
            lines.append(
                f"{result.stamp_ns},{t.track_id},{t.x_m:.4f},{t.y_m:.4f},{t.vx_mps:.4f},{t.vy_mps:.4f},{t.yaw_rad:.4f}"
            )
    text = "\n".join(lines) + "\n"
    if args.out is None:
        sys.stdout.write(text)
    else:
        try:
            args.out.write_text(text)
        except OSError as exc:
            raise AttendantError(f"{args.out}: cannot write: {exc}") from None
        print(f"attendant: wrote {len(lines) - 1} rows to {args.out}", file=sys.stderr)
    return 0


def _add_track(parser: argparse.ArgumentParser) -> None:
    _add_recording_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, help="CSV file (default: standard output)")


def _scoring(args: argparse.Namespace) -> ClearMotScoring:
    """The scoring options of the command line, checked: a bad value names its option."""
    from attendant.evaluation.tracking.recorded import ClearMotScoring, bearing_window_rad, clear_mot

    window = tuple(args.bearing_window) if args.bearing_window is not None else None
    scoring = ClearMotScoring(args.threshold_m, args.ignore_fp, window, args.fp_every_scan)
    try:
        clear_mot(scoring)
    except ValueError as exc:
        raise AttendantError(f"--threshold-m: {exc}") from None
    try:
        bearing_window_rad(scoring)
    except ValueError:
        raise AttendantError(f"--bearing-window: need MIN < MAX, got {args.bearing_window}") from None
    return scoring


def _run_eval(args: argparse.Namespace) -> int:
    import time

    from attendant.evaluation.tracking.recorded import evaluate_recorded

    recording = _load(args, args.gt_topic)
    if not recording.ground_truth:
        raise AttendantError(f"{args.bag}: no ground truth on {args.gt_topic}")
    scoring = _scoring(args)
    emit(evaluate_recorded(recording, _config(args), scoring, time.perf_counter), args.json)
    return 0


def _add_eval(parser: argparse.ArgumentParser) -> None:
    _add_recording_arguments(parser)
    parser.add_argument("--gt-topic", required=True, help="leg_tracker/msg/Person ground truth topic")
    parser.add_argument("--threshold-m", type=float, default=0.75, help="CLEAR-MOT match threshold (m)")
    parser.add_argument("--ignore-fp", action="store_true", help="do not count false positives (sparse annotation)")
    parser.add_argument(
        "--bearing-window",
        type=float,
        nargs=2,
        metavar=("MIN_DEG", "MAX_DEG"),
        default=None,
        help="score only annotations and tracks at bearings (scan frame, deg) in [MIN, MAX], as the "
        "leg_tracker benchmark does (general_tracking_moving: -80 12)",
    )
    parser.add_argument(
        "--fp-every-scan",
        action="store_true",
        help="count tracks as false positives in every scan, annotated or not (as the leg_tracker benchmark does)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


FAMILY_COUNT = 4
"""Scenarios of ``--family`` that ``eval tracking-sim`` and ``bench tracking`` run unless ``--count`` says."""


def _run_eval_sim(args: argparse.Namespace) -> int:
    from attendant.evaluation.tracking.sim_figures import SimTrackingConfig, sim_tracking_figures
    from attendant.evaluation.tracking.simulation import EpisodeConfig
    from attendant.perception import LegDetectorConfig

    with chosen_scenarios(args, None, FAMILY_COUNT) as chosen:
        generated = args.family is not None or args.scenario_dir is not None
        try:
            config = SimTrackingConfig(
                scenarios=chosen.names,
                seeds=args.seeds,
                crossing=args.crossing and not generated,  # the crossing paths are laid out in the shipped corridors
                detector=LegDetectorConfig(threshold=args.leg_threshold),
                model=args.model,
                episode=EpisodeConfig(duration_s=args.duration_s),
            )
        except ValueError as exc:
            raise AttendantError(str(exc)) from None
        with interrupts(), ProgressBar("episodes", args.quiet) as bar:

            def line(message: str) -> None:  # on a log file; the bar shows the episode itself
                if not bar.drawn:
                    bar.line(f"attendant: {message}")

            if args.workers is not None or args.cluster is not None:  # the episodes as jobs of the engine
                from attendant.experiments.tracking_runs import sim_tracking_figures_on

                with opened_engine(args, line) as engine:
                    figures = sim_tracking_figures_on(config, engine, bar)
            else:
                figures = sim_tracking_figures(config, line, bar)
    emit({**figures, "source": chosen.source}, args.json)
    return 0


def _add_eval_sim(parser: argparse.ArgumentParser) -> None:
    add_scenario_options(
        parser,
        "scenario name or file (repeatable; default: the four shipped ones)",
        "generated worlds of a family instead: --count of them from the split's first seed (split default test), "
        "without the crossing variants",
        "every scenario file of a folder instead (without the crossing variants)",
        count_help=f"scenarios of --family (default {FAMILY_COUNT})",
    )
    parser.add_argument("--seeds", type=int, default=1, help="episodes per scenario (seeds 0..N-1, default 1)")
    parser.add_argument(
        "--duration-s", type=float, default=None, help="simulated time per episode (default: scenario's)"
    )
    parser.add_argument(
        "--no-crossing",
        dest="crossing",
        action="store_false",
        help="do not add the crossing-bystander variants (never added to --family or --scenario-dir worlds)",
    )
    parser.add_argument("--model", type=Path, default=None, help="leg classifier model (default: the shipped one)")
    parser.add_argument("--leg-threshold", type=float, default=0.5, help="leg probability threshold (default 0.5)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_engine_options(parser, store=False)
    add_quiet(parser)
    parser.epilog = ENGINE_EPILOG.split(" --store")[0] + " The pooled figures are the same wherever the episodes run."


def _run_bench(args: argparse.Namespace) -> int:
    import time

    if args.people < 1 or args.scans < 10 or args.repeats < 40:
        raise AttendantError("need --people >= 1, --scans >= 10, --repeats >= 40")
    check_scenario_choice(args)
    if args.scenario is None and args.family is None and args.scenario_dir is None:
        from attendant.evaluation.tracking.bench_figures import tracking_bench_figures

        print("attendant: timing the tracker and one UKF step, ours and filterpy's ...", file=sys.stderr)
        emit(tracking_bench_figures(args.people, args.scans, args.repeats, time.perf_counter), args.json)
        return 0
    from attendant.evaluation.tracking.bench_figures import scenario_tracking_figures
    from attendant.world.scenario import load_scenario

    with chosen_scenarios(args, None, 1) as chosen:
        scenarios = [load_scenario(p) for p in chosen.paths]
        print(
            f"attendant: timing the tracker on the people of {len(scenarios)} scenario(s), "
            "and one UKF step, ours and filterpy's ...",
            file=sys.stderr,
        )
        with interrupts(), ProgressBar("scenarios", args.quiet) as bar:
            figures = scenario_tracking_figures(
                scenarios, args.scans, args.repeats, args.people, time.perf_counter, bar
            )
    emit({**figures, "source": chosen.source}, args.json)
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--people",
        type=int,
        default=10,
        help="people in the synthetic scene, and filters per UKF batch (default 10; a scenario brings its own people)",
    )
    add_scenario_options(
        parser,
        "time the tracker on the people of a scenario file or shipped name instead of the synthetic scene "
        "(repeatable), the robot following the target",
        "... on generated worlds of a family: --count of them from the split's first seed (split default test)",
        "... on every scenario file of a folder",
        count_help="scenarios of --family (default 1)",
    )
    parser.add_argument("--scans", type=int, default=400, help="scans timed (default 400; per scenario)")
    parser.add_argument("--repeats", type=int, default=2000, help="UKF steps timed (default 2000)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add_quiet(parser)


COMMANDS = [
    Command(
        path=("track",),
        help="track people in a bag; CSV stamp_ns,track_id,x_m,y_m,vx_mps,vy_mps,yaw_rad (scan frame)",
        add_arguments=_add_track,
        run=_run_track,
    ),
    Command(
        path=("eval", "tracking"),
        help="CLEAR-MOT of detection + tracking against leg_tracker ground truth in a bag",
        add_arguments=_add_eval,
        run=_run_eval,
    ),
    Command(
        path=("eval", "tracking-sim"),
        help="target lock, position and body-yaw errors in the simulator, robot following the target",
        add_arguments=_add_eval_sim,
        run=_run_eval_sim,
    ),
    Command(
        path=("bench", "tracking"),
        help="speed of the tracker (10 people) and of one UKF step, ours and filterpy's doing the same work",
        add_arguments=_add_bench,
        run=_run_bench,
    ),
]
