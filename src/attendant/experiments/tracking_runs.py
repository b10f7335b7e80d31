"""``eval tracking-sim`` on an :class:`~attendant.experiments.engine.Engine`: its episodes as independent jobs.

The same episodes as :func:`~attendant.evaluation.tracking.sim_figures.sim_tracking_figures`, in
the same order and with the same seeds, each one a job (the scenario, its seed, the detector's
settings); each worker loads the leg detector once. Episodes are deterministic by seed, so the
pooled figures are those of the sequential run whatever runs them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from attendant.evaluation.tracking.sim_figures import SimTrackingConfig, episode_figures
from attendant.evaluation.tracking.simulation import (
    EpisodeConfig,
    EpisodeResult,
    RigDetectFn,
    rig_detector,
    run_episode,
    with_crossing_bystanders,
)
from attendant.experiments.engine import Engine
from attendant.perception import LegDetectorConfig, PeopleDetector, load_detector
from attendant.perception.detector import default_model_path
from attendant.progress import Progress, no_progress
from attendant.world.scenario import Scenario, load_scenario, resolve_scenario, shipped_scenarios


@dataclass(frozen=True)
class _Episode:
    index: int
    scenario: Scenario
    seed: int
    model: Path
    detector: LegDetectorConfig
    episode: EpisodeConfig


@cache
def _detect(model: Path, detector: LegDetectorConfig) -> RigDetectFn:
    """The rig detector of a model file and settings, made once per process."""
    return rig_detector(PeopleDetector(load_detector(model, detector)))


def _run(job: _Episode) -> tuple[int, EpisodeResult]:
    return job.index, run_episode(job.scenario, _detect(job.model, job.detector), job.seed, job.episode)


def episodes(config: SimTrackingConfig) -> list[_Episode]:
    """Every episode of ``config`` in the sequential run's order: scenario, then variant, then seed."""
    names = config.scenarios or tuple(p.stem for p in shipped_scenarios())
    model = config.model or default_model_path()
    jobs: list[_Episode] = []
    for name in names:
        base = load_scenario(resolve_scenario(name))
        for scenario in [base, with_crossing_bystanders(base)] if config.crossing else [base]:
            for seed in range(config.seeds):
                jobs.append(_Episode(len(jobs), scenario, seed, model, config.detector, config.episode))
    return jobs


def sim_tracking_figures_on(config: SimTrackingConfig, engine: Engine, steps: Progress = no_progress) -> dict[str, Any]:
    """The figures of ``config``'s episodes run on ``engine`` (:func:`episode_figures`, with the engine noted)."""
    jobs = episodes(config)
    if engine.inherits:
        _detect(config.model or default_model_path(), config.detector)  # loaded once, before any fork
    done: dict[int, EpisodeResult] = {}
    steps(0, len(jobs), "")
    for index, result in engine.map_unordered(_run, jobs):
        done.setdefault(index, result)
        steps(len(done), len(jobs), f"{result.scenario} seed {result.seed}")
    figures = episode_figures([done[i] for i in range(len(jobs))])
    figures["engine"] = engine.description
    return figures
