"""Multi-person tracker: one UKF per person, leg-aware GNN association, track life cycle.

Each :meth:`PeopleTracker.update` does, for one scan:

1. Input checks: a scan older than the last one is ignored (the tracks are returned
   unchanged); a jump of the robot pose larger than the robot can move in ``dt``
   (an odometry reset) moves every track with the robot, since people do not jump.
2. Tracks whose last measurement is older than ``max_coast_s`` are deleted; the others
   are predicted to the scan's stamp (one batched UKF prediction); tracks that missed
   their last measurement have their velocity damped.
3. Association in two rounds (confirmed tracks first, then tentative ones): legs go
   to tracks, two at most per track (Hungarian over two slots per track, Mahalanobis
   gate); person detections go to tracks without legs by global nearest neighbour;
   torso yaw goes to the nearest track. Detections the birth filter marks as static
   structure are dropped first.
4. Batched UKF updates: position, and torso yaw when measured (half-turn resolved by the
   walking direction or the current estimate; yaw moves only the yaw estimate).
5. Leftover legs are paired, and with leftover person detections start tentative tracks
   unless they score below ``min_birth_score``, lie near an existing track, or lie where
   the birth filter (a static map, given or learnt online; see
   :mod:`attendant.tracking.static_map`) says static structure is; a tentative track is
   confirmed after ``confirm_hits`` hits and deleted after ``tentative_max_misses``
   consecutive misses.
6. Every track's existence log-odds is updated with the scan's evidence (detector
   scores and fit of the measurement, or a miss where the sensor could see the person;
   see :mod:`attendant.tracking.existence`); its probability is the track's
   ``confidence``, and :meth:`PeopleTracker.reported` can keep only likely people.

Tracks are in the fixed frame when the caller gives the sensor pose, else in the
frame of the detections. Nothing in the loop raises on bad input.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from attendant.tracking import ukf
from attendant.tracking.association import assign, assign_legs, gated_costs
from attendant.tracking.existence import (
    ExistenceConfig,
    kinematic_log_odds,
    probability,
    score_log_odds,
    update_log_odds,
)
from attendant.tracking.measurements import (
    LegSet,
    MeasurementConfig,
    MeasurementSet,
    concat_measurements,
    leg_group_measurements,
    pair_legs,
    resolve_half_turn,
    split_detections,
)
from attendant.tracking.motion import STATE_ANGLES, STATE_DIM, MotionConfig, process_noise, propagate
from attendant.tracking.static_map import BirthFilter
from attendant.tracking.table import TrackTable
from attendant.types import Detection, FloatArray, Pose2D, Track, wrap_angle

Visibility = Callable[[FloatArray], NDArray[np.bool_]]
"""``visible(xy_m)``: which tracker-frame points ``(T, 2)`` the sensor could see, ``(T,)``."""

_POSITION_ONLY = np.array([False, False])
_POSITION_YAW = np.array([False, False, True])
_YAW_ONLY = np.array([True])
# Torso yaw moves only the yaw estimate: people turn the torso (to sit, to look) without
# changing course, so it must not steer position or velocity through their correlation.
_GAIN_POSITION_YAW = np.ones((5, 3), dtype=bool)
_GAIN_POSITION_YAW[0:4, 2] = False
_GAIN_YAW_ONLY = np.array([[False], [False], [False], [False], [True]])


def _h_position(points: FloatArray) -> FloatArray:
    return points[:, :, 0:2]


def _h_position_yaw(points: FloatArray) -> FloatArray:
    return points[:, :, [0, 1, 4]]


def _h_yaw(points: FloatArray) -> FloatArray:
    return points[:, :, 4:5]


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of :class:`PeopleTracker`.

    Attributes:
        motion: process model and noise; measurement: measurement noise, leg pairing.
        sigma: unscented transform scaling.
        gate_chi2: Mahalanobis gate (chi-square, 2 dof; 13.8 is the 99.9 % quantile).
        max_gate_distance_m: Euclidean cap on an association of a track measured last scan.
        gate_growth_mps: the cap grows by this much per second a track has coasted.
        use_log_det_cost: association cost ``d2 + ln det S`` (else ``d2``).
        leg_spread_std_m: how far a leg strays from its person's centre (std, m), in the
            gate of the leg-to-track assignment.
        leg_gate_distance_m: Euclidean cap of a leg-to-track association.
        yaw_gate_distance_m: a torso yaw is given to the nearest track within this.
        person_positions: person detections measure position (else only torso yaw; use
            when the same scan's legs are given as leg detections too).
        confirm_hits: hits that confirm a tentative track.
        tentative_max_misses: consecutive misses that delete a tentative track.
        max_coast_s: a track without a measurement for longer is deleted (occlusions up to
            this long are bridged).
        max_position_std_m: a track whose position uncertainty exceeds this is deleted.
        init_speed_std_mps: velocity uncertainty of a new track (it starts at rest).
        init_yaw_std_rad: yaw uncertainty of a new track without a torso measurement.
        new_track_min_separation_m: no track starts this close to an existing one.
        min_birth_score: only detections scoring at least this start tracks; weaker ones
            (down to ``measurement.min_score``) only update existing tracks, which keeps
            people tracked through scans where the detector is unsure of them.
        moving_speed_mps: from this speed on, the walking direction resolves torso yaw.
        max_tracks: cap on the number of tracks (bounded time with clutter).
        max_robot_speed_mps, max_robot_turn_radps, jump_tolerance_m, jump_tolerance_rad:
            a pose change beyond ``speed * dt + tolerance`` is an odometry jump.
        existence: the test of whether a track is a person; its probability is the
            tracks' ``confidence``.
        fixed_frame_id: frame name of the tracks when a sensor pose is given.
    """

    motion: MotionConfig = field(default_factory=MotionConfig)
    measurement: MeasurementConfig = field(default_factory=MeasurementConfig)
    sigma: ukf.SigmaPointConfig = field(default_factory=ukf.SigmaPointConfig)
    gate_chi2: float = 13.8
    max_gate_distance_m: float = 0.45
    gate_growth_mps: float = 0.3
    use_log_det_cost: bool = True
    leg_spread_std_m: float = 0.15
    leg_gate_distance_m: float = 0.6
    yaw_gate_distance_m: float = 0.5
    person_positions: bool = True
    confirm_hits: int = 3
    tentative_max_misses: int = 1
    max_coast_s: float = 2.5
    max_position_std_m: float = 3.0
    init_speed_std_mps: float = 1.0
    init_yaw_std_rad: float = 1.0
    new_track_min_separation_m: float = 0.45
    min_birth_score: float = 0.5
    moving_speed_mps: float = 0.3
    max_tracks: int = 100
    max_robot_speed_mps: float = 3.0
    max_robot_turn_radps: float = 4.0
    jump_tolerance_m: float = 0.3
    jump_tolerance_rad: float = 0.5
    existence: ExistenceConfig = field(default_factory=ExistenceConfig)
    fixed_frame_id: str = "odom"

    def __post_init__(self) -> None:
        positive = (
            "gate_chi2",
            "max_gate_distance_m",
            "leg_spread_std_m",
            "leg_gate_distance_m",
            "yaw_gate_distance_m",
            "max_coast_s",
            "max_position_std_m",
            "init_speed_std_mps",
            "init_yaw_std_rad",
            "max_robot_speed_mps",
            "max_robot_turn_radps",
        )
        for name in positive:
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive and finite, got {value}")
        for name in ("new_track_min_separation_m", "moving_speed_mps", "gate_growth_mps"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.confirm_hits < 1 or self.tentative_max_misses < 0 or self.max_tracks < 1:
            raise ValueError("need confirm_hits >= 1, tentative_max_misses >= 0, max_tracks >= 1")
        if not (0.0 <= self.min_birth_score <= 1.0):
            raise ValueError(f"min_birth_score must lie in [0, 1], got {self.min_birth_score}")
        if self.init_yaw_std_rad * math.sqrt(STATE_DIM + self.sigma.kappa) >= math.pi:
            raise ValueError("init_yaw_std_rad too large: yaw sigma points would wrap around")


@dataclass(frozen=True)
class TrackerHealth:
    """Counts of the input faults the tracker absorbed."""

    scans: int = 0
    out_of_order_scans: int = 0
    odometry_jumps: int = 0
    frame_changes: int = 0


class PeopleTracker:
    """Tracks people from per-scan detections (see the module docstring for the steps).

    Args:
        config: tracker parameters.
        birth_filter: where tracks may start (fixed frame), e.g. not on the static
            obstacles of a map, and which detections are static structure and dropped;
            ``None``: anywhere, none.
    """

    def __init__(self, config: TrackerConfig | None = None, birth_filter: BirthFilter | None = None) -> None:
        self.config = config if config is not None else TrackerConfig()
        self.birth_filter = birth_filter
        self._table = TrackTable.empty()
        self._next_id = 1
        self._stamp_s: float | None = None
        self._pose: Pose2D | None = None
        self._with_pose: bool | None = None
        self._frame_id = "sensor"
        self._health = TrackerHealth()
        self._output: list[Track] = []

    @property
    def health(self) -> TrackerHealth:
        """Input faults absorbed so far."""
        return self._health

    @property
    def frame_id(self) -> str:
        """Frame of the reported tracks."""
        return self._frame_id

    def reported(self, max_coast_s: float, min_confidence: float) -> list[Track]:
        """Confirmed tracks measured within the last ``max_coast_s`` (s), of existence >= ``min_confidence``.

        For outputs scored per scan (CLEAR-MOT): a track coasting longer, or fed mostly by
        weak detections (clutter), is kept for re-association and for the target lock but
        not reported.
        """
        t = self._table
        stamp = self._stamp_s if self._stamp_s is not None else 0.0
        exists = probability(t.log_odds) >= min_confidence
        return self._tracks(t.confirmed & (stamp - t.last_hit_s <= max_coast_s) & exists)

    def all_tracks(self) -> list[Track]:
        """Every track, tentative ones included (for inspection)."""
        return self._tracks(np.ones(self._table.size, dtype=bool))

    def update(
        self,
        detections: Sequence[Detection],
        stamp_s: float,
        robot_pose: Pose2D | None = None,
        visibility: Visibility | None = None,
    ) -> list[Track]:
        """Process one scan's detections; return the confirmed tracks at ``stamp_s``.

        Args:
            detections: detections of one scan, all in one frame (the sensor's or the base's).
            stamp_s: the scan's stamp (s).
            robot_pose: pose of the detections' frame in the fixed frame (``None``: track in
                the detections' frame).
            visibility: which tracker-frame points ``(T, 2)`` the sensor could see in this
                scan ``(T,)``: a track out of sight is no less likely to exist for being
                missed (``None``: every track is in sight).

        Returns:
            Confirmed tracks, coasting ones flagged; unchanged if the scan is out of order.
        """
        cfg = self.config
        h = self._health
        if not math.isfinite(stamp_s) or (self._stamp_s is not None and stamp_s < self._stamp_s):
            self._health = TrackerHealth(h.scans, h.out_of_order_scans + 1, h.odometry_jumps, h.frame_changes)
            return self._output
        if robot_pose is not None and not all(map(math.isfinite, (robot_pose.x_m, robot_pose.y_m, robot_pose.yaw_rad))):
            robot_pose = None if self._with_pose is not True else self._pose
        dt = 0.0 if self._stamp_s is None else stamp_s - self._stamp_s
        table = self._table
        with_pose = robot_pose is not None
        frame_changes, jumps = h.frame_changes, h.odometry_jumps
        if self._with_pose is not None and with_pose != self._with_pose:
            table = TrackTable.empty()
            frame_changes += 1
        elif robot_pose is not None and self._pose is not None and self._is_jump(self._pose, robot_pose, dt):
            table = table.transformed(robot_pose.compose(self._pose.inverse()))
            jumps += 1
        self._health = TrackerHealth(h.scans + 1, h.out_of_order_scans, jumps, frame_changes)
        self._with_pose = with_pose
        self._pose = robot_pose
        self._stamp_s = stamp_s
        if with_pose:
            self._frame_id = cfg.fixed_frame_id
        elif detections:
            self._frame_id = detections[0].frame_id

        persons, legs = split_detections(detections, robot_pose, cfg.measurement)
        if self.birth_filter is not None:
            if legs.size:
                legs = legs.subset(~self.birth_filter.suppresses(legs.xy_m, stamp_s))
            if persons.size:
                persons = persons.subset(~self.birth_filter.suppresses(persons.xy_m, stamp_s))
        table = self._predict(table, stamp_s, dt)
        visible = np.ones(table.size, dtype=bool)
        if visibility is not None and table.size:
            visible = np.asarray(visibility(table.x[:, 0:2]), dtype=bool)
        table, used_p, used_l = self._associate_and_update(table, persons, legs, stamp_s, visible)
        if not (used_l.all() and (used_p.all() or not cfg.person_positions)):
            free_legs = legs.subset(~used_l)
            groups = pair_legs(free_legs.xy_m, cfg.measurement.leg_pair_max_distance_m)
            new = leg_group_measurements(free_legs, groups, cfg.measurement)
            leg_odds = score_log_odds(free_legs.score, cfg.existence)
            evidence = np.array([leg_odds[list(g)].sum() for g in groups], dtype=np.float64)
            if cfg.person_positions:
                free_persons = persons.subset(~used_p)
                new = concat_measurements(free_persons, new)
                evidence = np.concatenate([score_log_odds(free_persons.score, cfg.existence), evidence])
            table = self._births(table, new, evidence, stamp_s)
        table = self._confirm_and_prune(table)
        self._table = table
        self._output = self._tracks(table.confirmed)
        return self._output

    def _is_jump(self, before: Pose2D, after: Pose2D, dt_s: float) -> bool:
        cfg = self.config
        moved = before.distance_to(after)
        turned = abs(wrap_angle(after.yaw_rad - before.yaw_rad))
        return bool(
            moved > cfg.max_robot_speed_mps * dt_s + cfg.jump_tolerance_m
            or turned > cfg.max_robot_turn_radps * dt_s + cfg.jump_tolerance_rad
        )

    def _predict(self, table: TrackTable, stamp_s: float, dt_s: float) -> TrackTable:
        cfg = self.config
        if table.size == 0:
            return table
        alive = stamp_s - table.last_hit_s <= cfg.max_coast_s
        table = table.take(alive)
        if table.size == 0 or dt_s <= 0.0:
            return table
        dt = min(dt_s, cfg.max_coast_s)
        velocity_time = np.where(table.misses > 0, cfg.motion.coast_velocity_time_s, math.inf)

        def fx(points: FloatArray, step_s: float) -> FloatArray:
            return propagate(points, step_s, velocity_time, cfg.motion)

        x, p = ukf.predict(table.x, table.p, dt, fx, process_noise(dt, cfg.motion), cfg.sigma, STATE_ANGLES)
        table = table.with_state(x, p)
        pos_var = np.maximum(p[:, 0, 0], p[:, 1, 1])
        ok = np.isfinite(x).all(axis=1) & (pos_var <= cfg.max_position_std_m**2)
        return table.take(ok)

    def _associate_and_update(
        self, table: TrackTable, persons: MeasurementSet, legs: LegSet, stamp_s: float, visible: np.ndarray
    ) -> tuple[TrackTable, np.ndarray, np.ndarray]:
        """Associate legs, persons and torso yaw with the tracks and update them.

        ``visible`` ``(T,)``: the tracks the sensor could see (a miss lowers only their existence).
        Returns the updated table and the masks of the persons ``(P,)`` and legs ``(L,)``
        left unassociated.
        """
        cfg = self.config
        mc = cfg.measurement
        n = table.size
        used_p = np.zeros(persons.size, dtype=bool)
        used_l = np.zeros(legs.size, dtype=bool)
        has_pos = np.zeros(n, dtype=bool)
        z_xy = np.zeros((n, 2))
        z_var = np.zeros(n)
        z_evidence = np.zeros(n)
        if n == 0:
            return table, used_p, used_l
        if legs.size == 0 and persons.size == 0:
            return self._missed(table, visible), used_p, used_l
        pos_xy, pos_cov = table.x[:, 0:2], table.p[:, 0:2, 0:2]
        coast_s = stamp_s - table.last_hit_s
        for round_mask in (table.confirmed, ~table.confirmed) if legs.size else ():
            free = np.flatnonzero(~used_l)
            groups = assign_legs(
                pos_xy,
                pos_cov,
                legs.xy_m[free],
                cfg.leg_spread_std_m**2,
                cfg.gate_chi2,
                cfg.leg_gate_distance_m + cfg.gate_growth_mps * coast_s,
                mc.leg_pair_max_distance_m,
                round_mask & ~has_pos,
            )
            for ti, local in groups.items():
                idx = free[list(local)]
                used_l[idx] = True
                has_pos[ti] = True
                z_xy[ti] = legs.xy_m[idx].mean(axis=0)
                std = mc.person_position_std_m if len(idx) == 2 else mc.single_leg_position_std_m
                z_var[ti] = std**2
                # Each leg is its own evidence: its score, and its position about the
                # predicted centre (within a leg's spread of it) against clutter.
                k = idx.shape[0]
                leg_cov = np.broadcast_to(pos_cov[ti] + cfg.leg_spread_std_m**2 * np.eye(2), (k, 2, 2))
                kin = kinematic_log_odds(legs.xy_m[idx] - pos_xy[ti], leg_cov, cfg.existence)
                z_evidence[ti] = float((score_log_odds(legs.score[idx], cfg.existence) + kin).sum())
        if cfg.person_positions and persons.size:
            cost, ok = gated_costs(
                pos_xy,
                pos_cov,
                persons.xy_m,
                persons.position_var_m2,
                cfg.gate_chi2,
                cfg.max_gate_distance_m + cfg.gate_growth_mps * coast_s,
                cfg.use_log_det_cost,
            )
            for round_mask in (table.confirmed, ~table.confirmed):
                allowed = ok & (round_mask & ~has_pos)[:, None] & ~used_p[None, :]
                t_idx, d_idx = assign(cost, allowed)
                used_p[d_idx] = True
                has_pos[t_idx] = True
                z_xy[t_idx] = persons.xy_m[d_idx]
                z_var[t_idx] = persons.position_var_m2[d_idx]
                person_cov = pos_cov[t_idx] + persons.position_var_m2[d_idx, None, None] * np.eye(2)
                z_evidence[t_idx] = score_log_odds(persons.score[d_idx], cfg.existence) + kinematic_log_odds(
                    persons.xy_m[d_idx] - pos_xy[t_idx], person_cov, cfg.existence
                )
        has_yaw = np.zeros(n, dtype=bool)
        z_yaw = np.zeros(n)
        z_yaw_var = np.zeros(n)
        with_yaw = np.flatnonzero(np.isfinite(persons.yaw_rad))
        if with_yaw.size:
            dist = np.hypot(
                persons.xy_m[None, with_yaw, 0] - pos_xy[:, None, 0],
                persons.xy_m[None, with_yaw, 1] - pos_xy[:, None, 1],
            )
            t_idx, d_idx = assign(dist, dist <= cfg.yaw_gate_distance_m)
            di = with_yaw[d_idx]
            has_yaw[t_idx] = True
            z_yaw[t_idx] = resolve_half_turn(persons.yaw_rad[di], table.x[t_idx], cfg.moving_speed_mps)
            z_yaw_var[t_idx] = persons.yaw_var_rad2[di]
        x, p = table.x.copy(), table.p.copy()
        for pos, yaw in ((True, True), (True, False), (False, True)):
            sel = np.flatnonzero((has_pos == pos) & (has_yaw == yaw))
            if sel.size == 0:
                continue
            k = sel.size
            if pos and yaw:
                z = np.column_stack([z_xy[sel], z_yaw[sel]])
                r = np.zeros((k, 3, 3))
                r[:, 0, 0] = r[:, 1, 1] = z_var[sel]
                r[:, 2, 2] = z_yaw_var[sel]
                hx, mmask, gmask = _h_position_yaw, _POSITION_YAW, _GAIN_POSITION_YAW
            elif pos:
                z = z_xy[sel]
                r = np.zeros((k, 2, 2))
                r[:, 0, 0] = r[:, 1, 1] = z_var[sel]
                hx, mmask, gmask = _h_position, _POSITION_ONLY, None
            else:
                z = z_yaw[sel][:, None]
                r = z_yaw_var[sel][:, None, None]
                hx, mmask, gmask = _h_yaw, _YAW_ONLY, _GAIN_YAW_ONLY
            x[sel], p[sel] = ukf.update(x[sel], p[sel], z, r, hx, cfg.sigma, STATE_ANGLES, mmask, gmask)
        table = table.with_state(x, p).with_bookkeeping(
            hits=table.hits + has_pos,
            misses=np.where(has_pos, 0, table.misses + 1),
            last_hit_s=np.where(has_pos, stamp_s, table.last_hit_s),
            confirmed=table.confirmed,
            log_odds=update_log_odds(table.log_odds, has_pos, z_evidence, visible, cfg.existence),
        )
        return table, used_p, used_l

    def _missed(self, table: TrackTable, visible: np.ndarray) -> TrackTable:
        """Every track missed this scan: existence falls, misses count up."""
        cfg = self.config
        missed = np.zeros(table.size, dtype=bool)
        return table.with_bookkeeping(
            hits=table.hits,
            misses=table.misses + 1,
            last_hit_s=table.last_hit_s,
            confirmed=table.confirmed,
            log_odds=update_log_odds(table.log_odds, missed, np.zeros(table.size), visible, cfg.existence),
        )

    def _births(self, table: TrackTable, meas: MeasurementSet, evidence: FloatArray, stamp_s: float) -> TrackTable:
        """Start tentative tracks at measurements ``(D,)``; ``evidence`` ``(D,)`` is their existence log-odds."""
        cfg = self.config
        if meas.size == 0:
            return table
        keep = meas.score >= cfg.min_birth_score
        if table.size and cfg.new_track_min_separation_m > 0.0:
            d = np.hypot(meas.xy_m[:, None, 0] - table.x[None, :, 0], meas.xy_m[:, None, 1] - table.x[None, :, 1])
            keep &= d.min(axis=1) >= cfg.new_track_min_separation_m
        if self.birth_filter is not None and keep.any():
            keep &= self.birth_filter.allows(meas.xy_m, stamp_s)
        room = cfg.max_tracks - table.size
        if room <= 0:
            return table
        idx = np.flatnonzero(keep)
        idx = idx[np.argsort(-meas.score[idx], kind="stable")][:room]
        n = idx.shape[0]
        if n == 0:
            return table
        x = np.zeros((n, STATE_DIM))
        x[:, 0:2] = meas.xy_m[idx]
        yaw = meas.yaw_rad[idx]
        has_yaw = np.isfinite(yaw)
        x[:, 4] = np.where(has_yaw, yaw, 0.0)
        p = np.zeros((n, STATE_DIM, STATE_DIM))
        p[:, 0, 0] = p[:, 1, 1] = meas.position_var_m2[idx]
        p[:, 2, 2] = p[:, 3, 3] = cfg.init_speed_std_mps**2
        p[:, 4, 4] = np.where(
            has_yaw, np.minimum(meas.yaw_var_rad2[idx], cfg.init_yaw_std_rad**2), cfg.init_yaw_std_rad**2
        )
        ids = np.arange(self._next_id, self._next_id + n, dtype=np.int64)
        self._next_id += n
        born = TrackTable(
            x=x,
            p=p,
            track_id=ids,
            hits=np.ones(n, dtype=np.int64),
            misses=np.zeros(n, dtype=np.int64),
            born_s=np.full(n, stamp_s),
            last_hit_s=np.full(n, stamp_s),
            confirmed=np.full(n, cfg.confirm_hits <= 1),
            log_odds=np.clip(evidence[idx], -cfg.existence.max_log_odds, cfg.existence.max_log_odds),
        )
        return table.concat(born)

    def _confirm_and_prune(self, table: TrackTable) -> TrackTable:
        cfg = self.config
        if table.size == 0:
            return table
        confirmed = table.confirmed | (table.hits >= cfg.confirm_hits)
        table = table.with_bookkeeping(table.hits, table.misses, table.last_hit_s, confirmed, table.log_odds)
        return table.take(confirmed | (table.misses <= cfg.tentative_max_misses))

    def _tracks(self, mask: np.ndarray) -> list[Track]:
        t = self._table
        stamp = self._stamp_s if self._stamp_s is not None else 0.0
        out: list[Track] = []
        for i in np.flatnonzero(mask):
            x = t.x[i]
            out.append(
                Track(
                    track_id=int(t.track_id[i]),
                    stamp_s=stamp,
                    frame_id=self._frame_id,
                    x_m=float(x[0]),
                    y_m=float(x[1]),
                    vx_mps=float(x[2]),
                    vy_mps=float(x[3]),
                    yaw_rad=float(x[4]),
                    covariance=t.p[i].copy(),
                    confidence=float(probability(t.log_odds[i : i + 1])[0]),
                    coasting=bool(t.misses[i] > 0),
                )
            )
        return out
