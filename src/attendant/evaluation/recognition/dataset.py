"""Recognition data from the simulator, through perception and tracking (Table I's data): generated and cached.

An *episode* is one random scene (:mod:`attendant.evaluation.recognition.scenes`) simulated at
``rate_hz`` until every subject has finished its script, recording per frame each
subject's ground truth and associated track
(:mod:`attendant.evaluation.recognition.episode_sim`, the records in
:mod:`attendant.evaluation.recognition.records`). *Encounters* come from the ground
truth (:mod:`attendant.evaluation.recognition.encounters`): a subject sitting on a seat,
or passing by one. A *sequence* in Table I is one encounter: one 5-frame window (sit:
ending during the sit-down motion; pass-by: ending at a random frame of the stretch).
Train and test encounters come from disjoint episodes, so no person's walk is in both.

Episodes are cached under ``$ATTENDANT_CACHE`` (default ``~/.cache/attendant``;
:mod:`attendant.evaluation.recognition.episode_cache`), keyed by the seed, the split,
the feature source, :data:`DATASET_VERSION`, a hash of the configuration and (pipeline)
a hash of the leg detector's model file.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from attendant import __version__
from attendant.evaluation.recognition.encounters import refresh_encounters
from attendant.evaluation.recognition.episode_cache import DATASET_VERSION, cache_dir, load_episodes, save_episodes
from attendant.evaluation.recognition.episode_sim import simulate_episode
from attendant.evaluation.recognition.records import (
    DatasetConfig,
    Encounter,
    EncounterKind,
    EpisodeRecord,
    FeatureSource,
)


def _episode_seed(seed: int, split: str, index: int) -> int:
    """The simulator seed of episode ``index`` of ``split`` ('train' or 'test') for the dataset seed ``seed``."""
    code = {"train": 1, "test": 2}[split]
    return int(np.random.SeedSequence([seed, code, index]).generate_state(1)[0])


def _run_one(args: tuple[int, DatasetConfig, FeatureSource]) -> EpisodeRecord:
    """:func:`simulate_episode` on one argument tuple (what the process pool maps)."""
    return simulate_episode(*args)


def generate_episodes(
    seed: int,
    split: str,
    n_sit: int,
    n_pass_by: int,
    cfg: DatasetConfig,
    source: FeatureSource,
    jobs: int,
    usable: Callable[[EpisodeRecord, Encounter], bool],
    progress: Callable[[str], None] | None = None,
    start: Sequence[EpisodeRecord] = (),
    checkpoint: Callable[[list[EpisodeRecord]], None] | None = None,
) -> list[EpisodeRecord]:
    """Simulate episodes (``jobs`` processes) until ``usable`` encounters reach both counts.

    Episode ``i`` of a split always has the same seed, so the result does not depend on
    ``jobs``; ``start`` holds episodes ``0 .. len(start) - 1`` already simulated.
    ``checkpoint`` is called with the episodes so far after every batch.
    """
    episodes = list(start)
    sits = sum(1 for e in episodes for c in e.encounters if c.kind is EncounterKind.SIT and usable(e, c))
    passes = sum(1 for e in episodes for c in e.encounters if c.kind is EncounterKind.PASS_BY and usable(e, c))
    index = len(episodes)
    if sits >= n_sit and passes >= n_pass_by:
        return episodes
    batch = max(4, 4 * jobs)
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    pool = ctx.Pool(jobs) if jobs > 1 else None
    try:
        while sits < n_sit or passes < n_pass_by:
            args = [(_episode_seed(seed, split, index + k), cfg, source) for k in range(batch)]
            index += batch
            results = pool.map(_run_one, args) if pool is not None else [_run_one(a) for a in args]
            for e in results:
                episodes.append(e)
                sits += sum(1 for c in e.encounters if c.kind is EncounterKind.SIT and usable(e, c))
                passes += sum(1 for c in e.encounters if c.kind is EncounterKind.PASS_BY and usable(e, c))
            if progress is not None:
                progress(f"{split}: {len(episodes)} episodes, {sits}/{n_sit} sit, {passes}/{n_pass_by} pass-by")
            if checkpoint is not None:
                checkpoint(episodes)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    return episodes


def episodes_cached(
    seed: int,
    split: str,
    n_sit: int,
    n_pass_by: int,
    cfg: DatasetConfig,
    source: FeatureSource,
    jobs: int,
    usable: Callable[[EpisodeRecord, Encounter], bool],
    progress: Callable[[str], None] | None = None,
) -> tuple[list[EpisodeRecord], Path]:
    """:func:`generate_episodes`, read from / written to the cache."""
    key = cfg.key()
    if source is FeatureSource.PIPELINE:
        from attendant.perception.detector import default_model_path

        key += "-" + hashlib.sha1(default_model_path().read_bytes()).hexdigest()[:8]
    name = f"episodes-{source.value}-{split}-s{seed}-{n_sit}x{n_pass_by}-v{DATASET_VERSION}-{__version__}-{key}.npz"
    path = cache_dir() / name
    cached: list[EpisodeRecord] = []
    if path.exists():
        try:
            # Encounters are recomputed from the recorded ground truth (cheap), so a change of
            # the labelling rules needs no new simulation.
            cached = [refresh_encounters(e, cfg) for e in load_episodes(path)]
        except (OSError, ValueError, KeyError) as exc:
            if progress is not None:
                progress(f"ignoring unreadable cache {path}: {exc}")
    episodes = generate_episodes(
        seed, split, n_sit, n_pass_by, cfg, source, jobs, usable, progress, cached, lambda e: save_episodes(path, e)
    )
    return episodes, path
