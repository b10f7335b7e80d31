"""Re-locking on the target after other people hid them for 2-5 s: a closed-loop benchmark in the simulator.

A case is drawn from a seed (:func:`draw_case`): an office corridor 28 m long and 1.8-2.4 m
wide with side doors; the target walks along it at 0.8-1.3 m/s, and the robot starts 2.4-3.0 m
behind (as after it yielded, or set off late: the first lock may need the walking-away rule
of :mod:`attendant.tracking.lock`). One to three robot-blind people step out of a door
0.7-1.2 m behind the target (the next ones 0.7-0.9 m behind each other, each up to 0.3 m off
the line) and

- ``walk_between``: walk on behind the target at 95-100 % of their speed for 2-5 s, then turn
  into another door; or
- ``stand_between``: the target stops (for 40-130 % of the 2-5 s), the group stands behind
  them, between them and the robot, for 2-5 s and goes back through a door; the target walks
  on during or after.

Walls hide the people until they step out. The whole stack runs
(:func:`~attendant.system.build.build_attendant`, the default configuration: perception,
tracker, target lock, recognition, behaviour, planning, control, safety) on the simulated
scans and odometry only, as in the attending experiment; the ground truth is compared with
what it did.

Measured per case (:func:`run_case`; times in s from the start):

- *hidden*: no shin-height scan sees ``seen_fraction`` of either of the target's legs
  (:func:`leg_visibility`); the *occlusion* is the longest hidden spell after the first lock,
  glimpses shorter than ``flicker_s`` not ending it;
- *on* a person: the lock's estimate within ``on_target_m`` of their legs' midpoint and nearer
  to them than to anyone else's (for someone else: and farther than ``on_target_m`` from the
  target);
- *re-locked*: LOCKED on the target within ``within_s`` after the occlusion ended (at 0 s when
  the lock held on through it);
- *wrong-target lock*: any update after the first lock LOCKED on someone else; whether the
  lock moved to another track (``"lock"``) or the target's own track moved onto someone else
  (``"tracker"``);
- the *loss*: the first update in the occlusion that is not LOCKED; then when the robot (true
  speed) was first at rest (below ``rest_speed_mps``, before any re-lock), when the lock
  declared LOST, the robot's speed at the loss and ``stop_within_s`` after it, and how far it
  went in that time.

:func:`relock_figures` pools the cases whose first lock was on the target and whose occlusion
lasted ``occlusion_s`` (2-5 s); the others are counted. Seeds come from the splits of
:data:`~attendant.scenarios.families.SPLITS`: tune on ``train`` and ``validation``, report
``test``.
"""

from __future__ import annotations

import math
import multiprocessing
import signal
import sys
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from attendant.progress import Progress, Steps, no_progress
from attendant.scenarios.families import SPLITS
from attendant.scenarios.rooms import Canvas
from attendant.sim import SimConfig, SimEnv
from attendant.sim.config import RobotConfig
from attendant.sim.env import PersonTruth
from attendant.system.build import build_attendant
from attendant.system.config import MAX_SPEED_MPS, AttendantConfig
from attendant.system.stages import LockedTracker
from attendant.types import FloatArray, LaserScan, LockState, Pose2D
from attendant.validation import require_positive
from attendant.world.grid import OccupancyGrid
from attendant.world.scenario import PersonSpec, Scenario, Stand, Walk

KINDS = ("walk_between", "stand_between")
"""The kinds of occlusion a case is drawn from (see the module docstring)."""
GROUP_SIZES = (1, 2, 3)
"""How many people hide the target, drawn with :data:`GROUP_WEIGHTS`."""
GROUP_WEIGHTS = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)
CORRIDOR_LENGTH_M = 28.0
"""Length of the corridor the cases are drawn in (m); its width is drawn per case."""
DOOR_WIDTH_M = 1.0
"""Width of the side doors the bystanders come out of and go into (m)."""
DOOR_DEPTH_M = 1.5
"""Depth of the recess behind each door (m): the bystanders wait there out of the scanners' sight."""
WALL_M = 0.2
"""Thickness of the outer walls (m)."""
LEG_RADIUS_M = 0.06
"""A simulated leg's radius (m; drawn in 0.05-0.07): what a fully visible leg subtends."""
SHIN_SCAN_MAX_HEIGHT_M = 0.6
"""Scans at most this high see legs (the rig's shin scanners, 0.30 m)."""

