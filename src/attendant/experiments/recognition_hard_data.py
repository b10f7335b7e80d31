"""The hard benchmark's data: episodes per split, the recogniser's input, labelled windows, Table I's sequences.

A split is every episode of its families and seeds, with each episode's frames as the
recogniser gets them (:func:`~attendant.evaluation.recognition.replay.episode_features`), its
true events and its sit and pass-by encounters. Windows are sampled from those frames by the
recogniser's own :class:`~attendant.recognition.online.WindowSampler`, so training and online
scoring see the same rows. A window is labelled ``sit`` when it ends during the sitting-down
behaviour (from ``sit_from_arrival_s`` after the arrival at the seat to ``sit_after_s`` after the
hips reach it), ``pass_by`` otherwise; windows ending just after the arrival or while seated, and
windows with a frame whose track is not on the target, are left out.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.encounters import subject_encounters
from attendant.evaluation.recognition.events import EventTruth, truth_events
from attendant.evaluation.recognition.hard_cache import hard_episodes
from attendant.evaluation.recognition.hard_episodes import HardEpisode
from attendant.evaluation.recognition.records import Encounter, EncounterKind
from attendant.evaluation.recognition.replay import episode_features
from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
from attendant.recognition.features import ALL_FEATURES, StateFeatures
from attendant.recognition.online import PASS_BY_LABEL, SIT_LABEL, RecognizerConfig, WindowSampler
from attendant.scenarios.families import SPLITS
from attendant.types import FloatArray

PASS_RADIUS_M = 2.0
"""A person this close to a seat's front-centre for ``MIN_PASS_S`` without sitting on it passes it (m)."""
MIN_PASS_S = 1.0
"""Shortest stretch near a seat that is a pass-by (s)."""


@dataclass(frozen=True, eq=False)
class Split:
    """One split's episodes, with each episode's recogniser input, true events and encounters."""

    name: str
    episodes: list[HardEpisode]
    frames: list[list[StateFeatures]]
    truths: list[EventTruth]
    encounters: list[list[Encounter]]

    def seeds(self) -> dict[str, list[int]]:
        """The seeds of each family in this split."""
        out: dict[str, list[int]] = {}
        for e in self.episodes:
            out.setdefault(e.family, []).append(e.seed)
        return out


def load_split(
    cfg: HardBenchmarkConfig,
    split: str,
    families: Sequence[str],
    count: int,
    progress: Callable[[str], None] | None,
    label: str | None = None,
) -> Split:
    """``count`` scenarios of each family from the first seed of ``split`` (cached episodes)."""
    first = SPLITS[split].first
    episodes: list[HardEpisode] = []
    for family in families:
        episodes += hard_episodes(family, split, range(first, first + count), cfg.jobs, progress=progress)
    frames = [episode_features(e, cfg.features) for e in episodes]
    truths = [truth_events(e.stamps_s, e.truth_state, np.hypot(*e.truth_vel_mps.T), cfg.events) for e in episodes]
    encounters = [
        subject_encounters(e.stamps_s, e.truth_state, e.truth_xy_m, e.seats, 0, PASS_RADIUS_M, MIN_PASS_S)
        for e in episodes
    ]
    return Split(label or split, episodes, frames, truths, encounters)


@dataclass(frozen=True, eq=False)
class Windows:
    """Labelled windows ``x`` ``(n, T, len(ALL_FEATURES))``, labels ``y`` ``(n,)``, their episodes and end times (s)."""

    x: FloatArray
    y: NDArray[np.str_]
    episode: NDArray[np.int64]
    end_s: FloatArray

    def columns(self, names: Sequence[str]) -> FloatArray:
        """The windows' columns ``names`` (in that order), shape ``(n, T, len(names))``."""
        return np.ascontiguousarray(self.x[:, :, [ALL_FEATURES.index(n) for n in names]])

    def take(self, rows: NDArray[np.int64]) -> Windows:
        """The windows ``rows``."""
        return Windows(self.x[rows], self.y[rows], self.episode[rows], self.end_s[rows])


