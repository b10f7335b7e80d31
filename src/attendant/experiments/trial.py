"""One attending trial: the full stack driving the simulated robot through a scenario.

The attendant sees only the simulated scans and odometry; the ground truth is logged
beside it for the measures (:mod:`attendant.experiments.attending_metrics`). A trial runs
the target's whole script: it ends at the scenario's duration, or, for a script that ends
seated, ``after_seated_s`` after the target sat down for its last sitting (the first for a
script with one), whichever comes first, and always with a defined outcome (see
:data:`OUTCOMES`). Each sitting episode is measured on its own (:func:`sitting_episodes`),
every time the attendant entered Sitting is listed and checked against the truth
(:func:`recognised_sittings`), and every contact of the robot is listed (:func:`contact_event`).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from attendant.behaviour.actions import seated_pose
from attendant.behaviour.waiting_position import WaitingPosition
from attendant.evaluation.recognition.events import EventConfig
from attendant.experiments.attending_metrics import MetricsConfig, TrialLog, time_to_rest_s, trial_measures
from attendant.recognition.online import WindowModel
from attendant.recognition.state_machine import Transition
from attendant.sim.config import RobotConfig, SimConfig
from attendant.sim.env import GroundTruth, SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import MAX_SPEED_MPS, AttendantConfig
from attendant.system.output import StackOutput
from attendant.system.report import CycleReport
from attendant.system.stages import StateMachineRecogniser
from attendant.types import FloatArray, HumanState, LaserScan, LockState, Odometry, Pose2D
from attendant.validation import require_positive
from attendant.world.scenario import Scenario, Sit

OUTCOMES = {
    "settled": "the target sat and the robot came to rest",
    "collision": "the robot touched a person or an obstacle",
    "target_never_sat": "the target did not sit within the trial",
    "not_recognised": "the target sat but the attendant never recognised it (adaptive only)",
    "no_waiting_position": "the attendant recognised the sitting but found no free, reachable waiting position",
    "target_lost": "the attendant lost the target and stopped",
    "not_settled": "the robot was still moving when the trial ended",
}
"""Every outcome a trial can end in."""


@dataclass(frozen=True)
class TrialConfig:
    """How a trial runs.

    Attributes:
        after_seated_s: the trial ends this long after the target sat down (s).
        steady_after_s: the steady follow distance counts from this long after the target
            set off (s).
        metrics, attendant: the measures' and the attendant's configuration.
    """

    after_seated_s: float = 12.0
    steady_after_s: float = 3.0
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    attendant: AttendantConfig = field(default_factory=AttendantConfig)

    def __post_init__(self) -> None:
        require_positive(self, "after_seated_s", "steady_after_s")


@dataclass(frozen=True, eq=False)
class TrialResult:
    """What a trial produced.

    Attributes:
        scenario: scenario name; subject: subject index; adaptive: the condition.
        outcome: one of :data:`OUTCOMES`.
        measures: every measure of :data:`~attendant.experiments.attending_metrics.MEASURES`.
        log: the ground-truth log the measures were computed from.
        robot_estimate_xy_m: ``(T, 2)`` the attendant's own pose estimate.
        states: ``(T,)`` the recognised state per cycle.
        waiting_xy_m: the last waiting position chosen, None if none.
        waiting: that search's full result (score maps included), None if none.
        waiting_scene: the target, the others and the robot (map frame, as the attendant
            believed) that search was made for.
        sat_at_s: when the target's hips reached the seat (truth), None if never.
        arrived_at_s: when the target ended their walk at the seat, before turning and
            lowering themselves (truth), None if they never sat.
        recognised_at_s: when the attendant entered Sitting, None if never.
        settle_after_switch_s: time from that switch until the robot came to rest (s), as
            ``settle_time_s`` counts it from the target's seating; NaN without a switch.
        follow_distance_m: median robot-target distance while the target walked.
        follow_distance_steady_m: the same once the target had walked for
            ``TrialConfig.steady_after_s`` (the robot set off and caught up).
        cycle_ms: ``(T,)`` wall time of each attendant cycle (ms).
        sim_s / wall_s: simulated and wall-clock duration (s).
        sittings: one entry per time the target sat (:func:`sitting_episodes`).
        contacts: one entry per contact of the robot (:func:`contact_event`).
        recognised_sittings: one entry per time the attendant entered Sitting, false ones
            flagged (:func:`recognised_sittings`; none without adaptation).
    """

    scenario: str
    subject: int
    adaptive: bool
    outcome: str
    measures: dict[str, float]
    log: TrialLog
    robot_estimate_xy_m: FloatArray
    states: tuple[HumanState, ...]
    waiting_xy_m: tuple[float, float] | None
    waiting: WaitingPosition | None
    waiting_scene: tuple[Pose2D, tuple[Pose2D, ...], Pose2D] | None
    sat_at_s: float | None
    arrived_at_s: float | None
    recognised_at_s: float | None
    settle_after_switch_s: float
    follow_distance_m: float
    follow_distance_steady_m: float
    cycle_ms: FloatArray
    sim_s: float
    wall_s: float
    sittings: tuple[dict[str, Any], ...] = ()
    contacts: tuple[dict[str, Any], ...] = ()
    recognised_sittings: tuple[dict[str, Any], ...] = ()

    @property
    def false_sittings(self) -> int:
        """How often the attendant entered Sitting while the target was not sitting down on that seat."""
        return sum(bool(e["false"]) for e in self.recognised_sittings)

    def summary(self) -> dict[str, Any]:
        """A JSON-ready digest (no per-cycle arrays)."""
        return {
            "scenario": self.scenario,
            "subject": self.subject,
            "condition": "with" if self.adaptive else "without",
            "outcome": self.outcome,
            "measures": {k: (None if not math.isfinite(v) else v) for k, v in self.measures.items()},
            "waiting_xy_m": self.waiting_xy_m,
            "sat_at_s": self.sat_at_s,
            "recognised_at_s": self.recognised_at_s,
            "recognition_latency_s": (
                None
                if self.arrived_at_s is None or self.recognised_at_s is None
                else self.recognised_at_s - self.arrived_at_s
            ),
            "recognition_latency_from_seated_s": (
                None if self.sat_at_s is None or self.recognised_at_s is None else self.recognised_at_s - self.sat_at_s
            ),
            "settle_after_switch_s": (
                None if not math.isfinite(self.settle_after_switch_s) else self.settle_after_switch_s
            ),
            "follow_distance_m": None if not math.isfinite(self.follow_distance_m) else self.follow_distance_m,
            "follow_distance_steady_m": (
                None if not math.isfinite(self.follow_distance_steady_m) else self.follow_distance_steady_m
            ),
            "cycle_ms_median": float(np.median(self.cycle_ms)) if self.cycle_ms.size else None,
            "sim_s": self.sim_s,
            "wall_s": self.wall_s,
            "sittings": [_json_ready(e) for e in self.sittings],
            "contacts": list(self.contacts),
            "recognised_sittings": [_json_ready(e) for e in self.recognised_sittings],
            "false_sittings": self.false_sittings,
        }


def _json_ready(entry: dict[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in entry.items()}


FAULT_WINDOW_S = 0.5
"""A contact is the robot's fault when it moved towards the person within this long before it (s)."""