_KEY = zlib.crc32(b"relock")
"""Mixed into every case's seed, so the cases are independent of the scenario families' draws."""


@dataclass(frozen=True)
class RelockCase:
    """One drawn case: its seed and kind, the scenario, and what was planned.

    ``bystanders``: how many people hide the target; ``planned_hidden_s``: how long they
    were meant to stay behind the target (s); ``stop_s``: how long the target stops (s, 0:
    not at all).
    """

    seed: int
    kind: str
    scenario: Scenario
    bystanders: int
    planned_hidden_s: float
    stop_s: float


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _pose(x_m: float, y_m: float, yaw_rad: float) -> Pose2D:
    return Pose2D(round(x_m, 3), round(y_m, 3), yaw_rad)


def _corridor(width_m: float, doors: Sequence[tuple[float, int]]) -> OccupancyGrid:
    """A corridor of ``width_m`` along x with door recesses at ``(x_m, side)`` (side +1 above, -1 below)."""
    canvas = Canvas(CORRIDOR_LENGTH_M + 2 * WALL_M, width_m + 2 * (DOOR_DEPTH_M + WALL_M))
    y_lo = WALL_M + DOOR_DEPTH_M
    canvas.carve(WALL_M, y_lo, WALL_M + CORRIDOR_LENGTH_M, y_lo + width_m)
    for x, side in doors:
        y0, y1 = (y_lo + width_m, y_lo + width_m + DOOR_DEPTH_M) if side > 0 else (WALL_M, y_lo)
        canvas.carve(x - DOOR_WIDTH_M / 2.0, y0, x + DOOR_WIDTH_M / 2.0, y1)
    return canvas.grid()


def draw_case(seed: int) -> RelockCase:
    """The case of ``seed`` (any non-negative integer; the splits' ranges keep tuning and testing apart)."""
    rng = np.random.default_rng([_KEY, seed])
    kind = KINDS[int(rng.integers(len(KINDS)))]
    n = int(rng.choice(GROUP_SIZES, p=GROUP_WEIGHTS))
    width = _u(rng, 1.8, 2.4)
    y_lo = WALL_M + DOOR_DEPTH_M
    y0 = y_lo + width / 2.0 + _u(rng, -0.15, 0.15)
    x0 = WALL_M + 4.0
    speed = _u(rng, 0.8, 1.3)
    gap = _u(rng, 2.4, 3.0)  # the robot starts this far behind (as after it yielded, or set off late)
    t_in = _u(rng, 1.0, 2.0)  # when the first bystander reaches the line of sight (s)
    behind = _u(rng, 0.7, 1.2)  # how far behind the target the first one gets (m)
    hidden = _u(rng, 2.0, 5.0)  # how long they mean to stay there (s)
    side = 1 if rng.uniform() < 0.5 else -1
    exit_side = side if rng.uniform() < 0.5 else -side
    # the group: one behind the other, 0.7-0.9 m apart, each up to 0.3 m off the line
    apart = [0.0] + [_u(rng, 0.7, 0.9) for _ in range(n - 1)]
    spots = [(-behind - sum(apart[: k + 1]), _u(rng, -0.3, 0.3)) for k in range(n)]
    v = speed * _u(rng, 0.95, 1.0) if kind == "walk_between" else _u(rng, 0.9, 1.3)
    far = WALL_M + CORRIDOR_LENGTH_M - 0.6
    x_in = x0 + speed * t_in  # the target when the first bystander gets there
    door_y = {1: y_lo + width + DOOR_DEPTH_M - 0.5, -1: WALL_M + 0.5}
    stop = 0.0
    target_script: tuple[Walk | Stand, ...] = (Walk(((far, y0),), speed), Stand())
    if kind == "stand_between":  # the target stops; the group stands between; the target walks on during or after
        stop = hidden * _u(rng, 0.4, 1.3)
        target_script = (Walk(((x_in, y0),), speed), Stand(stop), Walk(((far, y0),), speed), Stand())
    x_door = x_in - behind
    doors = [(x_door, side)]
    bystanders = []
    for k, (dx, dy) in enumerate(spots):
        x, y = x_in + dx, y0 + dy
        start = _pose(x_door, door_y[side], -side * math.pi / 2.0)
        # one after the other out of the door, each reaching their place in the group at t_in
        wait = max(0.0, t_in - (abs(door_y[side] - y) + abs(x - x_door)) / v) + 0.5 * k
        path: tuple[tuple[float, float], ...]
        if kind == "walk_between":
            x_exit = x + v * hidden
            doors.append((x_exit, exit_side))
            path = ((x_door, y), (x, y), (x_exit, y), (x_exit, door_y[exit_side]))
            script: tuple[Walk | Stand, ...] = (Stand(wait), Walk(path, v))
        else:
            path = ((x_door, y), (x, y))
            back = ((x_door, y), (x_door, door_y[exit_side]))
            script = (Stand(wait), Walk(path, v), Stand(hidden), Walk(back, v))
        bystanders.append(PersonSpec(f"bystander{k + 1}", start, (*script, Stand()), speed_mps=v))
    if exit_side != side and kind == "stand_between":
        doors.append((x_door, exit_side))
    grid = _corridor(width, doors)
    target = PersonSpec("target", _pose(x0, y0, 0.0), target_script, speed_mps=speed)
    who = "one person" if n == 1 else f"a group of {n}"
    scenario = Scenario(
        name=f"relock-{kind}-{seed}",
        description=f"re-lock case {seed}: {kind} by {who} in a {width:.1f} m corridor, hidden about {hidden:.1f} s"
        + (f", the target stops {stop:.1f} s" if stop else ""),
        source=Path(f"relock-{seed}"),
        map_path=Path(f"relock-{seed}.yaml"),
        grid=grid,
        seats=(),
        robot_start=_pose(x0 - gap, y0, 0.0),
        target=target,
        others=tuple(bystanders),
        duration_s=round(t_in + max(hidden, stop) + 0.5 * n + 7.0, 1),
    )
    return RelockCase(seed, kind, scenario, n, hidden, stop)


