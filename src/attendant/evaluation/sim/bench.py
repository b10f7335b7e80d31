"""Speed benchmark of a simulator step against IR-SIM doing the same ray casting.

The scene is a shipped scenario file (``scenario2`` by default), loaded at run time: its
map, seats and people, the robot following the target with :class:`GroundTruthFollower`.
IR-SIM (``ir-sim`` on PyPI, an optional peer) gets, built from the same scenario and from
an untimed recording of the same episode (same seed, so the same states):

- the map as the same boundary line segments our ray caster uses (``map_as="lines"``,
  ``linestring`` obstacles) or as the occupied cells merged into rectangles
  (``"rectangles"``), the two equivalent forms, the faster of which is the headline; or as
  its occupancy-image ``obstacle_map`` (``"image"``, another mode);
- the seats' legs as circles, their boards and backrests as polygons;
- each person's two legs (circles) and torso (their 24-gon), moved every step to where
  our simulator had them (IR-SIM's ``step_mode: external``: the caller sets the states);
- the robot with the same rig (one ``lidar2d`` per scanner, at its mount, 1081 beams,
  270 deg, 30 m, 0.01 m noise).

IR-SIM has no heights: every lidar sees every obstacle. Like for like (``split=True``)
there is one IR-SIM world per scanner height, holding the
lidars at that height and the obstacles visible there (legs and chair legs at the
shin, torsos at the waist, as ours), each obstacle switched off (``unobstructed``) while
its height interval misses the scanners; a step is both worlds' steps. One world with
every lidar seeing everything is timed as well, under its own key.

Our timed steps and the recording: :mod:`attendant.evaluation.sim.episode`; the IR-SIM
world document: :mod:`attendant.evaluation.sim.irsim_scene`; the replay:
:mod:`attendant.evaluation.sim.irsim_replay`. This module times them and reports.
"""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from attendant.evaluation.sim.episode import (
    AWARE_CROWD,
    DEFAULT_SCENARIO,
    aware_crowd_scenario,
    bench_scenario,
    record_episode,
    time_sim_steps,
)
from attendant.evaluation.sim.irsim_replay import IrsimReplay, irsim_available
from attendant.sim.config import SimConfig
from attendant.types import FloatArray


def _ms(value: float | np.floating[Any]) -> float:
    """A duration (ms) rounded for the report."""
    return round(float(value), 4)


def _spread(medians: Sequence[float]) -> float:
    """``max / min - 1`` of per-repeat medians: 0.1 means the repeats differ by 10 %."""
    return round(max(medians) / min(medians) - 1.0, 4)


LIKE_FOR_LIKE_FORMS = ("lines", "rectangles")
"""The map forms equivalent to ours (the same occupied cells); the faster one is the headline."""

