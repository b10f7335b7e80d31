"""``train detector``'s simulated scans on an :class:`~attendant.experiments.engine.Engine`: one job per episode.

The episodes are planned first (:func:`~attendant.evaluation.perception.sim_data.episode_plan`:
each one's scenario, seed, following distance and frame count, drawn in the sequential order),
then simulated anywhere, each returning its shin scans with their true legs; put back in the
plan's order, cut at ``scans`` and labelled here, they are the sequential run's clusters exactly.
"""

from __future__ import annotations

from typing import Any

from attendant.evaluation.perception.dataset import ClusterSet, LabellingConfig
from attendant.evaluation.perception.sim_data import (
    SimDataConfig,
    SimEpisode,
    episode_frames,
    episode_plan,
    label_pairs,
    shin_pairs,
)
from attendant.experiments.engine import Engine


def _episode_pairs(job: tuple[int, SimEpisode, int, float]) -> tuple[int, list[Any]]:
    index, episode, stride, max_height_m = job
    frames = episode_frames(episode, stride)
    return index, shin_pairs(frames, None, max_height_m)  # every shin scan of the episode


def simulated_clusters_on(
    config: SimDataConfig, labelling: LabellingConfig, engine: Engine, leg_scan_max_height_m: float = 0.6
) -> ClusterSet:
    """:func:`~attendant.evaluation.perception.sim_data.simulated_clusters`, its episodes run on ``engine``."""
    plan = episode_plan(config, max(1, config.scans // 2))
    jobs = [(i, episode, config.stride_steps, leg_scan_max_height_m) for i, episode in enumerate(plan)]
    done: dict[int, list[Any]] = {}
    for index, pairs in engine.map_unordered(_episode_pairs, jobs):
        done.setdefault(index, pairs)
    pairs = [pair for i in range(len(plan)) for pair in done[i]][: config.scans]
    return label_pairs(pairs, labelling)