@dataclass(frozen=True)
class RelockConfig:
    """How the cases are scored (see the module docstring); lengths in m, times in s, speeds in m/s.

    Attributes:
        occlusion_s: the occlusions the figures pool (shorter or longer ones are counted apart).
        within_s: re-locked counts only this soon after the occlusion ended.
        seen_fraction: the target is hidden while no shin scan sees this much of either leg.
        leg_reach_m: a beam ends on a leg when it ends within this of the leg's centre.
        flicker_s: visible spells shorter than this do not end an occlusion.
        on_target_m: the lock's estimate is on a person within this of their legs' midpoint.
        rest_speed_mps: the robot is at rest below this speed (true speed).
        stop_within_s: the robot should be at rest this soon after the loss (issue 16: 0.5 s).
        attendant: the stack's configuration.
    """

    occlusion_s: tuple[float, float] = (2.0, 5.0)
    within_s: float = 2.0
    seen_fraction: float = 0.5
    leg_reach_m: float = 0.15
    flicker_s: float = 0.5
    on_target_m: float = 0.6
    rest_speed_mps: float = 0.05
    stop_within_s: float = 0.5
    attendant: AttendantConfig = field(default_factory=AttendantConfig)

    def __post_init__(self) -> None:
        require_positive(self, "within_s", "leg_reach_m", "on_target_m", "rest_speed_mps", "stop_within_s")
        lo, hi = self.occlusion_s
        if not 0.0 <= lo < hi:
            raise ValueError(f"occlusion_s must be (shortest, longest) with 0 <= shortest < longest, got {lo, hi}")
        if not 0.0 < self.seen_fraction <= 1.0:
            raise ValueError(f"seen_fraction must be in (0, 1], got {self.seen_fraction}")
        if not self.flicker_s >= 0.0:
            raise ValueError(f"flicker_s must be >= 0, got {self.flicker_s}")


