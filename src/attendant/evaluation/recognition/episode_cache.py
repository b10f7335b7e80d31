"""The recognition episodes' cache: where it lives and its file format (``.npz``, numbers only).

The cache lives under ``$ATTENDANT_CACHE`` (default ``~/.cache/attendant``), in a
``recognition`` subfolder. A file holds the episodes of one split, stamped with
:data:`DATASET_VERSION`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.records import Encounter, EncounterKind, EpisodeRecord
from attendant.types import Pose2D
from attendant.world.furniture import Seat, SeatKind

DATASET_VERSION = 1
"""Bump when the scenes, the simulation or the recording change: it keys the cache."""


def cache_dir() -> Path:
    """``$ATTENDANT_CACHE`` or ``~/.cache/attendant``, with a ``recognition`` subfolder."""
    root = Path(os.environ.get("ATTENDANT_CACHE", str(Path.home() / ".cache" / "attendant")))
    return root / "recognition"


_KINDS = (SeatKind.CHAIR, SeatKind.BENCH)
_ENC = (EncounterKind.SIT, EncounterKind.PASS_BY)


def seats_to_array(seats: Sequence[Seat]) -> NDArray[np.float64]:
    """Seats as rows ``(S, 7)``: kind, x, y, yaw, width, depth, backrest height (m, rad)."""
    return np.array(
        [
            [_KINDS.index(s.kind), s.pose.x_m, s.pose.y_m, s.pose.yaw_rad, s.width_m, s.depth_m, s.backrest_height_m]
            for s in seats
        ],
        dtype=np.float64,
    ).reshape(-1, 7)


def seats_from_array(rows: NDArray[np.float64], ids: Sequence[str] | None = None) -> tuple[Seat, ...]:
    """:func:`seats_to_array`'s rows back to seats, named ``ids`` (default ``seat1``, ``seat2``, ...)."""
    names = list(ids) if ids is not None else [f"seat{j + 1}" for j in range(rows.shape[0])]
    return tuple(
        Seat(names[j], _KINDS[int(r[0])], Pose2D(r[1], r[2], r[3]), width_m=r[4], depth_m=r[5], backrest_height_m=r[6])
        for j, r in enumerate(rows)
    )


def save_episodes(path: Path, episodes: Sequence[EpisodeRecord]) -> None:
    """Write episodes to one ``.npz`` (numbers only, loadable without pickle)."""
    arrays: dict[str, Any] = {"version": np.array([DATASET_VERSION]), "count": np.array([len(episodes)])}
    for i, e in enumerate(episodes):
        arrays[f"{i}/seed"] = np.array([e.seed])
        arrays[f"{i}/seats"] = seats_to_array(e.seats)
        arrays[f"{i}/encounters"] = np.array(
            [
                [c.subject, c.seat_index, _ENC.index(c.kind), c.start_s, c.end_s, c.event_s, c.leave_s]
                for c in e.encounters
            ]
        ).reshape(-1, 7)
        for name in (
            "stamps_s",
            "truth_xy_m",
            "truth_vel_mps",
            "truth_yaw_rad",
            "truth_state",
            "track_xy_m",
            "track_vel_mps",
            "track_yaw_rad",
            "track_status",
        ):
            arrays[f"{i}/{name}"] = getattr(e, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)


def load_episodes(path: Path) -> list[EpisodeRecord]:
    """Read :func:`save_episodes` output; ValueError if it is from another dataset version."""
    with np.load(path, allow_pickle=False) as z:
        if int(z["version"][0]) != DATASET_VERSION:
            raise ValueError(f"{path}: dataset version {int(z['version'][0])}, expected {DATASET_VERSION}")
        out = []
        for i in range(int(z["count"][0])):
            seats = seats_from_array(z[f"{i}/seats"])
            encounters = tuple(
                Encounter(int(r[0]), int(r[1]), _ENC[int(r[2])], float(r[3]), float(r[4]), float(r[5]), float(r[6]))
                for r in z[f"{i}/encounters"]
            )
            out.append(
                EpisodeRecord(
                    seed=int(z[f"{i}/seed"][0]),
                    seats=seats,
                    stamps_s=z[f"{i}/stamps_s"],
                    truth_xy_m=z[f"{i}/truth_xy_m"],
                    truth_vel_mps=z[f"{i}/truth_vel_mps"],
                    truth_yaw_rad=z[f"{i}/truth_yaw_rad"],
                    truth_state=z[f"{i}/truth_state"],
                    track_xy_m=z[f"{i}/track_xy_m"],
                    track_vel_mps=z[f"{i}/track_vel_mps"],
                    track_yaw_rad=z[f"{i}/track_yaw_rad"],
                    track_status=z[f"{i}/track_status"],
                    encounters=encounters,
                )
            )
    return out
