"""From detections to person measurements: leg pairing, frames, noise, torso yaw.

A :class:`MeasurementSet` holds person measurements as arrays in the tracker's fixed
frame, a :class:`LegSet` the legs. Person detections pass through; legs are grouped
into persons by the tracker (two legs at most per track, see
:mod:`attendant.tracking.association`), and legs left over are paired (mutually nearest
legs within ``leg_pair_max_distance_m``) into new persons at the midpoint; a person seen
through one leg gets a larger position noise.
Leg clusters show the near side of the legs: positions are moved away from the sensor
by ``surface_offset_m``. Torso yaw is known modulo pi only; :func:`resolve_half_turn` picks the half-turn that
agrees with the walking direction (moving) or with the current estimate (standing).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.perception.detector import greedy_pairs, unpaired
from attendant.types import Detection, DetectionKind, FloatArray, Pose2D, wrap_angles
from attendant.validation import require_positive


@dataclass(frozen=True)
class MeasurementConfig:
    """Noise of the person measurements and leg pairing.

    Attributes:
        person_position_std_m: position noise of a person (paired legs or detector's person).
        single_leg_position_std_m: position noise of a person seen through one leg only
            (the other leg may be up to a stride away).
        leg_pair_max_distance_m: two legs farther apart are not one person.
        default_yaw_std_rad: torso yaw noise when the detection gives none.
        min_score: detections scoring lower are ignored.
        surface_offset_m: a scanner sees the near side of a leg, so a cluster's centroid
            lies about ``pi / 4`` leg radii in front of the leg's centre (0.045 m for a
            6 cm leg); detections are moved this far away from the sensor.
        weak_person_score: a person detection scoring at most this is taken for a person
            seen through one leg (the people detector scales an unpaired leg's score by
            0.6) and gets the single-leg position noise.
    """

    person_position_std_m: float = 0.12
    single_leg_position_std_m: float = 0.35
    leg_pair_max_distance_m: float = 0.7
    default_yaw_std_rad: float = 0.35
    min_score: float = 0.0
    surface_offset_m: float = 0.045
    weak_person_score: float = 0.6

    def __post_init__(self) -> None:
        require_positive(
            self, "person_position_std_m", "single_leg_position_std_m", "leg_pair_max_distance_m", "default_yaw_std_rad"
        )
        if not (0.0 <= self.min_score <= 1.0):
            raise ValueError(f"min_score must lie in [0, 1], got {self.min_score}")
        if not (0.0 <= self.weak_person_score <= 1.0):
            raise ValueError(f"weak_person_score must lie in [0, 1], got {self.weak_person_score}")
        if not (0.0 <= self.surface_offset_m < 0.5):
            raise ValueError(f"surface_offset_m must lie in [0, 0.5), got {self.surface_offset_m}")


@dataclass(frozen=True, eq=False)
class MeasurementSet:
    """``D`` person measurements of one scan in the fixed frame.

    Attributes:
        xy_m: ``(D, 2)`` positions; position_var_m2: ``(D,)`` isotropic variance.
        yaw_rad: ``(D,)`` torso yaw modulo pi in the fixed frame (``nan``: not measured).
        yaw_var_rad2: ``(D,)`` its variance; score: ``(D,)`` detector confidence in ``[0, 1]``.
    """

    xy_m: FloatArray
    position_var_m2: FloatArray
    yaw_rad: FloatArray
    yaw_var_rad2: FloatArray
    score: FloatArray

    @property
    def size(self) -> int:
        """Number of measurements ``D``."""
        return int(self.xy_m.shape[0])

    def subset(self, keep: np.ndarray) -> MeasurementSet:
        """The measurements selected by the boolean or index array ``keep``."""
        return MeasurementSet(
            self.xy_m[keep], self.position_var_m2[keep], self.yaw_rad[keep], self.yaw_var_rad2[keep], self.score[keep]
        )


def pair_legs(xy_m: FloatArray, max_distance_m: float) -> list[tuple[int, ...]]:
    """Group leg positions ``(N, 2)`` into persons: pairs of mutually nearest legs, then singles.

    Pairs are formed greedily by increasing distance, each leg in at most one pair
    (:func:`~attendant.perception.detector.greedy_pairs`). Returns index tuples (one or two
    indices each) covering every leg once: the pairs in the order formed, then the singles.
    """
    pairs = greedy_pairs(xy_m, max_distance_m)
    groups: list[tuple[int, ...]] = [(int(i), int(j)) for i, j in pairs]
    groups.extend((i,) for i in unpaired(xy_m.shape[0], pairs))
    return groups


@dataclass(frozen=True, eq=False)
class LegSet:
    """``L`` leg detections of one scan in the fixed frame: ``xy_m`` ``(L, 2)``, ``score`` ``(L,)``."""

    xy_m: FloatArray
    score: FloatArray

    @property
    def size(self) -> int:
        """Number of legs ``L``."""
        return int(self.xy_m.shape[0])

    def subset(self, keep: np.ndarray) -> LegSet:
        """The legs selected by the boolean or index array ``keep``."""
        return LegSet(self.xy_m[keep], self.score[keep])


def _to_fixed(xy: FloatArray, sensor_pose: Pose2D | None, offset_m: float) -> FloatArray:
    if xy.shape[0] == 0:
        return xy
    if offset_m > 0.0:
        rng = np.hypot(xy[:, 0], xy[:, 1])
        xy = xy * ((rng + offset_m) / np.maximum(rng, 1e-9))[:, None]
    return sensor_pose.transform_points(xy) if sensor_pose is not None else xy


def split_detections(
    detections: Sequence[Detection], sensor_pose: Pose2D | None, config: MeasurementConfig
) -> tuple[MeasurementSet, LegSet]:
    """One scan's detections in the fixed frame: person measurements and legs.

    ``sensor_pose`` is the pose of the detections' frame in the fixed frame (``None``: the
    detections' frame is the fixed frame). Detections with a non-finite position or
    score, or a score below ``config.min_score``, are dropped. Every position is first
    moved ``surface_offset_m`` away from the sensor.
    """
    persons: list[Detection] = []
    legs: list[Detection] = []
    for det in detections:
        if not (math.isfinite(det.x_m) and math.isfinite(det.y_m) and math.isfinite(det.score)):
            continue
        if det.score < config.min_score:
            continue
        (legs if det.kind is DetectionKind.LEG else persons).append(det)
    var: list[float] = []
    yaw: list[float] = []
    yaw_var: list[float] = []
    for det in persons:
        weak = det.score <= config.weak_person_score
        var.append((config.single_leg_position_std_m if weak else config.person_position_std_m) ** 2)
        has_yaw = det.yaw_rad is not None and math.isfinite(det.yaw_rad)
        yaw.append(float(det.yaw_rad) if has_yaw and det.yaw_rad is not None else math.nan)
        std = det.yaw_std_rad if det.yaw_std_rad is not None and det.yaw_std_rad > 0 else config.default_yaw_std_rad
        yaw_var.append(float(std) ** 2)
    person_xy = np.array([(d.x_m, d.y_m) for d in persons], dtype=np.float64).reshape(-1, 2)
    yaw_arr = np.array(yaw, dtype=np.float64)
    if sensor_pose is not None and yaw_arr.shape[0]:
        yaw_arr = wrap_angles(yaw_arr + sensor_pose.yaw_rad)
    person_set = MeasurementSet(
        xy_m=_to_fixed(person_xy, sensor_pose, config.surface_offset_m),
        position_var_m2=np.array(var, dtype=np.float64),
        yaw_rad=yaw_arr,
        yaw_var_rad2=np.array(yaw_var, dtype=np.float64),
        score=np.clip(np.array([d.score for d in persons], dtype=np.float64), 0.0, 1.0),
    )
    leg_xy = np.array([(d.x_m, d.y_m) for d in legs], dtype=np.float64).reshape(-1, 2)
    leg_set = LegSet(
        _to_fixed(leg_xy, sensor_pose, config.surface_offset_m),
        np.clip(np.array([d.score for d in legs], dtype=np.float64), 0.0, 1.0),
    )
    return person_set, leg_set


def leg_group_measurements(
    legs: LegSet, groups: Sequence[tuple[int, ...]], config: MeasurementConfig
) -> MeasurementSet:
    """One person measurement per group of one or two legs: the legs' midpoint, without yaw."""
    n = len(groups)
    xy = np.zeros((n, 2))
    var = np.zeros(n)
    score = np.zeros(n)
    for k, group in enumerate(groups):
        idx = list(group)
        xy[k] = legs.xy_m[idx].mean(axis=0)
        std = config.person_position_std_m if len(idx) == 2 else config.single_leg_position_std_m
        var[k] = std**2
        score[k] = float(legs.score[idx].mean())
    return MeasurementSet(xy, var, np.full(n, math.nan), np.full(n, config.default_yaw_std_rad**2), score)


