"""The tracker's state as a table of ``T`` tracks held in parallel arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.tracking.motion import STATE_DIM
from attendant.types import FloatArray, Pose2D, wrap_angles

IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class TrackTable:
    """``T`` tracks: UKF means and covariances plus bookkeeping.

    Attributes:
        x: ``(T, 5)`` states ``[x_m, y_m, vx_mps, vy_mps, yaw_rad]`` in the fixed frame.
        p: ``(T, 5, 5)`` covariances.
        track_id: ``(T,)`` unique ids, never reused.
        hits: ``(T,)`` number of updates with a measurement.
        misses: ``(T,)`` consecutive scans without a measurement.
        born_s, last_hit_s: ``(T,)`` stamps (s) of creation and of the last measurement.
        confirmed: ``(T,)`` confirmed (reported) tracks; the others are tentative.
        log_odds: ``(T,)`` existence log-odds (see :mod:`attendant.tracking.existence`).
    """

    x: FloatArray
    p: FloatArray
    track_id: IntArray
    hits: IntArray
    misses: IntArray
    born_s: FloatArray
    last_hit_s: FloatArray
    confirmed: BoolArray
    log_odds: FloatArray

    @staticmethod
    def empty() -> TrackTable:
        """A table with no track."""
        return TrackTable(
            x=np.zeros((0, STATE_DIM)),
            p=np.zeros((0, STATE_DIM, STATE_DIM)),
            track_id=np.zeros(0, dtype=np.int64),
            hits=np.zeros(0, dtype=np.int64),
            misses=np.zeros(0, dtype=np.int64),
            born_s=np.zeros(0),
            last_hit_s=np.zeros(0),
            confirmed=np.zeros(0, dtype=bool),
            log_odds=np.zeros(0),
        )

    @property
    def size(self) -> int:
        """Number of tracks ``T``."""
        return int(self.track_id.shape[0])

    def take(self, keep: BoolArray | IntArray) -> TrackTable:
        """The tracks selected by a boolean mask or index array."""
        return TrackTable(
            self.x[keep],
            self.p[keep],
            self.track_id[keep],
            self.hits[keep],
            self.misses[keep],
            self.born_s[keep],
            self.last_hit_s[keep],
            self.confirmed[keep],
            self.log_odds[keep],
        )

    def concat(self, other: TrackTable) -> TrackTable:
        """This table's tracks followed by ``other``'s."""
        return TrackTable(
            np.concatenate([self.x, other.x]),
            np.concatenate([self.p, other.p]),
            np.concatenate([self.track_id, other.track_id]),
            np.concatenate([self.hits, other.hits]),
            np.concatenate([self.misses, other.misses]),
            np.concatenate([self.born_s, other.born_s]),
            np.concatenate([self.last_hit_s, other.last_hit_s]),
            np.concatenate([self.confirmed, other.confirmed]),
            np.concatenate([self.log_odds, other.log_odds]),
        )

    def with_state(self, x: FloatArray, p: FloatArray) -> TrackTable:
        """The same tracks with new means ``(T, 5)`` and covariances ``(T, 5, 5)``."""
        return TrackTable(
            x,
            p,
            self.track_id,
            self.hits,
            self.misses,
            self.born_s,
            self.last_hit_s,
            self.confirmed,
            self.log_odds,
        )

    def with_bookkeeping(
        self, hits: IntArray, misses: IntArray, last_hit_s: FloatArray, confirmed: BoolArray, log_odds: FloatArray
    ) -> TrackTable:
        """The same states with new bookkeeping arrays, each ``(T,)``."""
        return TrackTable(self.x, self.p, self.track_id, hits, misses, self.born_s, last_hit_s, confirmed, log_odds)

    def transformed(self, transform: Pose2D) -> TrackTable:
        """The tracks mapped by a rigid ``transform`` of the fixed frame (positions, velocities, yaw)."""
        c, s = np.cos(transform.yaw_rad), np.sin(transform.yaw_rad)
        rot = np.array([[c, -s], [s, c]])
        j = np.eye(STATE_DIM)
        j[0:2, 0:2] = rot
        j[2:4, 2:4] = rot
        x = self.x @ j.T
        x[:, 0] += transform.x_m
        x[:, 1] += transform.y_m
        x[:, 4] = wrap_angles(self.x[:, 4] + transform.yaw_rad)
        p = np.einsum("ij,tjk,lk->til", j, self.p, j)
        return self.with_state(x, p)
