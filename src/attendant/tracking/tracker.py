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
   walking direction or the current estimate; yaw moves only the yaw estimate). Steps 3
   and 4 are :func:`attendant.tracking.correction.associate_and_update`.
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
frame of the detections; their state is ``[x_m, y_m, vx_mps, vy_mps, yaw_rad]`` with a
``(5, 5)`` covariance. Nothing in the loop raises on bad input. The parameters are
:class:`~attendant.tracking.tracker_config.TrackerConfig` (importable from here too).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.tracking import ukf
from attendant.tracking.correction import associate_and_update
from attendant.tracking.existence import probability, score_log_odds
from attendant.tracking.measurements import (
    MeasurementSet,
    concat_measurements,
    leg_group_measurements,
    pair_legs,
    split_detections,
)
from attendant.tracking.motion import STATE_ANGLES, STATE_DIM, process_noise, propagate
from attendant.tracking.static_map import BirthFilter
from attendant.tracking.table import TrackTable
from attendant.tracking.tracker_config import TrackerConfig
from attendant.types import Detection, FloatArray, Pose2D, Track, wrap_angle

__all__ = ["PeopleTracker", "TrackerConfig", "TrackerHealth", "Visibility"]

Visibility = Callable[[FloatArray], NDArray[np.bool_]]
"""``visible(xy_m)``: which tracker-frame points ``(T, 2)`` the sensor could see, ``(T,)``."""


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
        sensor_xy = (robot_pose.x_m, robot_pose.y_m) if robot_pose is not None else (0.0, 0.0)
        table, used_p, used_l = associate_and_update(table, persons, legs, stamp_s, visible, cfg, sensor_xy)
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
        """Whether the robot pose moved from ``before`` to ``after`` in ``dt_s`` (s) faster than the robot can."""
        cfg = self.config
        moved = before.distance_to(after)
        turned = abs(wrap_angle(after.yaw_rad - before.yaw_rad))
        return bool(
            moved > cfg.max_robot_speed_mps * dt_s + cfg.jump_tolerance_m
            or turned > cfg.max_robot_turn_radps * dt_s + cfg.jump_tolerance_rad
        )

    def _predict(self, table: TrackTable, stamp_s: float, dt_s: float) -> TrackTable:
        """Delete tracks unmeasured for over ``max_coast_s``; predict the others ``dt_s`` (s) on to ``stamp_s``.

        Tracks whose prediction is not finite or whose position std exceeds
        ``max_position_std_m`` are deleted too.
        """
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

    def _births(self, table: TrackTable, meas: MeasurementSet, evidence: FloatArray, stamp_s: float) -> TrackTable:
        """Start tentative tracks at measurements ``(D,)``; ``evidence`` ``(D,)`` is their existence log-odds."""
        cfg = self.config
        if meas.size == 0:
            return table
        keep = meas.score >= cfg.min_birth_score
        near = table.x[table.misses == 0] if not cfg.coasting_blocks_births else table.x
        if near.shape[0] and cfg.new_track_min_separation_m > 0.0:
            d = np.hypot(meas.xy_m[:, None, 0] - near[None, :, 0], meas.xy_m[:, None, 1] - near[None, :, 1])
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
        """Confirm tracks with ``confirm_hits`` hits; delete tentative ones missed over ``tentative_max_misses`` times."""
        cfg = self.config
        if table.size == 0:
            return table
        confirmed = table.confirmed | (table.hits >= cfg.confirm_hits)
        table = table.with_bookkeeping(table.hits, table.misses, table.last_hit_s, confirmed, table.log_odds)
        return table.take(confirmed | (table.misses <= cfg.tentative_max_misses))

    def _tracks(self, mask: np.ndarray) -> list[Track]:
        """The tracks selected by ``mask`` ``(T,)``, at the last scan's stamp in :attr:`frame_id`."""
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