FAULT_SPEED_MPS = 0.05
"""Moving towards the person faster than this (m/s) counts as moving towards them."""


def map_velocity(truth: GroundTruth) -> tuple[float, float]:
    """The robot's true velocity in the map frame (m/s)."""
    c, s = math.cos(truth.robot.yaw_rad), math.sin(truth.robot.yaw_rad)
    tw = truth.robot_twist
    return c * tw.vx_mps - s * tw.vy_mps, s * tw.vx_mps + c * tw.vy_mps


def contact_event(
    truth: GroundTruth, recent: Sequence[GroundTruth] = (), aware_ids: frozenset[str] = frozenset()
) -> dict[str, Any]:
    """One contact of the robot at ``truth``: when (s), where (m), with whom, who was moving (m/s), and whose fault.

    ``fault`` is ``"robot"`` when, in ``recent`` (the ground truth of the last
    :data:`FAULT_WINDOW_S`, this step included), the robot moved towards the person it touched
    faster than :data:`FAULT_SPEED_MPS` (``robot_towards_mps`` is the fastest it did), else
    ``"person"``: the robot was at rest or moving away and the person walked into it. A
    contact with an obstacle is always the robot's. ``person_aware``: the person touched is
    robot-aware (one of ``aware_ids``).
    """
    robot_speed = math.hypot(truth.robot_twist.vx_mps, truth.robot_twist.vy_mps)
    event: dict[str, Any] = {"t_s": truth.stamp_s, "x_m": truth.robot.x_m, "y_m": truth.robot.y_m}
    if truth.clearance_people_m < 0.0 and truth.people:
        nearest = min(
            truth.people, key=lambda p: math.hypot(p.pose.x_m - truth.robot.x_m, p.pose.y_m - truth.robot.y_m)
        )
        towards = -math.inf
        for past in (*recent, truth):
            dx, dy = nearest.pose.x_m - past.robot.x_m, nearest.pose.y_m - past.robot.y_m
            d = math.hypot(dx, dy)
            if d > 1e-9:
                vx, vy = map_velocity(past)
                towards = max(towards, (vx * dx + vy * dy) / d)
        event.update(
            {
                "with": nearest.person_id,
                "person_speed_mps": math.hypot(*nearest.velocity_xy_mps),
                "person_state": nearest.state.value,
                "robot_towards_mps": towards,
                "fault": "robot" if towards > FAULT_SPEED_MPS else "person",
                "person_aware": nearest.person_id in aware_ids,
            }
        )
    else:
        event.update({"with": "obstacle", "fault": "robot"})
    event["robot_speed_mps"] = robot_speed
    return event


