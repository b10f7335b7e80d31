"""Global nearest-neighbour data association with Mahalanobis gating.

For track ``t`` with predicted position covariance ``P_t`` ``(2, 2)`` and measurement
``d`` with noise ``R_d``, the innovation covariance is ``S = P_t + R_d`` and the squared
Mahalanobis distance ``d2 = nu^T S^-1 nu``. A pair is admissible when ``d2 <= gate_chi2``
and the Euclidean distance is at most the track's ``max_distance_m`` (which grows
while a track coasts). The assignment minimises the
summed cost over admissible pairs (Hungarian method, ``scipy.optimize.linear_sum_assignment``);
the cost is ``d2`` or, with ``use_log_det``, the negative log-likelihood ``d2 + ln det S``,
which stops an uncertain (coasting) track from claiming measurements a confident track
explains better. :func:`shadowed` keeps a coasting track off the person who hides it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from attendant.types import FloatArray

IntArray = NDArray[np.int64]

_FORBIDDEN = 1e9


def gated_costs(
    track_xy_m: FloatArray,
    track_cov_m2: FloatArray,
    meas_xy_m: FloatArray,
    meas_var_m2: FloatArray,
    gate_chi2: float,
    max_distance_m: FloatArray,
    use_log_det: bool,
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Association costs and admissibility of every track-measurement pair.

    Args:
        track_xy_m: ``(T, 2)`` predicted positions; track_cov_m2: ``(T, 2, 2)`` their covariances.
        meas_xy_m: ``(D, 2)`` measured positions; meas_var_m2: ``(D,)`` isotropic noise variances.
        max_distance_m: ``(T,)`` Euclidean cap per track.

    Returns:
        ``cost`` ``(T, D)`` and ``admissible`` ``(T, D)``.
    """
    dx = meas_xy_m[None, :, 0] - track_xy_m[:, None, 0]
    dy = meas_xy_m[None, :, 1] - track_xy_m[:, None, 1]
    a = track_cov_m2[:, None, 0, 0] + meas_var_m2[None, :]
    b = track_cov_m2[:, None, 0, 1] + np.zeros_like(meas_var_m2)[None, :]
    c = track_cov_m2[:, None, 1, 1] + meas_var_m2[None, :]
    det = np.maximum(a * c - b * b, 1e-12)
    d2 = (c * dx * dx - 2.0 * b * dx * dy + a * dy * dy) / det
    admissible = (d2 <= gate_chi2) & (dx * dx + dy * dy <= (max_distance_m**2)[:, None])
    cost = d2 + np.log(det) if use_log_det else d2
    return np.asarray(cost), np.asarray(admissible)


def assign(cost: FloatArray, admissible: NDArray[np.bool_]) -> tuple[IntArray, IntArray]:
    """Minimum-cost one-to-one assignment restricted to admissible pairs.

    Args:
        cost: ``(T, D)``; admissible: ``(T, D)``.

    Returns:
        Matched track indices ``(M,)`` and measurement indices ``(M,)``.
    """
    if cost.size == 0 or not admissible.any():
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    rows_any = np.flatnonzero(admissible.any(axis=1))
    cols_any = np.flatnonzero(admissible.any(axis=0))
    sub_ok = admissible[np.ix_(rows_any, cols_any)]
    sub = np.where(sub_ok, cost[np.ix_(rows_any, cols_any)], _FORBIDDEN)
    r, c = linear_sum_assignment(sub)
    keep = sub_ok[r, c]
    return rows_any[r[keep]].astype(np.int64), cols_any[c[keep]].astype(np.int64)


