"""Sit and pass-by encounters, found in an episode's ground truth.

A ``sit`` is the moment a subject's hips reach a seat (the simulator's SITTING onset);
a ``pass_by`` is a stretch of at least ``min_pass_s`` during which a subject is within
``pass_radius_m`` of a seat's front-centre without sitting on it (pauses next to the seat
included), and leaving it again before the episode ends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.records import (
    STATE_CODES,
    DatasetConfig,
    Encounter,
    EncounterKind,
    EpisodeRecord,
)
from attendant.types import FloatArray, HumanState
from attendant.world.furniture import Seat


def runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``[start, end)`` index pairs of the True runs of a 1-D mask."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


def subject_encounters(
    t: FloatArray,
    state: NDArray[np.int64],
    xy: FloatArray,
    seats: Sequence[Seat],
    subject: int,
    pass_radius_m: float,
    min_pass_s: float,
) -> list[Encounter]:
    """One subject's sit and pass-by encounters from its true states ``(N,)`` and positions ``(N, 2)`` at ``t`` ``(N,)``."""
    from attendant.recognition.features import seat_geometry

    dt = float(np.median(np.diff(t))) if t.shape[0] > 1 else 0.025
    fronts, _ = seat_geometry(seats)
    sitting = STATE_CODES.index(HumanState.SITTING)
    walking = STATE_CODES.index(HumanState.WALKING)
    out: list[Encounter] = []
    dist = np.hypot(xy[:, None, 0] - fronts[None, :, 0], xy[:, None, 1] - fronts[None, :, 1])  # (N, S)
    busy = np.zeros(t.shape[0], dtype=bool)
    sat_on: set[int] = set()
    for a, b in runs(state == sitting):
        if a == 0:
            continue
        seat_index = int(np.argmin(dist[a]))
        sat_on.add(seat_index)
        walked = np.flatnonzero(state[:a] == walking)
        arrive = int(walked[-1]) + 1 if walked.size else 0
        leave_s = float(t[b]) if b < t.shape[0] else math.nan
        out.append(
            Encounter(subject, seat_index, EncounterKind.SIT, float(t[arrive]), float(t[a]), float(t[a]), leave_s)
        )
        lo = max(0, arrive - round(1.0 / dt))
        hi = min(t.shape[0], b + round(3.0 / dt))
        busy[lo:hi] = True
    for k in range(len(seats)):
        if k in sat_on:
            continue
        for a, b in runs((dist[:, k] < pass_radius_m) & ~busy):
            # Only completed stretches: one still open at the end of the episode may be
            # a walk to this seat that the time limit cut before the person sat down.
            if (b - a) * dt < min_pass_s or b >= t.shape[0]:
                continue
            closest = a + int(np.argmin(dist[a:b, k]))
            out.append(Encounter(subject, k, EncounterKind.PASS_BY, float(t[a]), float(t[b - 1]), float(t[closest])))
    return out


def find_encounters(record: EpisodeRecord, cfg: DatasetConfig) -> tuple[Encounter, ...]:
    """Sit and pass-by encounters of every subject, from the ground truth."""
    out: list[Encounter] = []
    for p in range(record.num_subjects):
        out += subject_encounters(
            record.stamps_s,
            record.truth_state[p],
            record.truth_xy_m[p],
            record.seats,
            p,
            cfg.pass_radius_m,
            cfg.min_pass_s,
        )
    return tuple(sorted(out, key=lambda e: (e.start_s, e.subject)))


def refresh_encounters(record: EpisodeRecord, cfg: DatasetConfig) -> EpisodeRecord:
    """``record`` with its encounters found again by :func:`find_encounters`."""
    return EpisodeRecord(**{**record.__dict__, "encounters": find_encounters(record, cfg)})
