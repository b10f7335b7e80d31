"""The hard benchmark's episodes, simulated in parallel and cached per family and split.

A cache file ``hard-<family>-<split>-v<HARD_DATASET_VERSION>-<attendant version>-<key>.npz`` under
:func:`~attendant.evaluation.recognition.episode_cache.cache_dir` holds any number of episodes of one
family and split, each stamped with a digest of the scenario it was simulated from: a seed whose
scenario draws differently now (a family changed) is simulated again, and new seeds are added. The
key hashes the leg detector's model file, the simulation rate and the scenario generator's version.
The files hold numbers and strings only (loadable without pickle).
"""

from __future__ import annotations

import hashlib
import multiprocessing
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from attendant import __version__
from attendant.evaluation.recognition.episode_cache import cache_dir, seats_from_array, seats_to_array
from attendant.evaluation.recognition.hard_episodes import HardEpisode, simulate_hard_episode

HARD_DATASET_VERSION = 1
"""Bump when the hard episodes' simulation or recording changes: it keys the cache."""

_ARRAYS = (
    "stamps_s",
    "truth_xy_m",
    "truth_vel_mps",
    "truth_yaw_rad",
    "truth_state",
    "track_xy_m",
    "track_vel_mps",
    "track_yaw_rad",
    "track_status",
    "on_target",
    "robot_xy_m",
    "scan",
    "rise_seat",
)


def scenario_digest(family_name: str, split: str, seed: int) -> str:
    """A short hash of the scenario ``family_name`` draws for ``seed`` of ``split`` (its map, seats and people)."""
    from attendant.scenarios.generate import generate

    d = generate(family_name, split, seed).draft
    text = repr((d.seats, d.robot_start, d.target, d.others, d.duration_s)).encode()
    return hashlib.sha1(text + np.packbits(d.canvas.occupied).tobytes()).hexdigest()[:12]


def cache_path(family_name: str, split: str, rate_hz: float) -> Path:
    """The cache file of one family and split (see the module docstring)."""
    from attendant.perception.detector import default_model_path
    from attendant.scenarios.generate import GENERATOR_VERSION

    parts = f"{hashlib.sha1(default_model_path().read_bytes()).hexdigest()}-{rate_hz}-{GENERATOR_VERSION}"
    key = hashlib.sha1(parts.encode()).hexdigest()[:10]
    return cache_dir() / f"hard-{family_name}-{split}-v{HARD_DATASET_VERSION}-{__version__}-{key}.npz"


def save_hard(path: Path, episodes: Sequence[HardEpisode], digests: Sequence[str]) -> None:
    """Write episodes with their scenario digests to one ``.npz`` (atomically)."""
    arrays: dict[str, Any] = {"version": np.array([HARD_DATASET_VERSION]), "count": np.array([len(episodes)])}
    for i, (e, digest) in enumerate(zip(episodes, digests, strict=True)):
        arrays[f"{i}/meta"] = np.array([e.family, e.split, str(e.seed), digest])
        arrays[f"{i}/seats"] = seats_to_array(e.seats)
        arrays[f"{i}/seat_ids"] = np.array([s.seat_id for s in e.seats], dtype=str)
        for name in _ARRAYS:
            arrays[f"{i}/{name}"] = getattr(e, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)


def load_hard(path: Path) -> list[tuple[HardEpisode, str]]:
    """Read :func:`save_hard` output: episodes and their digests; ValueError for another version."""
    with np.load(path, allow_pickle=False) as z:
        if int(z["version"][0]) != HARD_DATASET_VERSION:
            raise ValueError(f"{path}: hard dataset version {int(z['version'][0])}, expected {HARD_DATASET_VERSION}")
        out = []
        for i in range(int(z["count"][0])):
            family, split, seed, digest = (str(v) for v in z[f"{i}/meta"])
            seats = seats_from_array(z[f"{i}/seats"], [str(v) for v in z[f"{i}/seat_ids"]])
            fields = {name: z[f"{i}/{name}"] for name in _ARRAYS}
            out.append((HardEpisode(family, split, int(seed), seats, **fields), digest))
    return out


def _simulate(args: tuple[str, str, int, float]) -> HardEpisode:
    """:func:`simulate_hard_episode` on one argument tuple (what the process pool maps)."""
    return simulate_hard_episode(*args)


def hard_episodes(
    family_name: str,
    split: str,
    seeds: Sequence[int],
    jobs: int,
    rate_hz: float = 10.0,
    progress: Callable[[str], None] | None = None,
) -> list[HardEpisode]:
    """The episodes of ``seeds`` (in that order), from the cache or simulated (``jobs`` processes) and cached."""
    path = cache_path(family_name, split, rate_hz)
    digests = {s: scenario_digest(family_name, split, s) for s in seeds}
    known: dict[int, tuple[HardEpisode, str]] = {}
    if path.exists():
        try:
            known = {e.seed: (e, d) for e, d in load_hard(path)}
        except (OSError, ValueError, KeyError) as exc:
            if progress is not None:
                progress(f"ignoring unreadable cache {path}: {exc}")
    missing = [s for s in seeds if s not in known or known[s][1] != digests[s]]
    if missing:
        if progress is not None:
            progress(f"{family_name}:{split}: simulating {len(missing)} of {len(seeds)} episodes")
        args = [(family_name, split, s, rate_hz) for s in missing]
        if jobs > 1:
            ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
            with ctx.Pool(jobs) as pool:
                made = pool.map(_simulate, args)
        else:
            made = [_simulate(a) for a in args]
        for e in made:
            known[e.seed] = (e, digests[e.seed])
        kept = sorted(known.values(), key=lambda pair: pair[0].seed)
        save_hard(path, [e for e, _ in kept], [d for _, d in kept])
    return [known[s][0] for s in seeds]