def assign_legs(
    track_xy_m: FloatArray,
    track_cov_m2: FloatArray,
    leg_xy_m: FloatArray,
    leg_spread_var_m2: float,
    gate_chi2: float,
    max_distance_m: FloatArray,
    max_pair_distance_m: float,
    allowed_tracks: NDArray[np.bool_],
) -> dict[int, tuple[int, ...]]:
    """Give each track up to two legs: a Hungarian assignment over two slots per track.

    A leg lies within about a stride of its person's centre, so the innovation
    covariance of a leg is ``P_t + leg_spread_var_m2 I``. The second slot of a track
    costs 1 more than the first (one leg each is preferred when two tracks compete for
    legs); two legs of one track farther apart than ``max_pair_distance_m`` keep only
    the nearer one.

    Args:
        track_xy_m: ``(T, 2)``; track_cov_m2: ``(T, 2, 2)``; leg_xy_m: ``(L, 2)``.
        max_distance_m: ``(T,)`` Euclidean cap per track; allowed_tracks: ``(T,)`` tracks
            taking part.

    Returns:
        ``{track index: (leg indices,)}`` for the tracks that got legs.
    """
    t, n_legs = track_xy_m.shape[0], leg_xy_m.shape[0]
    if t == 0 or n_legs == 0 or not allowed_tracks.any():
        return {}
    cost, ok = gated_costs(
        track_xy_m,
        track_cov_m2,
        leg_xy_m,
        np.full(n_legs, leg_spread_var_m2),
        gate_chi2,
        max_distance_m,
        use_log_det=False,
    )
    ok &= allowed_tracks[:, None]
    slots_cost = np.concatenate([cost, cost + 1.0])
    slots_ok = np.concatenate([ok, ok])
    rows, cols = assign(slots_cost, slots_ok)
    out: dict[int, list[int]] = {}
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        out.setdefault(r % t, []).append(c)
    result: dict[int, tuple[int, ...]] = {}
    for ti, legs in out.items():
        if len(legs) == 2 and math.dist(leg_xy_m[legs[0]], leg_xy_m[legs[1]]) > max_pair_distance_m:
            legs = [min(legs, key=lambda j: cost[ti, j])]
        result[ti] = tuple(sorted(legs))
    return result


def shadowed(
    track_xy_m: FloatArray,
    track_v_mps: FloatArray,
    coast_s: FloatArray,
    coast_velocity_time_s: float,
    sensor_xy_m: tuple[float, float],
    meas_xy_m: FloatArray,
    margin_m: float,
    width_m: float,
) -> NDArray[np.bool_]:
    """Which measurements lie in front of a coasting track, where whoever hides it stands, ``(T, D)``.

    A track unseen for ``coast_s`` ``(T,)`` (s; 0: measured last scan, never shadowed) was
    last measured at about ``x - v tau (exp(coast_s / tau) - 1)``, its prediction ``x``
    ``(T, 2)`` and velocity ``v`` ``(T, 2)`` (m, m/s) having decayed with time constant
    ``tau`` = ``coast_velocity_time_s`` since. A measurement ``(D, 2)`` is in its shadow
    when, seen from ``sensor_xy_m``, it lies within ``width_m`` of the line of sight to the
    prediction and nearer to the sensor, by ``margin_m`` or more, than each of the
    prediction, the last measured position, and where the person would be had they walked
    on at the velocity last measured (someone walking towards the sensor): it is not the
    person (who stopped, slowed down or walked on) but whoever hides them (m throughout).
    """
    t, d = track_xy_m.shape[0], meas_xy_m.shape[0]
    out = np.zeros((t, d), dtype=bool)
    coasting = coast_s > 0.0
    if t == 0 or d == 0 or not coasting.any():
        return out
    sx, sy = sensor_xy_m
    ratio = np.minimum(coast_s, 20.0 * coast_velocity_time_s) / coast_velocity_time_s
    last = track_xy_m - track_v_mps * (coast_velocity_time_s * np.expm1(ratio))[:, None]
    walked = last + track_v_mps * (np.exp(ratio) * coast_s)[:, None]  # on at the velocity last measured
    rel = track_xy_m - np.array([sx, sy])
    reach = np.hypot(rel[:, 0], rel[:, 1])
    ref = np.minimum(reach, np.hypot(last[:, 0] - sx, last[:, 1] - sy))
    ref = np.minimum(ref, np.hypot(walked[:, 0] - sx, walked[:, 1] - sy))
    ux = rel[:, 0] / np.maximum(reach, 1e-9)
    uy = rel[:, 1] / np.maximum(reach, 1e-9)
    mx = meas_xy_m[None, :, 0] - sx
    my = meas_xy_m[None, :, 1] - sy
    along = mx * ux[:, None] + my * uy[:, None]
    across = np.abs(my * ux[:, None] - mx * uy[:, None])
    out = (along > 0.0) & (along <= (ref - margin_m)[:, None]) & (across <= width_m)
    return np.asarray(out & (coasting & (reach > 1e-9))[:, None])