@dataclass(frozen=True)
class CaseResult:
    """What one case measured (times in s from the episode's start, None when it did not happen).

    Attributes:
        seed, kind, bystanders: the case.
        first_lock_s: the first update LOCKED on anyone; first_on_target: that lock was on the target.
        occlusion: ``(start, end)`` of the longest hidden spell after the first lock.
        hidden_share: the share of the occlusion's updates in which the target was hidden.
        relocked_s: the first update at or after the occlusion's end LOCKED on the target.
        wrong_lock_s: the first update LOCKED on someone else; wrong_lock_updates: how many.
        wrong_by: how the first wrong lock came about: ``"lock"`` (the lock moved to another
            track) or ``"tracker"`` (the target's own track moved onto someone else); None without.
        loss_s: the first update in the occlusion not LOCKED (coasting or lost).
        lost_s: the first update after ``loss_s`` the lock declared LOST (before any re-lock).
        rest_s: the first moment after ``loss_s`` the robot was at rest (before any re-lock).
        loss_speed_mps, after_speed_mps: the robot's speed at ``loss_s`` and ``stop_within_s`` after it.
        travel_m: how far the robot went in the ``stop_within_s`` after ``loss_s``.
        reacquisitions: the lock's count at the end.
        error: what the stack raised, when it did (the case stopped there: measured up to then, not scored).
    """

    seed: int
    kind: str
    bystanders: int
    first_lock_s: float | None = None
    first_on_target: bool = False
    occlusion: tuple[float, float] | None = None
    hidden_share: float = 0.0
    relocked_s: float | None = None
    wrong_lock_s: float | None = None
    wrong_lock_updates: int = 0
    wrong_by: str | None = None
    loss_s: float | None = None
    lost_s: float | None = None
    rest_s: float | None = None
    loss_speed_mps: float = 0.0
    after_speed_mps: float = 0.0
    travel_m: float = 0.0
    reacquisitions: int = 0
    error: str | None = None

    @property
    def occlusion_s(self) -> float:
        """How long the occlusion lasted (0 without one)."""
        return self.occlusion[1] - self.occlusion[0] if self.occlusion is not None else 0.0

    @property
    def relock_after_s(self) -> float | None:
        """Time from the occlusion's end to the re-lock (None: never)."""
        if self.occlusion is None or self.relocked_s is None:
            return None
        return max(0.0, self.relocked_s - self.occlusion[1])

    @property
    def rest_after_s(self) -> float | None:
        """Time from the loss to the robot at rest (None: no loss, or not at rest before the re-lock)."""
        if self.loss_s is None or self.rest_s is None:
            return None
        return self.rest_s - self.loss_s


def leg_visibility(
    scans: Sequence[LaserScan], robot: Pose2D, legs_xy_m: Sequence[FloatArray], reach_m: float
) -> FloatArray:
    """How much of each leg of each person the shin-height ``scans`` see, ``(P, 2)``.

    ``legs_xy_m``: each person's two legs ``(2, 2)`` (map frame, m); ``robot``: the robot's true
    pose. A beam end counts for the leg nearest to it, when within ``reach_m`` of it; a leg's
    figure is the most any one scan saw of it: the beam ends on it over the beams a leg of
    radius :data:`LEG_RADIUS_M` subtends at its distance from that scanner (1: all of it).
    """
    seen = np.zeros(2 * len(legs_xy_m))
    if not legs_xy_m:
        return seen.reshape(0, 2)
    legs = np.concatenate([np.asarray(lg, dtype=np.float64).reshape(2, 2) for lg in legs_xy_m])  # (2P, 2)
    for scan in scans:
        if scan.height_m is not None and scan.height_m > SHIN_SCAN_MAX_HEIGHT_M:
            continue
        pts = scan.points_xy()
        if pts.shape[0] == 0:
            continue
        sensor = robot.compose(scan.mount or Pose2D(0.0, 0.0, 0.0))
        world = sensor.transform_points(pts)
        d = np.hypot(world[:, None, 0] - legs[None, :, 0], world[:, None, 1] - legs[None, :, 1])
        nearest = np.argmin(d, axis=1)
        near = d[np.arange(d.shape[0]), nearest] <= reach_m
        counts = np.bincount(nearest[near], minlength=legs.shape[0])
        rng_m = np.maximum(np.hypot(legs[:, 0] - sensor.x_m, legs[:, 1] - sensor.y_m), 2.0 * LEG_RADIUS_M)
        expected = np.maximum(1.0, 2.0 * np.arcsin(LEG_RADIUS_M / rng_m) / abs(scan.angle_increment_rad))
        seen = np.maximum(seen, counts / expected)
    return seen.reshape(-1, 2)


