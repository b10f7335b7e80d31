"""Per-frame state features of the tracked target (the paper's Sec. III-B).

Three numbers per frame, all in the map frame:

- ``speed_mps``: walking speed, the norm of the tracked velocity.
- ``seat_distance_m``: distance to the nearest registered seat, measured to the point
  one sits down at (:meth:`Seat.distance_to`, the seat's front-centre).
- ``seat_angle_rad``: orientation relative to that seat, in ``[0, pi]``. Two candidates
  are implemented (:class:`OrientationKind`); the experiment measures both:

  * ``FACING``: ``|wrap(body_yaw - seat_yaw)|``, the person's body yaw against the
    direction a seated person faces. It is ~0 once seated and ~pi while walking up to
    the seat face-on, whatever the approach path, and it does not degenerate as the
    distance to the seat goes to zero.
  * ``BEARING``: ``|wrap(heading - bearing_to_seat)|``, the angle between the walking
    direction and the direction to the seat (0: heading straight for it). It is
    undefined at the seat and flips when a passer-by goes past the chair.

The heading is the tracked body yaw (from the torso contour, half-turn resolved by
motion in the tracker).

Beyond the paper's three, a frame can carry (:data:`EXTRA_FEATURES`; which ones a model uses
is recorded with it, and the recognition benchmark measures each, ``docs/recognition.md``):

- from the track: ``seat_edge_m``, the distance to the nearest seat's *sitting edge* (the part
  of its front edge one can sit in front of: the front-centre of a chair, a segment along a
  bench's front), so that sitting at a bench's end is as near as sitting in its middle;
  ``yaw_change_rad``, the body yaw's change since the previous sampled frame (the turn to sit);
  ``stopped_s``, how long the person has been slower than a walk (the online recogniser
  computes these two from the frames it samples);
- from the scans (the benchmark only: the attendant's recogniser receives the track alone):
  ``torso_offset_m``, the torso's centre at waist height relative to the tracked legs along
  the nearest seat's facing (a seated person's torso is behind their shins);
  ``torso_width_m``, the extent of the torso at waist height; ``leg_spread_m``, the extent of
  the legs at shin height.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, Track, wrap_angles
from attendant.world.furniture import Seat

FEATURE_NAMES = ("speed_mps", "seat_distance_m", "seat_angle_rad")
"""The paper's features, in the order of :meth:`StateFeatures.as_array` and of a model's windows."""

TRACK_EXTRAS = ("seat_edge_m", "yaw_change_rad", "stopped_s")
"""Further features from the track alone: what the attendant's recogniser can use."""

SCAN_EXTRAS = ("torso_offset_m", "torso_width_m", "leg_spread_m")
"""Further features from the scans around the target (the benchmark records them)."""

EXTRA_FEATURES = TRACK_EXTRAS + SCAN_EXTRAS
"""Every feature beyond the paper's."""

ALL_FEATURES = FEATURE_NAMES + EXTRA_FEATURES
"""The columns of the online recogniser's frames, in order (a model uses a subset)."""

SITTING_EDGE_MARGIN_M = 0.2
"""A seated person's hips stay this far inside a seat's ends (``Seat.sitting_pose``), m."""


class OrientationKind(enum.Enum):
    """Which angle ``seat_angle_rad`` measures (see the module docstring)."""

    FACING = "facing"
    BEARING = "bearing"


@dataclass(frozen=True)
class FeatureConfig:
    """How frames become features.

    Attributes:
        orientation: which angle to the seat (``FACING`` separated sit from pass-by
            better in the recognition experiment; see ``docs/recognition.md``).
        max_speed_mps: speeds above this are clipped (tracker transients), m/s.
        max_distance_m: distances above this are clipped (far from every seat), m.
    """

    orientation: OrientationKind = OrientationKind.FACING
    max_speed_mps: float = 3.0
    max_distance_m: float = 10.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_speed_mps) and self.max_speed_mps > 0):
            raise ValueError(f"max_speed_mps must be positive, got {self.max_speed_mps}")
        if not (math.isfinite(self.max_distance_m) and self.max_distance_m > 0):
            raise ValueError(f"max_distance_m must be positive, got {self.max_distance_m}")


