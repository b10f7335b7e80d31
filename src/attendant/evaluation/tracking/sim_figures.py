"""The simulated tracking figures of ``attendant eval tracking-sim``: episodes over scenarios and seeds.

Each scenario (and, when asked, its variant with crossing bystanders,
:func:`~attendant.evaluation.tracking.simulation.with_crossing_bystanders`) runs once per
seed (:func:`~attendant.evaluation.tracking.simulation.run_episode`); :func:`episode_figures`
pools the episodes into target lock, position and body-yaw figures.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attendant.evaluation.tracking.simulation import (
    EpisodeConfig,
    EpisodeResult,
    rig_detector,
    run_episode,
    with_crossing_bystanders,
)
from attendant.perception import LegDetectorConfig, PeopleDetector, load_detector
from attendant.perception.detector import default_model_path
from attendant.progress import Progress, no_progress
from attendant.world.scenario import load_scenario, resolve_scenario, shipped_scenarios


@dataclass(frozen=True)
class SimTrackingConfig:
    """Which episodes are run, and with which leg detector.

    Attributes:
        scenarios: scenario names or files (empty: the shipped ones).
        seeds: episodes per scenario and variant (seeds ``0 .. seeds - 1``).
        crossing: also run each scenario with crossing bystanders added.
        detector: the leg detector's settings (its threshold).
        model: leg classifier file (``None``: the shipped one).
        episode: the settings of each episode.
    """

    scenarios: tuple[str, ...] = ()
    seeds: int = 1
    crossing: bool = True
    detector: LegDetectorConfig = field(default_factory=LegDetectorConfig)
    model: Path | None = None
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)


def _rmse(errors_m: Sequence[float] | np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(errors_m))))


def episode_figures(episodes: Sequence[EpisodeResult]) -> dict[str, Any]:
    """The pooled and per-episode figures of ``episodes`` (JSON-ready).

    Pooled: episodes, scored frames, the share of them with the target kept, lost frames,
    reacquisitions, walking frames scored, position RMSE (m) and median body-yaw error
    (deg) over the walking frames; ``per_episode``: scenario, seed, kept share, position RMSE
    (m) and median yaw error (deg). A figure without frames to compute it from is ``None``.
    """
    pos = np.concatenate([np.asarray(e.position_errors_m) for e in episodes]) if episodes else np.zeros(0)
    yaw = np.degrees(np.concatenate([np.asarray(e.yaw_errors_rad) for e in episodes])) if episodes else np.zeros(0)
    frames = sum(e.frames for e in episodes)
    return {
        "episodes": len(episodes),
        "frames": frames,
        "target_kept_fraction": sum(e.kept_frames for e in episodes) / frames if frames else None,
        "lost_frames": sum(e.lost_frames for e in episodes),
        "reacquisitions": sum(e.reacquisitions for e in episodes),
        "walking_frames_scored": int(pos.size),
        "position_rmse_m": _rmse(pos) if pos.size else None,
        "yaw_median_error_deg": float(np.median(yaw)) if yaw.size else None,
        "per_episode": [
            {
                "scenario": e.scenario,
                "seed": e.seed,
                "kept_fraction": e.kept_frames / e.frames if e.frames else None,
                "position_rmse_m": _rmse(e.position_errors_m) if e.position_errors_m else None,
                "yaw_median_error_deg": float(np.degrees(np.median(e.yaw_errors_rad))) if e.yaw_errors_rad else None,
            }
            for e in episodes
        ],
    }


def sim_tracking_figures(
    config: SimTrackingConfig, progress: Callable[[str], None], steps: Progress = no_progress
) -> dict[str, Any]:
    """Run the episodes of ``config`` and pool them (:func:`episode_figures`).

    Scenarios are loaded one after the other, each just before its episodes;
    ``progress`` hears ``"<scenario> seed <seed> ..."`` before each episode, and ``steps``
    counts the episodes (scenarios x variants x seeds).
    """
    legs = load_detector(config.model or default_model_path(), config.detector)
    detect = rig_detector(PeopleDetector(legs))
    names = config.scenarios or tuple(p.stem for p in shipped_scenarios())
    total = len(names) * (2 if config.crossing else 1) * config.seeds
    episodes: list[EpisodeResult] = []
    steps(0, total, "")
    for name in names:
        base = load_scenario(resolve_scenario(name))
        variants = [base, with_crossing_bystanders(base)] if config.crossing else [base]
        for scenario in variants:
            for seed in range(config.seeds):
                progress(f"{scenario.name} seed {seed} ...")
                steps(len(episodes), total, f"{scenario.name} seed {seed}")
                episodes.append(run_episode(scenario, detect, seed, config.episode))
                steps(len(episodes), total, f"{scenario.name} seed {seed}")
    return episode_figures(episodes)