def _longest_spell(hidden: Sequence[bool], stamps_s: Sequence[float], flicker_s: float) -> tuple[int, int] | None:
    """Indices ``(first, last + 1)`` of the longest run of ``hidden``, visible runs shorter than ``flicker_s`` bridged."""
    runs: list[list[int]] = []
    i, n = 0, len(hidden)
    while i < n:
        if not hidden[i]:
            i += 1
            continue
        j = i
        while j < n and hidden[j]:
            j += 1
        if runs and stamps_s[i] - stamps_s[runs[-1][1]] < flicker_s:
            runs[-1][1] = j
        else:
            runs.append([i, j])
        i = j
    if not runs:
        return None
    lo, hi = max(runs, key=lambda r: stamps_s[r[1] - 1] - stamps_s[r[0]])
    return lo, hi


@dataclass
class _Log:
    """The per-update record of a case (every simulator step; the lock changes at the stack's decision rate)."""

    stamps_s: list[float] = field(default_factory=list)
    states: list[LockState] = field(default_factory=list)
    on: list[int] = field(default_factory=list)  # -1: no estimate or on no one; 0: the target; k: someone else
    ids: list[int | None] = field(default_factory=list)  # the lock's target track
    hidden: list[bool] = field(default_factory=list)
    speed_mps: list[float] = field(default_factory=list)
    robot_xy_m: list[tuple[float, float]] = field(default_factory=list)


def _on_whom(people: Sequence[PersonTruth], x_m: float, y_m: float, on_target_m: float) -> int:
    """Whom an estimate at ``(x, y)`` is on: 0 the target (first in ``people``), k someone else, -1 no one."""
    mids = np.array([p.legs_xy_m.mean(axis=0) for p in people])
    d = np.hypot(mids[:, 0] - x_m, mids[:, 1] - y_m)
    k = int(np.argmin(d))
    if k == 0:
        return 0 if d[0] <= on_target_m else -1
    return k if d[0] > on_target_m and d[k] <= on_target_m else -1


def run_case(case: RelockCase, config: RelockConfig) -> CaseResult:
    """Run one case closed-loop with the whole stack and measure it (see the module docstring)."""
    att = config.attendant
    scenario = case.scenario
    sim = SimConfig(robot=RobotConfig(max_speed_mps=max(MAX_SPEED_MPS, att.planner.max_speed_mps)))
    env = SimEnv(scenario, sim)
    obs = env.reset(case.seed)
    truth = env.truth()
    attendant = build_attendant(scenario.grid, scenario.seats, att, initial_pose=scenario.robot_start, seed=case.seed)
    log = _Log()
    error: str | None = None
    for _ in range(round(scenario.duration_s / env.dt_s)):
        try:
            report = attendant.cycle(obs.scans, obs.odometry, obs.stamp_s)
        except Exception as exc:  # the stack is meant never to raise: such a case is reported, and not scored
            error = f"t={obs.stamp_s:.2f} s: {type(exc).__name__}: {exc}"
            break
        people = sorted(truth.people, key=lambda p: not p.is_target)
        seen = leg_visibility(obs.scans, truth.robot, [p.legs_xy_m for p in people], config.leg_reach_m)
        est = report.target
        log.stamps_s.append(obs.stamp_s)
        log.states.append(report.lock)
        log.on.append(-1 if est is None else _on_whom(people, est.x_m, est.y_m, config.on_target_m))
        log.ids.append(est.track_id if est is not None else None)
        log.hidden.append(bool(seen[0].max() < config.seen_fraction))
        log.speed_mps.append(math.hypot(truth.robot_twist.vx_mps, truth.robot_twist.vy_mps))
        log.robot_xy_m.append((truth.robot.x_m, truth.robot.y_m))
        obs, truth = env.step(report.cmd)
    tracker = attendant.tracker
    reacquisitions = tracker.lock.reacquisitions if isinstance(tracker, LockedTracker) else 0
    return replace(measure_case(case, config, log, reacquisitions), error=error)