SITTING_MEASURES = (
    "final_distance_error_m",
    "final_bearing_error_deg",
    "screen_in_reach",
    "arm_reach_margin_m",
    "settle_time_s",
)
"""The measures of :func:`~attendant.experiments.attending_metrics.trial_measures` taken per sitting episode."""


def _slice_log(log: TrialLog, lo: int, hi: int) -> TrialLog:
    return TrialLog(
        stamps_s=log.stamps_s[lo:hi],
        robot_xy_m=log.robot_xy_m[lo:hi],
        target_xy_m=log.target_xy_m[lo:hi],
        target_yaw_rad=log.target_yaw_rad[lo:hi],
        target_state=log.target_state[lo:hi],
        others_xy_m=log.others_xy_m[lo:hi],
        clearance_m=log.clearance_m[lo:hi],
        collided=log.collided[lo:hi],
        target_body_xy_m=None if log.target_body_xy_m is None else log.target_body_xy_m[lo:hi],
        target_body_scale=log.target_body_scale,
    )


def sitting_episodes(
    log: TrialLog, states: tuple[HumanState, ...], seat_ids: tuple[str | None, ...], cfg: MetricsConfig
) -> tuple[dict[str, Any], ...]:
    """Each time the target sat: its seat, when (s), recognition, and the measures over that episode alone.

    An episode runs from the end of the previous one (or the start) to when the target's hips
    left the seat (or the end of the trial). ``states`` ``(T,)`` is the attendant's recognised
    state and ``seat_ids`` ``(T,)`` the seat the target was on, per row of ``log``. Per
    episode: ``recognised_at_s`` (the attendant's first Sitting in it), the measures of
    :data:`SITTING_MEASURES` at its end, and, when the target stood up, ``stood_at_s``,
    ``standing_recognised_after_s`` (until the attendant left Sitting),
    ``robot_moved_after_s`` (until the robot moved on, over 0.1 m from where it waited),
    ``at_hold_after_s`` (until the robot was ``cfg.hold_m`` or farther from the target's legs;
    0 when it already was), ``walked_at_s`` (when the target set off walking) and
    ``following_after_s`` (from then until the attendant, recognising them as walking, had
    moved 0.2 m from where it stood when they set off).
    """
    seated = np.array([s is HumanState.SITTING for s in log.target_state], dtype=bool)
    edges = np.diff(seated.astype(np.int8), prepend=0, append=0)
    starts, ends = np.nonzero(edges > 0)[0], np.nonzero(edges < 0)[0]
    out: list[dict[str, Any]] = []
    lo = 0
    for k, (a, b) in enumerate(zip(starts, ends, strict=True)):
        hi = len(log.stamps_s) if k == len(starts) - 1 or b >= len(log.stamps_s) else int(b)
        window = _slice_log(log, lo, hi)
        measures = trial_measures(window, cfg)
        sitting = [i for i in range(lo, hi) if states[i] is HumanState.SITTING]
        entry: dict[str, Any] = {
            "seat_id": seat_ids[a],
            "sat_at_s": float(log.stamps_s[a]),
            "recognised_at_s": float(log.stamps_s[sitting[0]]) if sitting else None,
            **{m: measures[m] for m in SITTING_MEASURES},
            "stood_at_s": None,
            "standing_recognised_after_s": None,
            "robot_moved_after_s": None,
            "at_hold_after_s": None,
            "walked_at_s": None,
            "following_after_s": None,
        }
        if b < len(log.stamps_s):
            t_up = float(log.stamps_s[b])
            entry["stood_at_s"] = t_up
            later = [i for i in range(b, len(states)) if states[i] is not HumanState.SITTING]
            if sitting and later:
                entry["standing_recognised_after_s"] = float(log.stamps_s[later[0]]) - t_up
            moved = np.nonzero(np.hypot(*(log.robot_xy_m[b:] - log.robot_xy_m[b]).T) > 0.1)[0]
            if moved.size:
                entry["robot_moved_after_s"] = float(log.stamps_s[b + int(moved[0])]) - t_up
            apart = np.nonzero(np.hypot(*(log.robot_xy_m[b:] - log.target_xy_m[b:]).T) >= cfg.hold_m)[0]
            if apart.size:
                entry["at_hold_after_s"] = float(log.stamps_s[b + int(apart[0])]) - t_up
            entry.update(_following_again(log, states, int(b)))
        out.append(entry)
        lo = hi
    return tuple(out)


