"""Objective measures of one attending trial: the counterpart of the paper's questionnaire.

The paper asked its subjects (Table II) whether being attended was comfortable (Q1), whether
the robot was considerate (Q2) and whether it acted with regard to its surroundings (Q3). Here
the same three are measured from the simulator's ground truth, centre to centre:

- comfort: time the robot spends inside the target's intimate space (< 0.45 m, Hall), and time
  it stands in front of the seated target's face (within ``face_half_angle_deg`` of the line of
  sight, closer than ``face_range_m``);
- consideration: final distance to the seated target against the 0.5 m reach of the touch
  screen, final bearing against front-left/right (+-45 deg), and whether the screen is in reach;
- awareness: minimum distance to other people, time within their 1.2 m social distance, and
  the minimum clearance between the robot's footprint and obstacles;

plus collisions, path length and the time to settle: from the moment the target is seated (the
same moment in both conditions) until the robot stays within ``settle_radius_m`` of where it
ends, zero when it is at rest by then. :func:`time_to_rest_s` measures the same from any other
moment, such as the attendant's switch to Sitting.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray, HumanState, wrap_angles
from attendant.validation import require_positive


@dataclass(frozen=True)
class MetricsConfig:
    """Thresholds of the measures (m, deg, s).

    ``arm_length_m`` and ``shoulder_half_width_m`` are an adult's at body scale 1 (shoulder to
    fingertip, about 0.65-0.75 m in anthropometric tables: the lower end, and half the shoulder
    breadth); both scale with the simulated person's ``body_scale``. ``robot_radius_m`` is the
    robot's footprint: its screen is reachable when the person's hand reaches its edge.
    ``comfort_m`` is the simulated people's own comfort model: the centre distance at which a
    robot-aware person starts to steer away from the robot (its footprint 0.3 m, the comfort
    margin 0.4 m of :class:`attendant.sim.social.SocialConfig`, a torso's half-width 0.225 m).
    ``hold_m`` is the separation the robot makes room to after a seated target rises (the
    attendant's hold distance).
    """

    intimate_m: float = 0.45
    social_m: float = 1.2
    reach_m: float = 0.5
    reach_tolerance_m: float = 0.25
    approach_angle_deg: float = 45.0
    face_half_angle_deg: float = 30.0
    face_range_m: float = 2.0
    settle_radius_m: float = 0.1
    arm_length_m: float = 0.65
    shoulder_half_width_m: float = 0.2
    robot_radius_m: float = 0.3
    comfort_m: float = 0.925
    hold_m: float = 1.0

    def __post_init__(self) -> None:
        require_positive(self, *vars(self))


@dataclass(frozen=True, eq=False)
class TrialLog:
    """What happened in one trial, one row per control cycle (``T`` rows).

    Attributes:
        stamps_s: ``(T,)`` simulation time.
        robot_xy_m: ``(T, 2)`` robot position (map frame, ground truth).
        target_xy_m: ``(T, 2)`` target position.
        target_yaw_rad: ``(T,)`` target body yaw.
        target_state: ``(T,)`` the target's true state.
        others_xy_m: ``(T, K, 2)`` other people (``K`` may be 0).
        clearance_m: ``(T,)`` distance from the robot's footprint edge to the nearest obstacle
            (map and seats); negative when overlapping.
        collided: ``(T,)`` whether the robot touched an obstacle or a person.
        target_body_xy_m: ``(T, 2)`` the target's torso centre (None: not logged).
        target_body_scale: the target's simulated body scale.
    """

    stamps_s: FloatArray
    robot_xy_m: FloatArray
    target_xy_m: FloatArray
    target_yaw_rad: FloatArray
    target_state: tuple[HumanState, ...]
    others_xy_m: FloatArray
    clearance_m: FloatArray
    collided: np.ndarray
    target_body_xy_m: FloatArray | None = None
    target_body_scale: float = 1.0


MEASURES: dict[str, tuple[str, str]] = {
    "intimate_time_s": ("comfort", "lower"),
    "face_time_s": ("comfort", "lower"),
    "final_distance_error_m": ("consideration", "lower"),
    "final_bearing_error_deg": ("consideration", "lower"),
    "screen_in_reach": ("consideration", "higher"),
    "arm_reach_margin_m": ("consideration", "higher"),
    "min_distance_to_others_m": ("awareness", "higher"),
    "social_time_s": ("awareness", "lower"),
    "others_intimate_time_s": ("awareness", "lower"),
    "others_comfort_time_s": ("awareness", "lower"),
    "min_clearance_m": ("awareness", "higher"),
    "collisions": ("safety", "lower"),
    "path_length_m": ("efficiency", "lower"),
    "settle_time_s": ("efficiency", "lower"),
}
"""Every measure: the question it answers and which direction is better."""


BY_CONSTRUCTION: dict[str, str] = {
    "final_distance_error_m": "its reference, 0.5 m, is the waiting position's own d_g",
    "final_bearing_error_deg": "its reference, 45 deg, is the waiting position's own front-left/right angle",
    "screen_in_reach": "its band around 0.5 m is the waiting position's own d_g",
    "social_time_s": "its 1.2 m is the waiting position's own social distance d_sd",
}
"""Measures whose reference is a constant of the adaptive policy itself: the adaptive condition
meets them by construction, so their differences say that the policy does what it was built to
do, not that it is better by an independent yardstick. The report and the summary flag them."""


def measure_definitions(cfg: MetricsConfig | None = None) -> dict[str, str]:
    """One line per measure of :data:`MEASURES`: what it counts, with ``cfg``'s thresholds."""
    c = cfg or MetricsConfig()
    return {
        "intimate_time_s": f"time (s) the robot's centre is within {c.intimate_m:g} m of the target's",
        "face_time_s": (
            f"time (s) the robot stands within {c.face_half_angle_deg:g} deg of the seated target's facing "
            f"and closer than {c.face_range_m:g} m"
        ),
        "final_distance_error_m": f"|final distance to the seated target - {c.reach_m:g} m| (m)",
        "final_bearing_error_deg": (
            f"|final bearing from the target's front - {c.approach_angle_deg:g} deg| (deg): front-left/right"
        ),
        "screen_in_reach": (
            f"1 when the final distance is within {c.reach_tolerance_m:g} m of {c.reach_m:g} m and the bearing "
            "is under 90 deg (in front), else 0"
        ),
        "arm_reach_margin_m": (
            f"the seated target's reach beyond the robot's edge at the end (m; {c.arm_length_m:g} m arm from the nearer "
            f"shoulder, {c.shoulder_half_width_m:g} m off the torso centre, both times the body scale; the robot's edge "
            f"{c.robot_radius_m:g} m from its centre): positive, the screen is within the arm's reach, a reference "
            "the policy does not use"
        ),
        "min_distance_to_others_m": "the closest the robot's centre came to another person's (m)",
        "social_time_s": f"time (s) within {c.social_m:g} m of another person",
        "others_intimate_time_s": (
            f"time (s) within {c.intimate_m:g} m, Hall's intimate zone, of another person (a reference the policy does not use)"
        ),
        "others_comfort_time_s": (
            f"time (s) within {c.comfort_m:g} m of another person, where the simulated people's own comfort "
            "model starts to steer them away from the robot (a reference the policy does not use)"
        ),
        "min_clearance_m": (
            "the smallest gap (m) between the robot's footprint and the map or a seat over the whole trial, "
            "its start pose included"
        ),
        "collisions": "contacts of the robot with a person or an obstacle",
        "path_length_m": "the robot's path length (m)",
        "settle_time_s": (
            f"time (s) from the moment the target is seated until the robot stays within {c.settle_radius_m:g} m "
            "of where it ends (0 when it is at rest by then)"
        ),
    }


def _dt(stamps: FloatArray) -> FloatArray:
    if stamps.shape[0] < 2:
        return np.zeros_like(stamps)
    d = np.diff(stamps)
    return np.append(d, d[-1])


def time_to_rest_s(log: TrialLog, from_s: float, radius_m: float) -> float:
    """Time (s) from ``from_s`` until the robot stays within ``radius_m`` of where it ends.

    Zero when the robot is within ``radius_m`` of its final place from ``from_s`` on; NaN for an
    empty log or a ``from_s`` after its end.
    """
    if not log.stamps_s.size or from_s > log.stamps_s[-1]:
        return math.nan
    first = int(np.searchsorted(log.stamps_s, from_s))
    away = np.hypot(*(log.robot_xy_m[first:] - log.robot_xy_m[-1]).T) > radius_m
    if not away.any():
        return 0.0
    last_away = first + int(np.nonzero(away)[0][-1])
    return max(0.0, float(log.stamps_s[min(last_away + 1, len(log.stamps_s) - 1)] - from_s))


def arm_reach_margin_m(log: TrialLog, cfg: MetricsConfig) -> float:
    """How far (m) the seated target's hand reaches beyond the robot's edge at the log's end (NaN if unknown).

    The shoulders are ``shoulder_half_width_m * scale`` either side of the torso centre, across
    the body yaw; the arm is ``arm_length_m * scale`` long; the nearer shoulder counts.
    """
    if log.target_body_xy_m is None or not log.stamps_s.size:
        return math.nan
    scale = log.target_body_scale
    centre = np.asarray(log.target_body_xy_m[-1], dtype=np.float64)
    yaw = float(log.target_yaw_rad[-1])
    across = np.array([-math.sin(yaw), math.cos(yaw)]) * cfg.shoulder_half_width_m * scale
    robot = log.robot_xy_m[-1]
    nearest = min(float(np.hypot(*(robot - (centre + side * across)))) for side in (1.0, -1.0))
    return cfg.arm_length_m * scale - (nearest - cfg.robot_radius_m)


def trial_measures(log: TrialLog, cfg: MetricsConfig | None = None) -> dict[str, float]:
    """All measures of :data:`MEASURES` for one trial (``nan`` where undefined)."""
    cfg = cfg or MetricsConfig()
    dt = _dt(log.stamps_s)
    rel = log.robot_xy_m - log.target_xy_m
    dist = np.hypot(rel[:, 0], rel[:, 1])
    bearing = wrap_angles(np.arctan2(rel[:, 1], rel[:, 0]) - log.target_yaw_rad)
    seated = np.array([s is HumanState.SITTING for s in log.target_state], dtype=bool)
    in_face = seated & (np.abs(bearing) < math.radians(cfg.face_half_angle_deg)) & (dist < cfg.face_range_m)
    out: dict[str, float] = {
        "intimate_time_s": float(np.sum(dt[dist < cfg.intimate_m])),
        "face_time_s": float(np.sum(dt[in_face])),
    }
    if seated.any():
        final_d = float(dist[-1])
        final_b = math.degrees(abs(float(bearing[-1])))
        out["final_distance_error_m"] = abs(final_d - cfg.reach_m)
        out["final_bearing_error_deg"] = abs(final_b - cfg.approach_angle_deg)
        out["screen_in_reach"] = float(abs(final_d - cfg.reach_m) <= cfg.reach_tolerance_m and final_b < 90.0)
        out["arm_reach_margin_m"] = arm_reach_margin_m(log, cfg)
        seated_at = float(log.stamps_s[int(np.argmax(seated))])
        out["settle_time_s"] = time_to_rest_s(log, seated_at, cfg.settle_radius_m)
    else:
        for key in (
            "final_distance_error_m",
            "final_bearing_error_deg",
            "screen_in_reach",
            "arm_reach_margin_m",
            "settle_time_s",
        ):
            out[key] = math.nan
    if log.others_xy_m.size:
        d_others = np.linalg.norm(log.others_xy_m - log.robot_xy_m[:, None, :], axis=2).min(axis=1)
        out["min_distance_to_others_m"] = float(d_others.min())
        out["social_time_s"] = float(np.sum(dt[d_others < cfg.social_m]))
        out["others_intimate_time_s"] = float(np.sum(dt[d_others < cfg.intimate_m]))
        out["others_comfort_time_s"] = float(np.sum(dt[d_others < cfg.comfort_m]))
    else:
        out["min_distance_to_others_m"] = math.nan
        out["social_time_s"] = 0.0
        out["others_intimate_time_s"] = 0.0
        out["others_comfort_time_s"] = 0.0
    out["min_clearance_m"] = float(np.min(log.clearance_m)) if log.clearance_m.size else math.nan
    starts = np.diff(log.collided.astype(np.int8), prepend=0) > 0
    out["collisions"] = float(np.count_nonzero(starts))
    steps = np.diff(log.robot_xy_m, axis=0)
    out["path_length_m"] = float(np.sum(np.hypot(steps[:, 0], steps[:, 1]))) if len(steps) else 0.0
    return out
