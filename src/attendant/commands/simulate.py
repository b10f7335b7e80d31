"""``attendant simulate`` (one episode with the ground-truth follower) and ``attendant bench sim``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from attendant.commands.common import Command, add_scenario_options, chosen_scenarios, seed
from attendant.errors import AttendantError

GIF_FPS = 5.0
"""Frames per second of the ``--gif`` animation (one frame every 1/GIF_FPS s of simulated time)."""


def _add_simulate_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file, or a shipped name (scenario1..4)")
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")
    parser.add_argument("--out", type=Path, default=Path("sim_out"), help="output folder (default ./sim_out)")
    parser.add_argument("--gif", action="store_true", help="also write DIR/episode.gif, an animation")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


def _run_simulate(args: argparse.Namespace) -> int:
    from attendant.sim.config import SimConfig
    from attendant.sim.episode import run_episode
    from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario(args.scenario))
    out: Path = args.out
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AttendantError(f"{out}: cannot create the output folder: {exc}") from None
    config = SimConfig()
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
    frame_every = max(1, round(config.rate_hz / GIF_FPS)) if args.gif else 0
    print(f"simulating {scenario.name} for {scenario.duration_s:g} s (seed {args.seed})", file=sys.stderr)
    record = run_episode(scenario, args.seed, lambda _obs, truth: follower.command(truth), config, frame_every)
    summary = record.summary()
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    from attendant.viz.topdown import animate_topdown, plot_topdown

    plot_topdown(record, out / "topdown.png", config.robot.footprint_radius_m)
    written = ["summary.json", "topdown.png"]
    if args.gif:

        def _frame_done(done: int, total: int) -> None:
            end = "\n" if done == total else ""
            print(f"\rwriting {out / 'episode.gif'}: frame {done}/{total}", end=end, file=sys.stderr, flush=True)

        animate_topdown(record, out / "episode.gif", config.robot.footprint_radius_m, GIF_FPS, _frame_done)
        written.append("episode.gif")
    print(f"wrote {', '.join(str(out / w) for w in written)}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary))
    else:
        c = summary["collisions"]
        print(
            f"{summary['scenario']}: {summary['steps']} steps, {c['events']} collisions, "
            "min clearance "
            + ", ".join(
                f"{k.replace('_', ' ')} " + ("-" if v is None else f"{v:.2f} m")
                for k, v in summary["min_distance_m"].items()
            )
        )
    return 0


def _add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_scenario_options(
        parser,
        "scenario file or shipped name the scene is built from (default scenario2)",
        "time generated worlds of a family instead: --count of them from the split's first seed (split default "
        "test), each as one scene",
        "time every scenario file of a folder, each as one scene",
        repeatable=False,
        count_help="scenarios of --family (default 1)",
    )
    parser.add_argument("--steps", type=int, default=800, help="simulator steps timed per repeat (default 800)")
    parser.add_argument(
        "--irsim-steps", type=int, default=200, help="IR-SIM steps timed per repeat, like for like (default 200)"
    )
    parser.add_argument("--repeats", type=int, default=3, help="rounds of both, interleaved (default 3)")
    parser.add_argument(
        "--other-steps", type=int, default=40, help="IR-SIM steps timed once for each other form (default 40)"
    )
    parser.add_argument("--seed", type=seed, default=0, help="episode seed (default 0)")


def _run_bench(args: argparse.Namespace) -> int:
    from attendant.evaluation.sim.bench import run_benchmarks
    from attendant.evaluation.sim.episode import DEFAULT_SCENARIO

    if min(args.steps, args.irsim_steps, args.repeats, args.other_steps) < 1:
        raise AttendantError("--steps, --irsim-steps, --repeats and --other-steps must be >= 1")
    with chosen_scenarios(args, [DEFAULT_SCENARIO], 1) as chosen:
        if args.family is not None or args.scenario_dir is not None:
            what = f"{len(chosen.paths)} scenario(s) of {args.family or args.scenario_dir}"
        else:
            what = args.scenario or DEFAULT_SCENARIO
        print(f"timing the simulator and IR-SIM on {what} ...", file=sys.stderr)
        result = run_benchmarks(
            chosen.names,
            args.steps,
            args.irsim_steps,
            args.seed,
            repeats=args.repeats,
            other_steps=args.other_steps,
            progress=lambda msg: print(f"  {msg}", file=sys.stderr),
        )
    result["source"] = chosen.source
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")
    return 0


COMMANDS = [
    Command(
        path=("simulate",),
        help="run one simulated episode with a ground-truth follower; write summary.json and topdown.png",
        add_arguments=_add_simulate_arguments,
        run=_run_simulate,
    ),
    Command(
        path=("bench", "sim"),
        help="time one simulator step (4 x 1081 beams) against IR-SIM casting the same scene, built from a scenario file",
        add_arguments=_add_bench_arguments,
        run=_run_bench,
    ),
]