FOLLOWING_MOVED_M = 0.2
"""The robot follows again once it has moved this far (m) since the target set off, recognising them as walking."""


def _following_again(log: TrialLog, states: tuple[HumanState, ...], stood: int) -> dict[str, float | None]:
    """When the target set off walking after rising at row ``stood``, and how soon the robot followed (s)."""
    walking = [i for i in range(stood, len(log.target_state)) if log.target_state[i] is HumanState.WALKING]
    if not walking:
        return {"walked_at_s": None, "following_after_s": None}
    w = walking[0]
    t_walk = float(log.stamps_s[w])
    moved = np.hypot(*(log.robot_xy_m[w:] - log.robot_xy_m[w]).T) > FOLLOWING_MOVED_M
    follows = [k for k in np.nonzero(moved)[0] if states[w + int(k)] is HumanState.WALKING]
    after = float(log.stamps_s[w + int(follows[0])]) - t_walk if follows else None
    return {"walked_at_s": t_walk, "following_after_s": after}


SIT_EARLY_S = -EventConfig().sit_window_s[0]
"""A sitting recognised this long (s) before the target arrived at the seat still counts, as in the recognition benchmark."""


def true_sittings(log: TrialLog, seat_ids: tuple[str | None, ...]) -> list[tuple[str | None, float, float]]:
    """Each time the target sat: ``(seat, from_s, to_s)``, the span a recognition of it may fall in.

    From :data:`SIT_EARLY_S` before the arrival at the seat (the last walking frame before the
    hips reached it) until the hips left it (the end of the log when they never did).
    ``seat_ids`` ``(T,)``: the seat the target was on, per row of ``log``.
    """
    seated = np.array([s is HumanState.SITTING for s in log.target_state], dtype=bool)
    edges = np.diff(seated.astype(np.int8), prepend=0, append=0)
    starts, ends = np.nonzero(edges > 0)[0], np.nonzero(edges < 0)[0]
    out: list[tuple[str | None, float, float]] = []
    previous_end = 0
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        walked = [i for i in range(previous_end, a) if log.target_state[i] is HumanState.WALKING]
        arrival = float(log.stamps_s[walked[-1] if walked else a])
        until = float(log.stamps_s[b]) if b < len(log.stamps_s) else math.inf
        out.append((seat_ids[a], arrival - SIT_EARLY_S, until))
        previous_end = b
    return out