@dataclass(frozen=True)
class StateFeatures:
    """The features of one frame; NaN everywhere when the frame is missing.

    Attributes:
        stamp_s: time of the frame (s).
        speed_mps: walking speed (m/s).
        seat_distance_m: distance to the nearest seat's front-centre (m).
        seat_angle_rad: orientation relative to that seat, ``[0, pi]`` (rad).
        seat_id: the nearest seat, None when there is no seat or no target.
        coasting: the tracker predicted the target without a measurement this frame.
        seat_edge_m: distance to the nearest seat's sitting edge (m).
        yaw_rad: the tracked body yaw (rad), from which the recogniser takes ``yaw_change_rad``.
        torso_offset_m, torso_width_m, leg_spread_m: the scan features (m; NaN: not measured).
    """

    stamp_s: float
    speed_mps: float
    seat_distance_m: float
    seat_angle_rad: float
    seat_id: str | None = None
    coasting: bool = False
    seat_edge_m: float = math.nan
    yaw_rad: float = math.nan
    torso_offset_m: float = math.nan
    torso_width_m: float = math.nan
    leg_spread_m: float = math.nan

    def as_array(self) -> FloatArray:
        """``[speed_mps, seat_distance_m, seat_angle_rad]``, shape ``(3,)``."""
        return np.array([self.speed_mps, self.seat_distance_m, self.seat_angle_rad], dtype=np.float64)

    @property
    def valid(self) -> bool:
        """All three features are finite and the target was measured (not coasting)."""
        return bool(np.all(np.isfinite(self.as_array()))) and not self.coasting

    @staticmethod
    def missing(stamp_s: float) -> StateFeatures:
        """A frame without a target."""
        return StateFeatures(stamp_s, math.nan, math.nan, math.nan, None, True)


def seat_geometry(seats: Sequence[Seat]) -> tuple[FloatArray, FloatArray]:
    """Front-centre points ``(S, 2)`` (where one sits down, m) and facing yaws ``(S,)`` (rad)."""
    fronts = np.array(
        [
            [
                s.pose.x_m + math.cos(s.pose.yaw_rad) * s.depth_m / 2,
                s.pose.y_m + math.sin(s.pose.yaw_rad) * s.depth_m / 2,
            ]
            for s in seats
        ],
        dtype=np.float64,
    ).reshape(-1, 2)
    yaws = np.array([s.pose.yaw_rad for s in seats], dtype=np.float64)
    return fronts, yaws


def sitting_edges(seats: Sequence[Seat]) -> tuple[FloatArray, FloatArray]:
    """Each seat's sitting edge: its centre ``(S, 2)`` (the front-centre, m) and half-vector along it ``(S, 2)`` (m)."""
    fronts, yaws = seat_geometry(seats)
    half = np.array([max(0.0, s.width_m / 2 - SITTING_EDGE_MARGIN_M) for s in seats], dtype=np.float64)
    along = np.stack([-np.sin(yaws), np.cos(yaws)], axis=-1).reshape(-1, 2) * half[:, None]
    return fronts, along


def seat_edge_distances(xy_m: FloatArray, seats: Sequence[Seat], max_distance_m: float) -> FloatArray:
    """Distance from each point ``(N, 2)`` to the nearest seat's sitting edge, clipped at ``max_distance_m`` (m).

    NaN where the point is not finite; ``max_distance_m`` everywhere when there is no seat.
    """
    xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
    out = np.full(xy.shape[0], float(max_distance_m))
    if seats:
        centre, half = sitting_edges(seats)
        rel = xy[:, None, :] - centre[None, :, :]  # (N, S, 2)
        length2 = np.maximum(np.sum(half**2, axis=1), 1e-12)
        u = np.clip(np.sum(rel * half[None], axis=2) / length2[None], -1.0, 1.0)
        gap = rel - u[..., None] * half[None]
        with np.errstate(invalid="ignore"):
            out = np.minimum(np.min(np.hypot(gap[..., 0], gap[..., 1]), axis=1), max_distance_m)
    out[~np.all(np.isfinite(xy), axis=1)] = np.nan
    return np.asarray(out, dtype=np.float64)