def _label(end_s: float, sits: Sequence[Encounter], cfg: HardBenchmarkConfig) -> str | None:
    """``sit``, ``pass_by``, or None (not used) for a window ending at ``end_s`` (s)."""
    for enc in sits:
        arrive, seated = enc.start_s, enc.event_s
        leave = enc.leave_s if np.isfinite(enc.leave_s) else np.inf
        if arrive + cfg.sit_from_arrival_s <= end_s <= seated + cfg.sit_after_s:
            return SIT_LABEL
        if arrive - 0.2 < end_s < arrive + cfg.sit_from_arrival_s or seated + cfg.sit_after_s < end_s < leave:
            return None
    return PASS_BY_LABEL


def sample_windows(split: Split, cfg: HardBenchmarkConfig, recognizer: RecognizerConfig) -> Windows:
    """Every complete window of every episode whose frames are all on the target, labelled (see the module docstring)."""
    xs: list[FloatArray] = []
    ys: list[str] = []
    eps: list[int] = []
    ends: list[float] = []
    for k, (episode, frames) in enumerate(zip(split.episodes, split.frames, strict=True)):
        sits = [e for e in split.encounters[k] if e.kind is EncounterKind.SIT]
        sampler = WindowSampler(recognizer)
        taken: deque[int] = deque(maxlen=recognizer.window.n_frames)
        for i, f in enumerate(frames):
            sampled = sampler.sample(f)
            if sampled is None:
                continue
            rows, complete = sampled
            if rows.shape[0] == 1:
                taken.clear()
            taken.append(i)
            if not complete or not bool(np.all(episode.on_target[list(taken)])):
                continue
            label = _label(f.stamp_s, sits, cfg)
            if label is not None:
                xs.append(rows)
                ys.append(label)
                eps.append(k)
                ends.append(f.stamp_s)
    width = len(ALL_FEATURES)
    x = np.stack(xs) if xs else np.zeros((0, recognizer.window.n_frames, width))
    return Windows(x, np.array(ys, dtype=str), np.array(eps, dtype=np.int64), np.array(ends, dtype=np.float64))


def training_subset(windows: Windows, cap: int, rng: np.random.Generator) -> Windows:
    """At most ``cap`` windows: every sit window (up to ``cap // 2``, evenly spaced), then pass-by windows.

    Three quarters of the pass-by windows are those whose last frame is nearest a seat (the hard
    negatives: slowing, stopping or turning near one), the rest drawn at random from the others.
    """
    sit = np.flatnonzero(windows.y == SIT_LABEL)
    if sit.size > cap // 2:
        sit = sit[np.linspace(0, sit.size - 1, cap // 2).round().astype(np.int64)]
    other = np.flatnonzero(windows.y != SIT_LABEL)
    budget = cap - sit.size
    if other.size > budget:
        distance = windows.columns(["seat_distance_m"])[other, -1, 0]
        order = other[np.argsort(distance, kind="stable")]
        near = (3 * budget) // 4
        rest = rng.choice(order[near:], budget - near, replace=False)
        other = np.concatenate([order[:near], rest])
    return windows.take(np.sort(np.concatenate([sit, other])))


def encounter_windows(split: Split, windows: Windows, rng: np.random.Generator) -> tuple[Windows, dict[str, int]]:
    """Table I's sequences: one window per sit and pass-by encounter (a random one of its own), and how many had none.

    A sit's window ends during its sitting-down behaviour (a ``sit`` window of its episode
    between the arrival and the hips reaching the seat, plus ``sit_after_s``); a pass-by's
    ends within its stretch. An encounter with no such window (the target was lost or swapped
    around it) is counted as skipped.
    """
    rows: list[int] = []
    skipped = {"sit_skipped": 0, "pass_by_skipped": 0}
    for k, encounters in enumerate(split.encounters):
        mine = np.flatnonzero(windows.episode == k)
        for enc in encounters:
            end = windows.end_s[mine]
            if enc.kind is EncounterKind.SIT:
                inside = (end >= enc.start_s) & (end <= enc.event_s + 1.0) & (windows.y[mine] == SIT_LABEL)
            else:
                inside = (end >= enc.start_s) & (end <= enc.end_s) & (windows.y[mine] == PASS_BY_LABEL)
            options = mine[inside]
            if options.size:
                rows.append(int(rng.choice(options)))
            else:
                skipped["sit_skipped" if enc.kind is EncounterKind.SIT else "pass_by_skipped"] += 1
    return windows.take(np.array(rows, dtype=np.int64)), skipped
