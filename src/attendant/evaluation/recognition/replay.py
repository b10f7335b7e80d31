"""Replaying a hard episode through the recogniser as the closed loop runs it: features, state machine, rise watch.

:func:`episode_features` turns every frame into the recogniser's input
(:class:`~attendant.recognition.features.StateFeatures`: the paper's features and the track's
extras from the lock's target track, the scan features from the episode's scan summary; a frame
without a locked target is missing). :func:`replay` feeds them to a
:class:`~attendant.recognition.state_machine.StateMachine` frame by frame and, as the attendant
does each cycle after recognition, watches a seated target for rising: the safety layer's
:class:`~attendant.safety.separation.SeatedTimer` says when they count as seated, and a
:class:`~attendant.recognition.torso_rise.TorsoRiseMonitor` is fed what
:class:`~attendant.system.rising.RiseWatch` would hand its monitor (the waist points around the
seated torso, kept in the episode as their count and centroid, which is all the monitor reads of
them): the closed loop runs the same monitor, which accepts the torso's points growing as it
rises into view (:mod:`attendant.recognition.torso_rise`).
"""

from __future__ import annotations

import math

import numpy as np

from attendant.evaluation.recognition.hard_episodes import SCAN_COLUMNS, HardEpisode
from attendant.evaluation.recognition.records import TRACK_COASTING, TRACK_NONE
from attendant.recognition.features import FeatureConfig, StateFeatures, features_from_arrays, seat_edge_distances
from attendant.recognition.online import WindowModel
from attendant.recognition.state_machine import StateMachine, StateMachineConfig, Transition
from attendant.recognition.torso_rise import TorsoRiseConfig, TorsoRiseMonitor
from attendant.safety.separation import SeatedTimer, SeparationConfig
from attendant.types import FloatArray, HumanState

MIN_TORSO_POINTS = 3
"""Fewer waist points than this around the track give no torso features."""

_COL = {name: i for i, name in enumerate(SCAN_COLUMNS)}


def episode_features(episode: HardEpisode, config: FeatureConfig) -> list[StateFeatures]:
    """The recogniser's input for every frame of ``episode`` (see the module docstring)."""
    feats, nearest = features_from_arrays(
        episode.track_xy_m, episode.track_vel_mps, episode.track_yaw_rad, episode.seats, config
    )
    edge = seat_edge_distances(episode.track_xy_m, episode.seats, config.max_distance_m)
    scan = episode.scan
    facing = np.array([[math.cos(s.pose.yaw_rad), math.sin(s.pose.yaw_rad)] for s in episode.seats]).reshape(-1, 2)
    torso = scan[:, [_COL["waist_dx_m"], _COL["waist_dy_m"]]]
    seen = scan[:, _COL["waist_count"]] >= MIN_TORSO_POINTS
    offset = np.full(scan.shape[0], np.nan)
    if facing.shape[0]:
        rows = np.flatnonzero(seen & (nearest >= 0))
        offset[rows] = np.sum(torso[rows] * facing[nearest[rows]], axis=1)
    width = np.where(seen, scan[:, _COL["waist_width_m"]], np.nan)
    spread = np.where(scan[:, _COL["shin_count"]] >= 2, scan[:, _COL["shin_spread_m"]], np.nan)
    out: list[StateFeatures] = []
    for i, t in enumerate(episode.stamps_s.tolist()):
        if episode.track_status[i] == TRACK_NONE:
            out.append(StateFeatures.missing(t))
            continue
        f = feats[i]
        k = int(nearest[i])
        out.append(
            StateFeatures(
                t,
                float(f[0]),
                float(f[1]),
                float(f[2]),
                episode.seats[k].seat_id if k >= 0 else None,
                bool(episode.track_status[i] == TRACK_COASTING),
                float(edge[i]),
                float(episode.track_yaw_rad[i]),
                float(offset[i]),
                float(width[i]),
                float(spread[i]),
            )
        )
    return out


class MemoModel:
    """A window model that remembers its answer for each window it has scored (replays with other thresholds).

    Args:
        model: the window model; its ``classes_`` and ``feature_names_`` are this one's.
    """

    def __init__(self, model: WindowModel) -> None:
        self.model = model
        self.classes_ = model.classes_
        self.feature_names_ = getattr(model, "feature_names_", None)
        self._seen: dict[bytes, FloatArray] = {}

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """``model.predict_proba(x)`` ``(n, Y)``, from memory for a window scored before."""
        key = np.ascontiguousarray(x).tobytes()
        if key not in self._seen:
            self._seen[key] = self.model.predict_proba(x)
        return self._seen[key]


def replay(
    episode: HardEpisode,
    frames: list[StateFeatures],
    model: WindowModel,
    machine: StateMachineConfig,
    rising: TorsoRiseConfig,
    separation: SeparationConfig,
) -> tuple[Transition, ...]:
    """The state machine's transitions over ``episode`` fed ``frames`` (from :func:`episode_features`).

    ``rising``: the rise watch's monitor; ``separation``: when the target counts as seated.
    """
    sm = StateMachine(model, machine)
    timer = SeatedTimer(separation)
    monitor = TorsoRiseMonitor(rising)
    seat_index = {s.seat_id: k for k, s in enumerate(episode.seats)}
    rise = episode.scan[:, [_COL["rise_count"], _COL["rise_x_m"], _COL["rise_y_m"]]]
    settled = False
    for i, f in enumerate(frames):
        sm.update_features(f)
        seen = episode.track_status[i] != TRACK_NONE
        k = seat_index.get(sm.seat_id or "", -1)
        if not seen or k < 0 or not settled or sm.state is not HumanState.SITTING:
            monitor.reset()
        else:
            same = int(episode.rise_seat[i]) == k
            points = np.repeat(rise[i, 1:][None, :], int(rise[i, 0]) if same else 0, axis=0)
            shift = monitor.update(
                f.stamp_s, episode.track_xy_m[i], episode.seats[k].pose.yaw_rad, points, episode.robot_xy_m[i]
            )
            if shift is not None and shift >= rising.shift_m:
                sm.rise(f.stamp_s, shift)
                monitor.reset()
                settled = False
                continue
        if seen:
            settled = timer.update(f.stamp_s, f.speed_mps, sm.state is HumanState.SITTING)
    return sm.transitions


def tracked_share(episode: HardEpisode, lo_s: float, hi_s: float) -> float:
    """Share of the frames in ``[lo_s, hi_s]`` whose locked track is measured and on the target (0 when none)."""
    inside = (episode.stamps_s >= lo_s) & (episode.stamps_s <= hi_s)
    good = inside & episode.on_target & (episode.track_status != TRACK_NONE) & (episode.track_status != TRACK_COASTING)
    return float(good.sum() / inside.sum()) if inside.any() else 0.0