def recognised_sittings(
    transitions: Sequence[Transition], log: TrialLog, seat_ids: tuple[str | None, ...]
) -> tuple[dict[str, Any], ...]:
    """Each time the attendant entered Sitting: when (s), on which seat, by which rule, and whether it was false.

    An entry is true when the target sat on that seat and the entry falls in the span of
    :func:`true_sittings` (from shortly before they arrived at it until they stood up); otherwise
    it is ``false``: the target was not sitting down at all, or on another seat
    (``target_seat_id`` names the seat they were sitting on then, None for none).
    """
    spans = true_sittings(log, seat_ids)
    out: list[dict[str, Any]] = []
    for t in transitions:
        if t.to_state is not HumanState.SITTING:
            continue
        sat_on = [seat for seat, lo, hi in spans if lo <= t.stamp_s <= hi]
        out.append(
            {
                "t_s": t.stamp_s,
                "seat_id": t.seat_id,
                "reason": t.reason,
                "target_seat_id": sat_on[0] if sat_on else None,
                "false": t.seat_id is None or t.seat_id not in sat_on,
            }
        )
    return tuple(out)


def _target_xy(truth: GroundTruth) -> tuple[FloatArray, float]:
    """The target's position as a laser sees it (between the legs) and its body yaw."""
    t = truth.target
    return np.asarray(t.legs_xy_m, dtype=np.float64).mean(axis=0), t.pose.yaw_rad


class TrialRecorder(Protocol):
    """Where a trial's frames go while it runs (a rosbag2 folder: ``attendant.io.trial_recording``)."""

    def frame(self, stamp_s: float, scans: Sequence[LaserScan], odometry: Odometry, output: StackOutput) -> None:
        """Record one frame: the scans and odometry the attendant got at ``stamp_s`` (s) and what it decided."""
        ...

    def close(self) -> None:
        """Finish the recording (it is complete and readable after this)."""
        ...


TrialRecording = Callable[[Path, Scenario], TrialRecorder]
"""Opens the recording of one trial at a path, the scenario's map written first."""


def _steady_median(stamps_s: ArrayLike, distances_m: ArrayLike, after_s: float) -> float:
    """Median of the distances ``(N,)`` from ``after_s`` after the first walking frame on (NaN if none)."""
    t = np.asarray(stamps_s, dtype=np.float64)
    if not t.size:
        return math.nan
    late = np.asarray(distances_m, dtype=np.float64)[t >= t[0] + after_s]
    return float(np.median(late)) if late.size else math.nan


def sim_config_for(attendant: AttendantConfig) -> SimConfig:
    """The simulator settings of the experiments: a base as fast as the attendant's limit."""
    return SimConfig(robot=RobotConfig(max_speed_mps=max(MAX_SPEED_MPS, attendant.planner.max_speed_mps)))