def concat_measurements(a: MeasurementSet, b: MeasurementSet) -> MeasurementSet:
    """``a``'s measurements followed by ``b``'s."""
    return MeasurementSet(
        np.concatenate([a.xy_m, b.xy_m]),
        np.concatenate([a.position_var_m2, b.position_var_m2]),
        np.concatenate([a.yaw_rad, b.yaw_rad]),
        np.concatenate([a.yaw_var_rad2, b.yaw_var_rad2]),
        np.concatenate([a.score, b.score]),
    )


def resolve_half_turn(yaw_mod_pi_rad: FloatArray, states: FloatArray, moving_speed_mps: float) -> FloatArray:
    """Full body yaw ``(N,)`` from torso yaw known modulo pi ``(N,)`` and track states ``(N, 5)``.

    Of ``yaw`` and ``yaw + pi`` the one nearer the walking direction ``atan2(vy, vx)`` is
    taken when the track moves at ``moving_speed_mps`` or faster, else the one nearer the
    track's current yaw estimate.
    """
    speed = np.hypot(states[:, 2], states[:, 3])
    reference = np.where(speed >= moving_speed_mps, np.arctan2(states[:, 3], states[:, 2]), states[:, 4])
    a = wrap_angles(yaw_mod_pi_rad)
    b = wrap_angles(yaw_mod_pi_rad + math.pi)
    return np.where(np.abs(wrap_angles(a - reference)) <= np.abs(wrap_angles(b - reference)), a, b)
