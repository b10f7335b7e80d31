"""A trial over DDS judged as the in-process trial is (:func:`attendant.experiments.trial.run_trial`).

The simulator node's ground truth is logged step by step (:class:`TruthLog`, the
``observer`` of :meth:`~attendant.io.ros2.sim_node.SimNode.run`) into the same
:class:`~attendant.experiments.attending_metrics.TrialLog` the in-process trial keeps, and
the episode ends on the same rule (``after_seated_s`` after the target sat down). What the
attendant decided comes off the wire (:class:`WireLog`): the recognised state on
``target/state`` and the goals on ``goal``. The outcome follows ``run_trial``'s rules on
what the wire carries (the target lock's state is not published, so ``target_lost``
cannot be told apart from ``not_settled`` over DDS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from attendant.experiments.attending_metrics import MetricsConfig, TrialLog, trial_measures
from attendant.experiments.trial import TrialResult
from attendant.sim import GroundTruth
from attendant.types import HumanState, wrap_angle

SETTLED_WINDOW_STEPS = 40
"""The robot counts as settled when it moved at most ``SETTLED_MOVE_M`` over this many last steps (as ``run_trial``)."""
SETTLED_MOVE_M = 0.05


@dataclass
class TruthLog:
    """Ground truth of every step, and the trial's end rule: ``after_seated_s`` after the target sat."""

    after_seated_s: float
    stamps_s: list[float] = field(default_factory=list)
    robot_xy: list[tuple[float, float]] = field(default_factory=list)
    target_xy: list[tuple[float, float]] = field(default_factory=list)
    target_yaw: list[float] = field(default_factory=list)
    states: list[HumanState] = field(default_factory=list)
    others: list[list[tuple[float, float]]] = field(default_factory=list)
    clearance: list[float] = field(default_factory=list)
    collided: list[bool] = field(default_factory=list)
    sat_at_s: float | None = None

    def observe(self, truth: GroundTruth) -> bool:
        """Log one step (the target where a laser sees it: between its legs); True when the trial is over."""
        t = truth.target
        legs = np.asarray(t.legs_xy_m, dtype=np.float64).mean(axis=0)
        self.stamps_s.append(truth.stamp_s)
        self.robot_xy.append((truth.robot.x_m, truth.robot.y_m))
        self.target_xy.append((float(legs[0]), float(legs[1])))
        self.target_yaw.append(t.pose.yaw_rad)
        self.states.append(t.state)
        self.others.append([(p.pose.x_m, p.pose.y_m) for p in truth.people if not p.is_target])
        self.clearance.append(min(truth.clearance_map_m, truth.clearance_seats_m))
        self.collided.append(bool(truth.robot_collision or truth.clearance_people_m < 0.0))
        if self.sat_at_s is None and t.state is HumanState.SITTING:
            self.sat_at_s = truth.stamp_s
        return self.sat_at_s is not None and truth.stamp_s - self.sat_at_s >= self.after_seated_s

    def trial_log(self) -> TrialLog:
        """The in-process trial's log of these steps."""
        n = len(self.stamps_s)
        k = len(self.others[0]) if self.others else 0
        return TrialLog(
            stamps_s=np.asarray(self.stamps_s, dtype=np.float64),
            robot_xy_m=np.asarray(self.robot_xy, dtype=np.float64).reshape(n, 2),
            target_xy_m=np.asarray(self.target_xy, dtype=np.float64).reshape(n, 2),
            target_yaw_rad=np.asarray(self.target_yaw, dtype=np.float64),
            target_state=tuple(self.states),
            others_xy_m=np.asarray(self.others, dtype=np.float64).reshape(n, k, 2),
            clearance_m=np.asarray(self.clearance, dtype=np.float64),
            collided=np.asarray(self.collided, dtype=bool),
        )


