"""The recognition experiment's labelled sequences: one subject's features over an episode, and windows of them.

A sequence is one encounter and one window ``(T, 3)`` of its subject's features
(``T = window.n_frames`` frames ``window.period_s`` apart) ending in the encounter's
stretch: sit, during the sitting-down behaviour; pass-by, at a random frame of it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.records import (
    TRACK_COASTING,
    TRACK_MEASURED,
    Encounter,
    EncounterKind,
    EpisodeRecord,
    FeatureSource,
)
from attendant.experiments.recognition_config import RecognitionExperimentConfig
from attendant.recognition.features import FeatureConfig, features_from_arrays
from attendant.recognition.online import WindowConfig
from attendant.types import FloatArray


@dataclass(frozen=True, eq=False)
class SubjectFrames:
    """One subject's features over an episode.

    Attributes:
        stamps_s: ``(N,)``; features: ``(N, 3)``; measured: ``(N,)`` the frame has a
            measured (not coasting) target; usable: ``(N,)`` finite and measured within
            ``max_coast_s``; coasting: ``(N,)``; seat_index: ``(N,)`` nearest seat.
    """

    stamps_s: FloatArray
    features: FloatArray
    measured: NDArray[np.bool_]
    usable: NDArray[np.bool_]
    coasting: NDArray[np.bool_]
    seat_index: NDArray[np.int64]


def subject_frames(
    record: EpisodeRecord, subject: int, source: FeatureSource, features: FeatureConfig, max_coast_s: float
) -> SubjectFrames:
    """The features of one subject, from its track or from the ground truth."""
    if source is FeatureSource.TRUTH:
        xy, vel, yaw = record.truth_xy_m[subject], record.truth_vel_mps[subject], record.truth_yaw_rad[subject]
        measured = np.ones(record.stamps_s.shape[0], dtype=bool)
        coasting = np.zeros_like(measured)
    else:
        xy, vel, yaw = record.track_xy_m[subject], record.track_vel_mps[subject], record.track_yaw_rad[subject]
        measured = record.track_status[subject] == TRACK_MEASURED
        coasting = record.track_status[subject] == TRACK_COASTING
    feats, nearest = features_from_arrays(xy, vel, yaw, record.seats, features)
    finite = np.all(np.isfinite(feats), axis=1)
    t = record.stamps_s
    last = np.where(measured & finite, t, -np.inf)
    last = np.maximum.accumulate(last)
    usable = finite & (t - last <= max_coast_s)
    return SubjectFrames(t, feats, measured & finite, usable, coasting, nearest)


def window_at(frames: SubjectFrames, end: int, stride: int, n_frames: int) -> FloatArray | None:
    """The window ``(n_frames, 3)`` ending at frame ``end`` (every ``stride``-th frame), None if unusable."""
    idx = end - stride * np.arange(n_frames - 1, -1, -1)
    if idx[0] < 0 or end >= frames.stamps_s.shape[0] or not np.all(frames.usable[idx]):
        return None
    return frames.features[idx]


@dataclass(frozen=True)
class LabelledSequence:
    """One labelled sequence: the episode, the encounter and its window ``(T, 3)``."""

    episode: int
    encounter: Encounter
    window: FloatArray


def _candidate_ends(
    record: EpisodeRecord, enc: Encounter, cfg: RecognitionExperimentConfig, rng: np.random.Generator
) -> NDArray[np.int64]:
    """Window end frames for an encounter, in the order they are tried."""
    t = record.stamps_s
    if enc.kind is EncounterKind.SIT:
        lo = int(np.searchsorted(t, min(enc.start_s + cfg.sit_from_arrival_s, enc.event_s)))
        hi = int(np.searchsorted(t, enc.event_s + cfg.sit_after_s, side="right"))
    else:
        lo = int(np.searchsorted(t, enc.start_s))
        hi = int(np.searchsorted(t, enc.end_s, side="right"))
    hi = min(max(hi, lo + 1), t.shape[0])
    return np.asarray(rng.permutation(np.arange(lo, hi)), dtype=np.int64)


def select_sequences(
    episodes: Sequence[EpisodeRecord],
    counts: tuple[int, int],
    cfg: RecognitionExperimentConfig,
    rng: np.random.Generator,
) -> tuple[list[LabelledSequence], dict[str, int]]:
    """The first ``counts = (sit, pass_by)`` encounters with a usable window, in episode order."""
    stride = stride_frames(episodes, cfg.window)
    want = {EncounterKind.SIT: counts[0], EncounterKind.PASS_BY: counts[1]}
    got = {EncounterKind.SIT: 0, EncounterKind.PASS_BY: 0}
    skipped = {EncounterKind.SIT: 0, EncounterKind.PASS_BY: 0}
    out: list[LabelledSequence] = []
    max_coast = cfg.machine.recognizer.max_coast_s
    for i, record in enumerate(episodes):
        cache: dict[int, SubjectFrames] = {}
        for enc in record.encounters:
            if got[enc.kind] >= want[enc.kind]:
                continue
            if enc.subject not in cache:
                cache[enc.subject] = subject_frames(record, enc.subject, cfg.source, cfg.features, max_coast)
            frames = cache[enc.subject]
            window = None
            for end in _candidate_ends(record, enc, cfg, rng)[:20]:
                window = window_at(frames, int(end), stride, cfg.window.n_frames)
                if window is not None:
                    break
            if window is None:
                skipped[enc.kind] += 1
                continue
            out.append(LabelledSequence(i, enc, window))
            got[enc.kind] += 1
    if got[EncounterKind.SIT] < want[EncounterKind.SIT] or got[EncounterKind.PASS_BY] < want[EncounterKind.PASS_BY]:
        raise ValueError(f"not enough usable encounters: got {got}, need {want}")
    return out, {"sit_skipped": skipped[EncounterKind.SIT], "pass_by_skipped": skipped[EncounterKind.PASS_BY]}


def stride_frames(episodes: Sequence[EpisodeRecord], window: WindowConfig) -> int:
    """Frames between window samples at the episodes' frame rate."""
    dt = float(np.median(np.diff(episodes[0].stamps_s)))
    return max(1, round(window.period_s / dt))


def windows_and_labels(sequences: Sequence[LabelledSequence]) -> tuple[FloatArray, NDArray[np.str_]]:
    """The sequences' windows ``(S, T, 3)`` and labels ``(S,)`` (the encounter kinds' values)."""
    x = np.stack([s.window for s in sequences])
    y = np.array([s.encounter.kind.value for s in sequences])
    return x, y