def features_from_arrays(
    xy_m: FloatArray,
    velocity_mps: FloatArray,
    yaw_rad: FloatArray,
    seats: Sequence[Seat],
    config: FeatureConfig,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Features of ``N`` frames at once.

    Args:
        xy_m: positions in the map frame, shape ``(N, 2)`` (m).
        velocity_mps: velocities, shape ``(N, 2)`` (m/s).
        yaw_rad: body yaws, shape ``(N,)`` (rad).
        seats: the registered seats (none: the distance is ``max_distance_m`` and the angle
            ``pi / 2``, so that walking and standing are still recognised; no sitting is).
        config: clipping and the orientation kind.

    Returns:
        ``(features (N, 3) in FEATURE_NAMES order, nearest seat index (N,), -1 for none)``.
    """
    xy = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
    vel = np.asarray(velocity_mps, dtype=np.float64).reshape(-1, 2)
    yaw = np.asarray(yaw_rad, dtype=np.float64).reshape(-1)
    n = xy.shape[0]
    out = np.full((n, 3), np.nan)
    nearest = np.full(n, -1, dtype=np.int64)
    out[:, 0] = np.minimum(np.hypot(vel[:, 0], vel[:, 1]), config.max_speed_mps)
    if not seats:
        # no seat anywhere: as far from one as the features go, and neither facing nor turned away
        finite = np.all(np.isfinite(xy), axis=1)
        out[finite, 1] = config.max_distance_m
        out[finite, 2] = math.pi / 2
        return out, nearest
    fronts, facing = seat_geometry(seats)
    delta = fronts[None, :, :] - xy[:, None, :]  # (N, S, 2) person -> seat
    dist = np.hypot(delta[..., 0], delta[..., 1])
    with np.errstate(invalid="ignore"):
        finite = np.all(np.isfinite(xy), axis=1)
        idx = np.argmin(np.where(np.isfinite(dist), dist, np.inf), axis=1)
    rows = np.arange(n)
    out[:, 1] = np.minimum(dist[rows, idx], config.max_distance_m)
    if config.orientation is OrientationKind.FACING:
        out[:, 2] = np.abs(wrap_angles(yaw - facing[idx]))
    else:
        bearing = np.arctan2(delta[rows, idx, 1], delta[rows, idx, 0])
        out[:, 2] = np.abs(wrap_angles(yaw - bearing))
    out[~finite, 1:] = np.nan
    nearest[finite] = idx[finite]
    return out, nearest


def state_features(stamp_s: float, track: Track | None, seats: Sequence[Seat], config: FeatureConfig) -> StateFeatures:
    """The features of one frame from the target's track (None: target not seen)."""
    if track is None:
        return StateFeatures.missing(stamp_s)
    feats, nearest = features_from_arrays(
        np.array([[track.x_m, track.y_m]]),
        np.array([[track.vx_mps, track.vy_mps]]),
        np.array([track.yaw_rad]),
        seats,
        config,
    )
    seat_id = seats[int(nearest[0])].seat_id if nearest[0] >= 0 else None
    f = feats[0]
    edge = seat_edge_distances(np.array([[track.x_m, track.y_m]]), seats, config.max_distance_m)
    return StateFeatures(
        stamp_s, float(f[0]), float(f[1]), float(f[2]), seat_id, track.coasting, float(edge[0]), track.yaw_rad
    )