@dataclass
class WireLog:
    """What the attendant published, by frame stamp (s): its recognised states and the stamps of its goals."""

    states: dict[float, HumanState] = field(default_factory=dict)
    goal_stamps_s: list[float] = field(default_factory=list)

    def recognised_at_s(self) -> float | None:
        """The first frame the attendant said the target sits."""
        sitting = [t for t, s in self.states.items() if s is HumanState.SITTING]
        return min(sitting) if sitting else None


def _finite_or_none(value: float) -> float | None:
    return round(float(value), 4) if math.isfinite(value) else None


def trial_figures(log: TrialLog, outcome: str, recognised_at_s: float | None, sat_at_s: float | None) -> dict[str, Any]:
    """JSON-ready figures of one trial: outcome, settle time, final distance and bearing, safety."""
    m = trial_measures(log, MetricsConfig())
    rel = log.robot_xy_m[-1] - log.target_xy_m[-1]
    bearing = wrap_angle(math.atan2(float(rel[1]), float(rel[0])) - float(log.target_yaw_rad[-1]))
    return {
        "outcome": outcome,
        "sat_at_s": sat_at_s,
        "recognised_at_s": None if recognised_at_s is None else round(recognised_at_s, 3),
        "settle_time_s": _finite_or_none(m["settle_time_s"]),
        "final_distance_m": round(float(np.hypot(rel[0], rel[1])), 4),
        "final_bearing_deg": round(math.degrees(bearing), 2),
        "final_distance_error_m": _finite_or_none(m["final_distance_error_m"]),
        "final_bearing_error_deg": _finite_or_none(m["final_bearing_error_deg"]),
        "collisions": int(m["collisions"]),
        "min_clearance_m": _finite_or_none(m["min_clearance_m"]),
        "path_length_m": round(m["path_length_m"], 3),
        "sim_s": round(float(log.stamps_s[-1]), 3) if log.stamps_s.size else 0.0,
    }


def wire_outcome(truth: TruthLog, wire: WireLog, adaptive: bool) -> dict[str, Any]:
    """The outcome and figures of a trial run over DDS (``run_trial``'s rules on what the wire carries)."""
    recognised = wire.recognised_at_s()
    log = truth.trial_log()
    collisions = trial_measures(log, MetricsConfig())["collisions"]
    xy = log.robot_xy_m
    moving = bool(xy.size and np.hypot(*(xy[-1] - xy[-min(len(xy), SETTLED_WINDOW_STEPS)])) > SETTLED_MOVE_M)
    waiting = recognised is not None and any(t >= recognised for t in wire.goal_stamps_s)
    if collisions > 0:
        outcome = "collision"
    elif truth.sat_at_s is None:
        outcome = "target_never_sat"
    elif adaptive and recognised is None:
        outcome = "not_recognised"
    elif adaptive and not waiting:
        outcome = "no_waiting_position"
    elif moving:
        outcome = "not_settled"
    else:
        outcome = "settled"
    return trial_figures(log, outcome, recognised, truth.sat_at_s)


def in_process_figures(result: TrialResult) -> dict[str, Any]:
    """The same figures for an in-process :class:`TrialResult`."""
    out = trial_figures(result.log, result.outcome, result.recognised_at_s, result.sat_at_s)
    out["wall_s"] = round(result.wall_s, 3)
    return out


def compare(dds: dict[str, Any], in_process: dict[str, Any]) -> dict[str, Any]:
    """How far the DDS run is from the in-process one: same outcome, and the differences of the figures."""

    def diff(key: str) -> float | None:
        a, b = dds.get(key), in_process.get(key)
        return None if a is None or b is None else round(float(a) - float(b), 4)

    return {
        "same_outcome": dds["outcome"] == in_process["outcome"],
        "settle_time_difference_s": diff("settle_time_s"),
        "final_distance_difference_m": diff("final_distance_m"),
        "final_bearing_difference_deg": diff("final_bearing_deg"),
        "recognised_at_difference_s": diff("recognised_at_s"),
    }
