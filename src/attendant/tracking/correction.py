"""One scan's measurement step of the tracker: association, then batched UKF updates.

Steps 3 and 4 of :meth:`~attendant.tracking.tracker.PeopleTracker.update`:

- Association in two rounds (confirmed tracks first, then tentative ones): legs go to
  tracks, two at most per track (Hungarian over two slots per track, Mahalanobis gate);
  person detections go to tracks without legs by global nearest neighbour (one
  assignment over all tracks, tentative ones at a cost ``tentative_person_cost``; or
  confirmed tracks first when that is ``None``); torso yaw goes to the nearest track.
- Batched UKF updates of the tracks ``[x_m, y_m, vx_mps, vy_mps, yaw_rad]``: position
  ``(x_m, y_m)``, and torso yaw (rad) when measured (half-turn resolved by the walking
  direction or the current estimate; yaw moves only the yaw estimate); hit and miss
  counts and the existence log-odds follow.
"""

from __future__ import annotations

import numpy as np

from attendant.tracking import ukf
from attendant.tracking.association import assign, assign_legs, gated_costs, shadowed
from attendant.tracking.existence import kinematic_log_odds, score_log_odds, update_log_odds
from attendant.tracking.measurements import LegSet, MeasurementSet, resolve_half_turn
from attendant.tracking.motion import STATE_ANGLES
from attendant.tracking.table import BoolArray, TrackTable
from attendant.tracking.tracker_config import TrackerConfig
from attendant.types import FloatArray

_POSITION_ONLY = np.array([False, False])
_POSITION_YAW = np.array([False, False, True])
_YAW_ONLY = np.array([True])
# Torso yaw moves only the yaw estimate: people turn the torso (to sit, to look) without
# changing course, so it must not steer position or velocity through their correlation.
_GAIN_POSITION_YAW = np.ones((5, 3), dtype=bool)
_GAIN_POSITION_YAW[0:4, 2] = False
_GAIN_YAW_ONLY = np.array([[False], [False], [False], [False], [True]])


def _h_position(points: FloatArray) -> FloatArray:
    """Measured position ``(T, K, 2)`` (m) of sigma points ``(T, K, 5)``."""
    return points[:, :, 0:2]


def _h_position_yaw(points: FloatArray) -> FloatArray:
    """Measured position (m) and yaw (rad) ``(T, K, 3)`` of sigma points ``(T, K, 5)``."""
    return points[:, :, [0, 1, 4]]


def _h_yaw(points: FloatArray) -> FloatArray:
    """Measured yaw ``(T, K, 1)`` (rad) of sigma points ``(T, K, 5)``."""
    return points[:, :, 4:5]


def associate_and_update(
    table: TrackTable,
    persons: MeasurementSet,
    legs: LegSet,
    stamp_s: float,
    visible: BoolArray,
    config: TrackerConfig,
    sensor_xy_m: tuple[float, float] = (0.0, 0.0),
) -> tuple[TrackTable, BoolArray, BoolArray]:
    """Associate legs, persons and torso yaw with the ``T`` tracks of ``table`` and update them.

    Args:
        table: the tracks, predicted to ``stamp_s``.
        persons: the scan's ``P`` person measurements; legs: its ``L`` legs (fixed frame).
        stamp_s: the scan's stamp (s).
        visible: ``(T,)`` the tracks the sensor could see (a miss lowers only their existence).
        config: the tracker's parameters.
        sensor_xy_m: where the sensor is (fixed frame, m): a coasting track takes no
            measurement in its shadow (``config.shadow_margin_m``, :func:`shadowed`).

    Returns:
        The updated table and the masks of the persons ``(P,)`` and legs ``(L,)`` that
        were associated (the others may start tracks).
    """
    cfg = config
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
        return _missed(table, visible, cfg), used_p, used_l
    pos_xy, pos_cov = table.x[:, 0:2], table.p[:, 0:2, 0:2]
    coast_s = stamp_s - table.last_hit_s

    def unshadowed(meas_xy: FloatArray) -> BoolArray | None:
        if cfg.shadow_margin_m is None:
            return None
        shade = shadowed(
            pos_xy,
            table.x[:, 2:4],
            np.where(table.misses > 0, coast_s, 0.0),
            cfg.motion.coast_velocity_time_s,
            sensor_xy_m,
            meas_xy,
            cfg.shadow_margin_m,
            cfg.shadow_width_m,
        )
        return np.asarray(~shade)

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
        clear = unshadowed(persons.xy_m)
        if clear is not None:
            ok &= clear
        if cfg.tentative_person_cost is not None:
            # one assignment over every track: a tentative track that explains a detection
            # well wins it from a confirmed track that coasts with a wide prediction
            cost = cost + np.where(table.confirmed, 0.0, cfg.tentative_person_cost)[:, None]
            rounds: tuple[BoolArray, ...] = (np.ones(n, dtype=bool),)
        else:
            rounds = (table.confirmed, ~table.confirmed)
        for round_mask in rounds:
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


def _missed(table: TrackTable, visible: BoolArray, config: TrackerConfig) -> TrackTable:
    """Every track missed this scan: existence falls (for the ``visible`` ones ``(T,)``), misses count up."""
    missed = np.zeros(table.size, dtype=bool)
    return table.with_bookkeeping(
        hits=table.hits,
        misses=table.misses + 1,
        last_hit_s=table.last_hit_s,
        confirmed=table.confirmed,
        log_odds=update_log_odds(table.log_odds, missed, np.zeros(table.size), visible, config.existence),
    )