OTHER_MODES: dict[str, tuple[str, bool]] = {
    "irsim_one_world": ("lines", False),
    "irsim_image_map": ("image", True),
}
"""Other IR-SIM forms, timed once each: key prefix -> (map_as, one world per scanner height)."""


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """BLAS limited to one thread while timing (IR-SIM's ray casts are matrix products; ours are not).

    On the shared 2-core machine, with a second BLAS thread IR-SIM took 48-75 ms of CPU and
    28-109 ms of wall time per step against 30-32 ms and 39-45 ms on one (docs/simulator.md).
    Without ``threadpoolctl`` nothing is limited.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def _timing(times: Sequence[FloatArray], sims: Sequence[FloatArray], prefix: str) -> dict[str, Any]:
    """Median, p95, CPU median, per-repeat medians, their spread and the speed-ups for one IR-SIM form.

    Speed-ups are over our pooled medians; per repeat (when both ran as often) over that repeat's.
    """
    both = np.concatenate(times, axis=1)
    sim = np.concatenate(sims, axis=1)
    out: dict[str, Any] = {
        f"{prefix}_step_ms_median": _ms(np.median(both[0])),
        f"{prefix}_step_ms_p95": _ms(np.percentile(both[0], 95)),
        f"{prefix}_step_cpu_ms_median": _ms(np.median(both[1])),
        f"{prefix}_step_ms_median_per_repeat": [_ms(np.median(t[0])) for t in times],
        f"{prefix}_repeat_spread": _spread([float(np.median(t[0])) for t in times]),
        f"speedup_vs_{prefix}": round(float(np.median(both[0]) / np.median(sim[0])), 2),
        f"speedup_vs_{prefix}_cpu": round(float(np.median(both[1]) / np.median(sim[1])), 2),
    }
    if len(times) == len(sims) > 1:
        out[f"speedup_vs_{prefix}_per_repeat"] = [
            round(float(np.median(t[0]) / np.median(m[0])), 2) for t, m in zip(times, sims, strict=True)
        ]
    return out


def run_benchmark(
    sim_steps: int,
    irsim_steps: int,
    seed: int,
    repeats: int = 3,
    other_steps: int = 40,
    scenario_name: str = DEFAULT_SCENARIO,
    progress: Callable[[str], None] | None = None,
    aware: bool = True,
) -> dict[str, Any]:
    """Time both simulators on the scenario; the figures as a JSON-ready dict.

    ``repeats`` rounds, each ``sim_steps`` of ours then ``irsim_steps`` of IR-SIM like for
    like with the map as lines and as rectangles, interleaved so that a change of machine
    load hits all; the faster map form is the headline (``irsim_step_*``, named by
    ``irsim_map_form``). The other IR-SIM forms get ``other_steps`` once each.
    ``*_ms_*``: wall time per step; ``*_cpu_ms_*``: this process's CPU time. BLAS runs on
    one thread throughout (:func:`single_threaded`). With ``aware``, our step is also timed
    on :data:`AWARE_CROWD` (``sim_step_ms_*_8_aware``).
    """
    say = progress if progress is not None else (lambda _msg: None)
    scenario = bench_scenario(scenario_name)
    cfg = SimConfig()
    beams = [s.laser.num_beams for s in cfg.rig.scanners]
    result: dict[str, Any] = {
        "scene": {
            "scenario": scenario.name,
            "scenario_file": str(scenario.source),
            "map": scenario.map_path.name,
            "map_cells": [scenario.grid.width, scenario.grid.height],
            "resolution_m": scenario.grid.resolution_m,
            "people": 1 + len(scenario.others),
            "seats": [s.seat_id for s in scenario.seats],
            "scanners": [s.name for s in cfg.rig.scanners],
            "beams_per_step": int(sum(beams)),
            "robot_policy": "ground-truth follower",
            "sim_steps_timed": sim_steps,
            "repeats": repeats,
        }
    }
    have_irsim = irsim_available()
    sims: list[FloatArray] = []
    irsim: dict[str, list[FloatArray]] = {form: [] for form in LIKE_FOR_LIKE_FORMS}
    with tempfile.TemporaryDirectory() as tmp, single_threaded():
        replays: dict[str, IrsimReplay] = {}
        recording = None
        if have_irsim:
            recording = record_episode(scenario, sim_steps, seed, cfg)
            replays = {f: IrsimReplay(scenario, recording, cfg, f, True, Path(tmp)) for f in LIKE_FOR_LIKE_FORMS}
        for r in range(repeats):
            say(f"repeat {r + 1}/{repeats}: this simulator, {sim_steps} steps")
            sims.append(time_sim_steps(scenario, sim_steps, seed, cfg))
            for form, replay in replays.items():
                say(f"repeat {r + 1}/{repeats}: IR-SIM like for like, map as {form}, {irsim_steps} steps")
                irsim[form].append(replay.time_steps(irsim_steps))
        for replay in replays.values():
            replay.close()
        sim = np.concatenate(sims, axis=1)
        crowd = None
        if aware:
            say(f"this simulator with 8 robot-aware people, {sim_steps} steps")
            crowd = time_sim_steps(aware_crowd_scenario(Path(tmp)), sim_steps, seed, cfg)
            result["aware_scene"] = {
                "scenario": "{}:{} seed {}".format(*AWARE_CROWD),
                "people": 8,
                "scanners": len(cfg.rig.scanners),
                "what": "every person robot-aware (social force against the robot, each other and the walls)",
            }
        result.update(
            {
                "sim_step_ms_median": _ms(np.median(sim[0])),
                "sim_step_ms_p95": _ms(np.percentile(sim[0], 95)),
                "sim_step_cpu_ms_median": _ms(np.median(sim[1])),
                "sim_step_ms_median_per_repeat": [_ms(np.median(s[0])) for s in sims],
                "sim_repeat_spread": _spread([float(np.median(s[0])) for s in sims]),
            }
        )
        if crowd is not None:
            result["sim_step_ms_median_8_aware"] = _ms(np.median(crowd[0]))
            result["sim_step_ms_p95_8_aware"] = _ms(np.percentile(crowd[0], 95))
        if recording is None:
            result.update(
                {
                    "irsim_step_ms_median": None,
                    "speedup_vs_irsim": None,
                    "irsim_reason": "ir-sim is not installed (pip install ir-sim==2.12.0, the peers extra)",
                }
            )
            return result
        from importlib.metadata import version

        fastest = min(LIKE_FOR_LIKE_FORMS, key=lambda f: float(np.median(np.concatenate(irsim[f], axis=1)[0])))
        result.update(
            {
                "irsim_version": version("ir-sim"),
                "irsim_scene": (
                    "like for like (irsim_step_*): the map as the same boundary line segments as ours (linestrings) "
                    "or as its occupied cells merged into rectangles, whichever was faster (irsim_map_form; both "
                    "under irsim_lines_* and irsim_rectangles_*), the seats' legs (circles), boards and backrests "
                    "(polygons), each person's two legs (circles) and torso (24-gon) set every step to our recorded "
                    "episode (step_mode external), the same rig (one lidar2d per scanner, same mounts, 1081 beams, "
                    "270 deg, 0.01 m noise); IR-SIM has no heights, so one world per scanner height holds what "
                    "that height sees, and a step is both worlds' env.step(). IR-SIM does not move the people, "
                    "drive the robot, integrate odometry or compute clearances in its step (our step does)"
                ),
                "irsim_steps_timed": irsim_steps,
                "irsim_map_form": fastest,
            }
        )
        result.update(
            {
                k.replace(f"irsim_{fastest}", "irsim"): v
                for k, v in _timing(irsim[fastest], sims, f"irsim_{fastest}").items()
            }
        )
        for form in LIKE_FOR_LIKE_FORMS:
            result.update(_timing(irsim[form], sims, f"irsim_{form}"))
        for key, (map_as, split) in OTHER_MODES.items():
            say(f"IR-SIM {key}, {other_steps} steps")
            other = IrsimReplay(scenario, recording, cfg, map_as, split, Path(tmp))
            result.update(_timing([other.time_steps(other_steps)], sims, key))
            other.close()
        result["irsim_other_modes"] = {
            "irsim_one_world": "one world, all four lidars, every obstacle seen by every lidar (legs behind torsos)",
            "irsim_image_map": "one world per height, the map as IR-SIM's occupancy-image obstacle_map",
            "steps_timed": other_steps,
        }
    return result


HEADLINE = ("sim_step_ms_median", "irsim_step_ms_median", "speedup_vs_irsim")
"""The figures :func:`run_benchmarks` gives over several scenarios (median, and the range)."""


def run_benchmarks(
    scenario_names: Sequence[str],
    sim_steps: int,
    irsim_steps: int,
    seed: int,
    repeats: int = 3,
    other_steps: int = 40,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """:func:`run_benchmark` on each scenario; one scenario's figures as they are.

    Several: ``per_scenario`` holds each one's figures (the robot-aware crowd timed once,
    with the first: its keys are top level), and each :data:`HEADLINE` figure is the median
    over the scenarios with its ``<key>_range`` ``[min, max]`` (None without IR-SIM).
    """
    if not scenario_names:
        raise ValueError("no scenario to time")
    if len(scenario_names) == 1:
        return run_benchmark(sim_steps, irsim_steps, seed, repeats, other_steps, scenario_names[0], progress)
    say = progress if progress is not None else (lambda _msg: None)
    runs: list[dict[str, Any]] = []
    for i, name in enumerate(scenario_names):
        label = Path(name).stem

        def tell(msg: str, label: str = label, i: int = i) -> None:
            say(f"scenario {i + 1}/{len(scenario_names)} {label}: {msg}")

        runs.append(run_benchmark(sim_steps, irsim_steps, seed, repeats, other_steps, name, tell, aware=i == 0))
    out: dict[str, Any] = {"scenarios": len(runs)}
    for key in HEADLINE:
        values = [r[key] for r in runs if r.get(key) is not None]
        out[key] = round(float(np.median(values)), 4) if values else None
        out[f"{key}_range"] = [min(values), max(values)] if values else None
    for key in ("aware_scene", "sim_step_ms_median_8_aware", "sim_step_ms_p95_8_aware"):
        out[key] = runs[0].pop(key)
    out["per_scenario"] = runs
    return out
