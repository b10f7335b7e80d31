"""``attendant track``, ``attendant eval tracking`` and ``attendant bench tracking``."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from attendant.cli import Command, emit
from attendant.errors import AttendantError

CSV_HEADER = "stamp_ns,track_id,x_m,y_m,vx_mps,vy_mps,yaw_rad"
LEG_THRESHOLD = 0.1
REPORT_COAST_S = math.inf
MIN_CONFIDENCE = 0.5
CONFIRM_HITS = 2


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
        default=LEG_THRESHOLD,
        help=f"legs scoring at least this update tracks (default {LEG_THRESHOLD}); tracks start from legs >= 0.5",
    )
    parser.add_argument(
        "--report-coast-s",
        type=float,
        default=REPORT_COAST_S,
        help="report tracks not measured for up to this long (s, default: no limit)",
    )
    parser.add_argument(
        "--min-confidence",
        type=float,
        default=MIN_CONFIDENCE,
        help=f"report tracks whose probability of being a person is at least this (default {MIN_CONFIDENCE})",
    )
    parser.add_argument(
        "--confirm-hits",
        type=int,
        default=CONFIRM_HITS,
        help=f"measurements that confirm a new track (default {CONFIRM_HITS})",
    )


def _load(args: argparse.Namespace, gt_topic: str | None) -> Any:
    from attendant.io.bags import bag_topics
    from attendant.tracking.recording import find_odometry_topic, load_recording

    odom_topic = None
    if not args.no_odom:
        odom_topic = args.odom_topic if args.odom_topic else find_odometry_topic(bag_topics(args.bag))
    recording = load_recording(args.bag, args.scan_topic, odom_topic, gt_topic, args.tf_topic)
    frame = f"odometry frame '{recording.fixed_frame}' ({odom_topic})" if odom_topic else "scanner frame (no odometry)"
    print(f"attendant: {len(recording.scans)} scans from {args.scan_topic}; tracking in the {frame}", file=sys.stderr)
    return recording


def _detector(model: Path | None, threshold: float) -> Any:
    from attendant.perception import LegDetectorConfig, load_detector
    from attendant.perception.detector import default_model_path

    path = default_model_path() if model is None else model
    try:
        config = LegDetectorConfig(threshold=threshold)
    except ValueError as exc:
        raise AttendantError(f"--leg-threshold: {exc}") from None
    return load_detector(path, config).detect


def _static(args: argparse.Namespace) -> Any:
    from attendant.tracking.static_map import OnlineStaticMapConfig

    return None if args.no_static_map else OnlineStaticMapConfig()


def _tracker_config(args: argparse.Namespace) -> Any:
    from attendant.tracking.tracker import TrackerConfig

    try:
        return TrackerConfig(confirm_hits=args.confirm_hits)
    except ValueError as exc:
        raise AttendantError(f"--confirm-hits: {exc}") from None


def _report(args: argparse.Namespace) -> Any:
    from attendant.tracking.pipeline import ReportConfig

    try:
        return ReportConfig(max_coast_s=args.report_coast_s, min_confidence=args.min_confidence)
    except ValueError as exc:
        raise AttendantError(f"--report-coast-s / --min-confidence: {exc}") from None


def _tracked(args: argparse.Namespace, recording: Any) -> Any:
    """The tracker's results over ``recording``, one per scan, with the command line's detector and options.

    A throwaway run over the first scans comes first, so that loading the compiled kernels
    (a one-off of the process, up to 0.3 s) does not count as the time of one scan.
    """
    import dataclasses
    import time

    from attendant.tracking.pipeline import track_recording

    detect = _detector(args.model, args.leg_threshold)
    n = min(len(recording.scans), 100)
    head = dataclasses.replace(
        recording,
        scans=recording.scans[:n],
        stamps_ns=recording.stamps_ns[:n],
        sensor_poses=None if recording.sensor_poses is None else recording.sensor_poses[:n],
        ground_truth={},
    )
    for _ in track_recording(head, detect, _tracker_config(args), time.perf_counter, _static(args), _report(args)):
        pass
    return track_recording(recording, detect, _tracker_config(args), time.perf_counter, _static(args), _report(args))


def _run_track(args: argparse.Namespace) -> int:

    recording = _load(args, None)
    lines = [CSV_HEADER]
    for result in _tracked(args, recording):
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


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _run_eval(args: argparse.Namespace) -> int:

    from attendant.experiments.clearmot import ClearMot, in_bearing_window

    recording = _load(args, args.gt_topic)
    if not recording.ground_truth:
        raise AttendantError(f"{args.bag}: no ground truth on {args.gt_topic}")
    try:
        metric = ClearMot(args.threshold_m, ignore_false_positives=args.ignore_fp)
    except ValueError as exc:
        raise AttendantError(f"--threshold-m: {exc}") from None
    window = None
    if args.bearing_window is not None:
        lo, hi = (math.radians(v) for v in args.bearing_window)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise AttendantError(f"--bearing-window: need MIN < MAX, got {args.bearing_window}")
        window = (lo, hi)
    seconds = []
    for result in _tracked(args, recording):
        seconds.append(result.seconds)
        gt = recording.ground_truth.get(result.index)
        if gt is None and not args.fp_every_scan:
            continue
        hyp = {t.track_id: (t.x_m, t.y_m) for t in result.tracks}
        truth = dict(gt) if gt is not None else {}
        if window is not None:
            truth = {k: v for k, v in truth.items() if in_bearing_window(v, *window)}
            hyp = {k: v for k, v in hyp.items() if in_bearing_window(v, *window)}
        if truth or args.fp_every_scan:
            metric.add_frame(truth, hyp)
    r = metric.result()
    mean_s = sum(seconds) / len(seconds)
    out = {
        "frames": r.frames,
        "ground_truth": r.ground_truth,
        "valid": r.valid,
        "id_switches": r.id_switches,
        "misses": r.misses,
        "false_positives": None if args.ignore_fp else r.false_positives,
        "mota": _finite(r.mota),
        "motp_m": _finite(r.motp_m),
        "threshold_m": args.threshold_m,
        "scans": len(seconds),
        "hz_avg": 1.0 / mean_s if mean_s > 0 else None,
        "hz_worst": 1.0 / max(seconds) if max(seconds) > 0 else None,
        "frame": recording.fixed_frame or "scanner",
        "bearing_window_deg": list(args.bearing_window) if args.bearing_window is not None else None,
        "fp_every_scan": args.fp_every_scan,
    }
    emit(out, args.json)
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


def _run_eval_sim(args: argparse.Namespace) -> int:
    import numpy as np

    from attendant.perception import LegDetectorConfig, PeopleDetector, load_detector
    from attendant.perception.detector import default_model_path
    from attendant.tracking.simulation import EpisodeConfig, rig_detector, run_episode, with_crossing_bystanders
    from attendant.world.scenario import load_scenario, resolve_scenario, shipped_scenarios

    names = args.scenario or [p.stem for p in shipped_scenarios()]
    try:
        legs = load_detector(args.model or default_model_path(), LegDetectorConfig(threshold=args.leg_threshold))
        config = EpisodeConfig(duration_s=args.duration_s)
    except ValueError as exc:
        raise AttendantError(str(exc)) from None
    detect = rig_detector(PeopleDetector(legs))
    episodes = []
    for name in names:
        base = load_scenario(resolve_scenario(name))
        variants = [base, with_crossing_bystanders(base)] if args.crossing else [base]
        for scenario in variants:
            for seed in range(args.seeds):
                print(f"attendant: {scenario.name} seed {seed} ...", file=sys.stderr)
                episodes.append(run_episode(scenario, detect, seed, config))
    pos = np.concatenate([np.asarray(e.position_errors_m) for e in episodes])
    yaw = np.degrees(np.concatenate([np.asarray(e.yaw_errors_rad) for e in episodes]))
    frames = sum(e.frames for e in episodes)
    out: dict[str, Any] = {
        "episodes": len(episodes),
        "frames": frames,
        "target_kept_fraction": sum(e.kept_frames for e in episodes) / frames if frames else None,
        "lost_frames": sum(e.lost_frames for e in episodes),
        "reacquisitions": sum(e.reacquisitions for e in episodes),
        "walking_frames_scored": int(pos.size),
        "position_rmse_m": float(np.sqrt(np.mean(pos**2))) if pos.size else None,
        "yaw_median_error_deg": float(np.median(yaw)) if yaw.size else None,
        "per_episode": [
            {
                "scenario": e.scenario,
                "seed": e.seed,
                "kept_fraction": e.kept_frames / e.frames if e.frames else None,
                "position_rmse_m": float(np.sqrt(np.mean(np.square(e.position_errors_m))))
                if e.position_errors_m
                else None,
                "yaw_median_error_deg": float(np.degrees(np.median(e.yaw_errors_rad))) if e.yaw_errors_rad else None,
            }
            for e in episodes
        ],
    }
    emit(out, args.json)
    return 0


def _add_eval_sim(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", action="append", help="scenario name or file (default: the four shipped ones)")
    parser.add_argument("--seeds", type=int, default=1, help="episodes per scenario (seeds 0..N-1, default 1)")
    parser.add_argument(
        "--duration-s", type=float, default=None, help="simulated time per episode (default: scenario's)"
    )
    parser.add_argument(
        "--no-crossing", dest="crossing", action="store_false", help="do not add the crossing-bystander variants"
    )
    parser.add_argument("--model", type=Path, default=None, help="leg classifier model (default: the shipped one)")
    parser.add_argument("--leg-threshold", type=float, default=0.5, help="leg probability threshold (default 0.5)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _run_bench(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    if args.people < 1 or args.scans < 10 or args.repeats < 40:
        raise AttendantError("need --people >= 1, --scans >= 10, --repeats >= 40")

    from attendant.tracking.bench import bench_tracker, bench_ukf

    clock = time.perf_counter
    print("attendant: timing the tracker and one UKF step, ours and filterpy's ...", file=sys.stderr)
    out: dict[str, Any] = {
        "people": args.people,
        "tracking_ms_median": bench_tracker(args.people, args.scans, False, clock, np.random.default_rng(0)),
        "tracking_legs_ms_median": bench_tracker(args.people, args.scans, True, clock, np.random.default_rng(0)),
    }
    out.update(bench_ukf(args.people, args.repeats, clock))
    emit(out, args.json)
    return 0


def _add_bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--people", type=int, default=10, help="people in the scene, and filters per UKF batch (default 10)"
    )
    parser.add_argument("--scans", type=int, default=400, help="scans timed (default 400)")
    parser.add_argument("--repeats", type=int, default=2000, help="UKF steps timed (default 2000)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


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