def run_trial(
    scenario: Scenario,
    seed: int,
    adaptive: bool,
    model: WindowModel | None = None,
    cfg: TrialConfig | None = None,
    subject: int = 0,
    record: Path | None = None,
    open_recording: TrialRecording | None = None,
) -> TrialResult:
    """Run one trial; never raises for what happens inside the loop (it is the outcome).

    ``model``: the window model the adaptive attendant's state machine scores (the shipped HCRF
    when None), with the thresholds of ``cfg.attendant.state_machine``.

    With ``record``, the trial is also written by ``open_recording`` at that path (a rosbag2
    folder in MCAP with ``attendant.io.trial_recording.open_trial_recording``: scans, odometry,
    the map, and the attendant's commands, people, state and goals on the ROS 2 nodes' topics).
    """
    if record is not None and open_recording is None:
        raise ValueError("record needs open_recording: what writes the trial's frames")
    cfg = cfg or TrialConfig()
    att_cfg = AttendantConfig(**{**cfg.attendant.__dict__, "adaptive": adaptive})
    env = SimEnv(scenario, sim_config_for(att_cfg))
    obs = env.reset(seed)
    truth = env.truth()
    attendant = build_attendant(
        scenario.grid, scenario.seats, att_cfg, initial_pose=scenario.robot_start, seed=seed, model=model
    )
    n_others = len(truth.people) - 1
    rows: dict[str, list[Any]] = {
        k: [] for k in ("t", "robot", "target", "yaw", "body", "state", "others", "clear", "hit")
    }
    est: list[tuple[float, float]] = []
    states: list[HumanState] = []
    cycle_ms: list[float] = []
    sat_at: float | None = None
    arrived_at: float | None = None
    recognised_at: float | None = None
    last: CycleReport | None = None
    waiting: WaitingPosition | None = None
    waiting_scene: tuple[Pose2D, tuple[Pose2D, ...], Pose2D] | None = None
    recorder = open_recording(record, scenario) if record is not None and open_recording is not None else None
    aware_ids = frozenset(p.person_id for p in (scenario.target, *scenario.others) if p.aware)
    sits = sum(isinstance(a, Sit) for a in scenario.target.script)
    ends_seated = scenario.final_target_pose() is not None
    seat_ids: list[str | None] = []
    contacts: list[dict[str, Any]] = []
    recent: deque[GroundTruth] = deque()
    seated_since: float | None = None
    sittings_begun = 0
    wall0 = time.perf_counter()
    steps = round(scenario.duration_s / env.dt_s)
    for _ in range(steps):
        t0 = time.perf_counter()
        report = attendant.cycle(obs.scans, obs.odometry, obs.stamp_s)
        cycle_ms.append((time.perf_counter() - t0) * 1000.0)
        if recorder is not None:
            recorder.frame(obs.stamp_s, obs.scans, obs.odometry, report.to_stack_output())
        last = report
        obs, truth = env.step(report.cmd)
        txy, tyaw = _target_xy(truth)
        rows["t"].append(truth.stamp_s)
        rows["robot"].append((truth.robot.x_m, truth.robot.y_m))
        rows["target"].append(txy)
        rows["yaw"].append(tyaw)
        rows["body"].append((truth.target.pose.x_m, truth.target.pose.y_m))
        rows["state"].append(truth.target.state)
        rows["others"].append([(p.pose.x_m, p.pose.y_m) for p in truth.people if not p.is_target])
        rows["clear"].append(min(truth.clearance_map_m, truth.clearance_seats_m))
        recent.append(truth)
        while recent and truth.stamp_s - recent[0].stamp_s > FAULT_WINDOW_S:
            recent.popleft()
        hit = bool(truth.robot_collision or truth.clearance_people_m < 0.0)
        if hit and not (rows["hit"] and rows["hit"][-1]):
            contacts.append(contact_event(truth, tuple(recent), aware_ids))
        rows["hit"].append(hit)
        seat_ids.append(truth.target.seat_id)
        pose = report.robot_pose or Pose2D(math.nan, math.nan)
        est.append((pose.x_m, pose.y_m))
        states.append(report.state)
        if report.waiting is not None and report.waiting.found and report.waiting is not waiting:
            waiting = report.waiting
            if report.target is not None and report.robot_pose is not None:
                others = tuple(t.pose for t in report.tracks if t.track_id != report.target.track_id)
                waiting_scene = (seated_pose(report.target, scenario.seats), others, report.robot_pose)
        if sat_at is None and truth.target.state is HumanState.WALKING:
            arrived_at = truth.stamp_s  # the last walking frame before the seat: arrival
        if sat_at is None and truth.target.state is HumanState.SITTING:
            sat_at = truth.stamp_s
        if recognised_at is None and report.state is HumanState.SITTING:
            recognised_at = report.stamp_s
        if truth.target.state is HumanState.SITTING:
            if seated_since is None:
                seated_since = truth.stamp_s
                sittings_begun += 1
        else:
            seated_since = None
        # the whole script: a script ending seated ends after_seated_s into its last sitting
        last_sitting = ends_seated and sittings_begun >= sits and seated_since is not None
        if last_sitting and seated_since is not None and truth.stamp_s - seated_since >= cfg.after_seated_s:
            break
    wall = time.perf_counter() - wall0
    if recorder is not None:
        recorder.close()
    log = TrialLog(
        stamps_s=np.asarray(rows["t"], dtype=np.float64),
        robot_xy_m=np.asarray(rows["robot"], dtype=np.float64).reshape(-1, 2),
        target_xy_m=np.asarray(rows["target"], dtype=np.float64).reshape(-1, 2),
        target_yaw_rad=np.asarray(rows["yaw"], dtype=np.float64),
        target_state=tuple(rows["state"]),
        others_xy_m=np.asarray(rows["others"], dtype=np.float64).reshape(len(rows["t"]), n_others, 2),
        clearance_m=np.asarray(rows["clear"], dtype=np.float64),
        collided=np.asarray(rows["hit"], dtype=bool),
        target_body_xy_m=np.asarray(rows["body"], dtype=np.float64).reshape(-1, 2),
        target_body_scale=env.person_params(scenario.target.person_id).body_scale,
    )
    measures = trial_measures(log, cfg.metrics)
    measures["contacts_robot_at_fault"] = float(sum(c["fault"] == "robot" for c in contacts))
    measures["contacts_person_into_robot"] = float(sum(c["fault"] == "person" for c in contacts))
    measures["contacts_with_aware_people"] = float(sum(bool(c.get("person_aware")) for c in contacts))
    walking = np.array([state is HumanState.WALKING for state in log.target_state], dtype=bool)
    walking_d = np.hypot(*(log.robot_xy_m - log.target_xy_m)[walking].T)
    moving = bool(np.hypot(*(log.robot_xy_m[-1] - log.robot_xy_m[-min(len(log.robot_xy_m), 40)])) > 0.05)
    if measures["collisions"] > 0:
        outcome = "collision"
    elif sat_at is None:
        outcome = "target_never_sat"
    elif adaptive and recognised_at is None:
        outcome = "not_recognised"
    elif adaptive and waiting is None:
        outcome = "no_waiting_position"
    elif last is not None and last.lock is LockState.LOST:
        outcome = "target_lost"
    elif moving:
        outcome = "not_settled"
    else:
        outcome = "settled"
    return TrialResult(
        scenario=scenario.name,
        subject=subject,
        adaptive=adaptive,
        outcome=outcome,
        measures=measures,
        log=log,
        robot_estimate_xy_m=np.asarray(est, dtype=np.float64).reshape(-1, 2),
        states=tuple(states),
        waiting_xy_m=None if waiting is None else (waiting.pose.x_m, waiting.pose.y_m),
        waiting=waiting,
        waiting_scene=waiting_scene,
        sat_at_s=sat_at,
        arrived_at_s=arrived_at if sat_at is not None else None,
        recognised_at_s=recognised_at,
        settle_after_switch_s=(
            math.nan if recognised_at is None else time_to_rest_s(log, recognised_at, cfg.metrics.settle_radius_m)
        ),
        follow_distance_m=float(np.median(walking_d)) if walking_d.size else math.nan,
        follow_distance_steady_m=_steady_median(log.stamps_s[walking], walking_d, cfg.steady_after_s),
        cycle_ms=np.asarray(cycle_ms, dtype=np.float64),
        sim_s=float(log.stamps_s[-1]) if log.stamps_s.size else 0.0,
        wall_s=wall,
        sittings=sitting_episodes(log, tuple(states), tuple(seat_ids), cfg.metrics),
        contacts=tuple(contacts),
        recognised_sittings=recognised_sittings(_transitions(attendant.recogniser), log, tuple(seat_ids)),
    )


def _transitions(recogniser: object) -> tuple[Transition, ...]:
    """The state machine's transitions, when the recogniser is one (none for the follow-only condition)."""
    return recogniser.state_machine.transitions if isinstance(recogniser, StateMachineRecogniser) else ()