def measure_case(case: RelockCase, cfg: RelockConfig, log: _Log, reacquisitions: int) -> CaseResult:
    """The case's figures from its per-update log (see :class:`CaseResult`)."""
    t, states, on = log.stamps_s, log.states, log.on
    base = CaseResult(case.seed, case.kind, case.bystanders, reacquisitions=reacquisitions)
    first = next((i for i, s in enumerate(states) if s is LockState.LOCKED), None)
    if first is None:
        return base
    n = len(states)
    locked = [s is LockState.LOCKED for s in states]
    wrong = [i for i in range(first, n) if locked[i] and on[i] > 0]
    spell = _longest_spell([h and i >= first for i, h in enumerate(log.hidden)], t, cfg.flicker_s)
    out: dict[str, Any] = {
        "first_lock_s": t[first],
        "first_on_target": on[first] == 0,
        "wrong_lock_s": t[wrong[0]] if wrong else None,
        "wrong_lock_updates": len(wrong),
        "wrong_by": _wrong_by(wrong[0], on, log.ids) if wrong else None,
    }
    if spell is not None:
        lo, hi = spell
        out["occlusion"] = (t[lo], t[hi - 1])
        out["hidden_share"] = sum(log.hidden[lo:hi]) / (hi - lo)
        relock = next((i for i in range(hi - 1, n) if locked[i] and on[i] == 0), None)
        out["relocked_s"] = t[relock] if relock is not None else None
        loss = next((i for i in range(max(first, lo - 10), hi) if not locked[i]), None)
        if loss is not None:
            back = next((i for i in range(loss, n) if locked[i]), n)
            lost = next((i for i in range(loss, back) if states[i] is LockState.LOST), None)
            rest = next((i for i in range(loss, back) if log.speed_mps[i] < cfg.rest_speed_mps), None)
            after = next((i for i in range(loss, n) if t[i] >= t[loss] + cfg.stop_within_s), n - 1)
            x0, y0 = log.robot_xy_m[loss]
            out.update(
                loss_s=t[loss],
                lost_s=t[lost] if lost is not None else None,
                rest_s=t[rest] if rest is not None else None,
                loss_speed_mps=log.speed_mps[loss],
                after_speed_mps=log.speed_mps[after],
                travel_m=max(math.hypot(x - x0, y - y0) for x, y in log.robot_xy_m[loss : after + 1]),
            )
    return CaseResult(case.seed, case.kind, case.bystanders, reacquisitions=reacquisitions, **out)


def _wrong_by(i: int, on: Sequence[int], ids: Sequence[int | None]) -> str:
    """Whether the wrong lock at update ``i`` came from the lock moving (``"lock"``) or its track moving (``"tracker"``)."""
    last_on = next((j for j in range(i - 1, -1, -1) if on[j] == 0), None)
    return "tracker" if last_on is not None and ids[last_on] == ids[i] else "lock"


def case_seeds(split: str, count: int, first: int | None = None) -> range:
    """``count`` seeds of ``split`` from ``first`` (default: the split's first); ValueError outside the split."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r} (known: {', '.join(SPLITS)})")
    r = SPLITS[split]
    start = r.first if first is None else first
    if count < 1 or start not in r or start + count - 1 not in r:
        raise ValueError(f"seeds {start}-{start + count - 1} are not all in the {split} split ({r})")
    return range(start, start + count)


def _quantile(values: Sequence[float], q: float) -> float | None:
    return round(float(np.quantile(np.asarray(values, dtype=np.float64), q)), 3) if values else None


def _share(k: int, n: int) -> float | None:
    return round(k / n, 4) if n else None


def relock_figures(results: Sequence[CaseResult], cfg: RelockConfig) -> dict[str, Any]:
    """The pooled figures of ``results`` (JSON-ready; times in s, speeds in m/s, lengths in m)."""
    lo, hi = cfg.occlusion_s
    raised = [r for r in results if r.error is not None]
    locked = [r for r in results if r.first_on_target and r.error is None]
    scored = [r for r in locked if lo <= r.occlusion_s <= hi]
    relocks = [a for r in scored if (a := r.relock_after_s) is not None]
    within = sum(1 for a in relocks if a <= cfg.within_s)
    losses = [r for r in scored if r.loss_s is not None]
    rests = [a for r in losses if (a := r.rest_after_s) is not None]
    declared = [r.lost_s - r.loss_s for r in losses if r.lost_s is not None and r.loss_s is not None]
    wrong_all = [r for r in results if r.wrong_lock_updates > 0]  # up to where a case raised

    def relocked(r: CaseResult) -> bool:
        a = r.relock_after_s
        return a is not None and a <= cfg.within_s

    return {
        "cases": len(results),
        "cases_stack_raised": [{"seed": r.seed, "error": r.error} for r in raised],
        "cases_never_locked": sum(1 for r in results if r.first_lock_s is None and r.error is None),
        "cases_first_lock_not_on_target": sum(
            1 for r in results if r.first_lock_s is not None and not r.first_on_target
        ),
        "occlusions": {
            f"under_{lo:g}_s": sum(1 for r in locked if r.occlusion_s < lo),
            f"{lo:g}_to_{hi:g}_s": len(scored),
            f"over_{hi:g}_s": sum(1 for r in locked if r.occlusion_s > hi),
        },
        "scored": {
            "cases": len(scored),
            "occlusion_s_median": _quantile([r.occlusion_s for r in scored], 0.5),
            "hidden_share_median": _quantile([r.hidden_share for r in scored], 0.5),
            "relocked_within_s": cfg.within_s,
            "relocked": within,
            "relocked_fraction": _share(within, len(scored)),
            "relock_s_median": _quantile(relocks, 0.5),
            "relock_s_p90": _quantile(relocks, 0.9),
            "wrong_target_cases": sum(1 for r in scored if r.wrong_lock_updates > 0),
            "by_kind": {
                k: {
                    "cases": sum(1 for r in scored if r.kind == k),
                    "relocked": sum(1 for r in scored if r.kind == k and relocked(r)),
                    "wrong_target": sum(1 for r in scored if r.kind == k and r.wrong_lock_updates > 0),
                }
                for k in KINDS
            },
        },
        "wrong_target_all_cases": {
            "cases": len(wrong_all),
            "by_lock": sum(1 for r in wrong_all if r.wrong_by == "lock"),
            "by_tracker": sum(1 for r in wrong_all if r.wrong_by == "tracker"),
            "seeds": [r.seed for r in wrong_all],
        },
        "after_the_loss": {
            "losses": len(losses),
            "stop_within_s": cfg.stop_within_s,
            "at_rest_within": sum(1 for a in rests if a <= cfg.stop_within_s),
            "not_at_rest_before_relock": len(losses) - len(rests),
            "rest_after_loss_s_median": _quantile(rests, 0.5),
            "rest_after_loss_s_p90": _quantile(rests, 0.9),
            "lost_declared_after_loss_s_median": _quantile(declared, 0.5),
            "speed_at_loss_mps_median": _quantile([r.loss_speed_mps for r in losses], 0.5),
            "speed_after_mps_median": _quantile([r.after_speed_mps for r in losses], 0.5),
            "speed_after_mps_max": _quantile([r.after_speed_mps for r in losses], 1.0),
            "travel_after_loss_m_median": _quantile([r.travel_m for r in losses], 0.5),
            "travel_after_loss_m_max": _quantile([r.travel_m for r in losses], 1.0),
        },
        "failures": [
            {
                "seed": r.seed,
                "kind": r.kind,
                "bystanders": r.bystanders,
                "occlusion_s": round(r.occlusion_s, 2),
                "relock_after_s": None if (a := r.relock_after_s) is None else round(a, 2),
                "wrong_by": r.wrong_by,
            }
            for r in scored
            if not relocked(r) or r.wrong_lock_updates > 0
        ],
    }


def _worker_start() -> None:
    """A worker's start: Ctrl-C is the parent's to handle (it ends the pool), and SIGTERM ends the worker quietly."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _run_seed(job: tuple[int, RelockConfig]) -> CaseResult:
    seed, cfg = job
    return run_case(draw_case(seed), cfg)


def run_relock_bench(
    seeds: Sequence[int], config: RelockConfig | None = None, progress: Progress = no_progress, jobs: int = 1
) -> tuple[dict[str, Any], list[CaseResult]]:
    """Draw and run the case of every seed in ``jobs`` processes; the pooled figures and the results in seed order."""
    cfg = config if config is not None else RelockConfig()
    steps = Steps(len(seeds), progress, "")
    todo = [(s, cfg) for s in seeds]
    results: list[CaseResult] = []
    if jobs <= 1 or len(todo) <= 1:
        for job in todo:
            results.append(_run_seed(job))
            steps.done(f"case {job[0]}")
    else:
        ctx = multiprocessing.get_context("fork" if sys.platform != "win32" else "spawn")
        with ctx.Pool(min(jobs, len(todo)), initializer=_worker_start) as pool:
            for result in pool.imap_unordered(_run_seed, todo):
                results.append(result)
                steps.done(f"case {result.seed}")
        results.sort(key=lambda r: r.seed)
    return relock_figures(results, cfg), results
