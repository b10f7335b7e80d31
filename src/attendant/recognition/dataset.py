"""Recognition data from the simulator, through perception and tracking (Table I's data).

An *episode* is one random scene (:mod:`attendant.recognition.scenes`) simulated at
``rate_hz`` until every subject has finished its script. Every frame records, per subject,
the ground truth (torso position, velocity, body yaw, state) and the track the
pipeline (``PeopleDetector`` on the four scans, ``PeopleTracker`` in the map frame
with the robot's true pose) associates with the subject: the track that was the
subject's last frame while it stays within ``keep_m``, else the nearest confirmed
track within ``acquire_m`` (else none: a missing frame). The robot follows the first
subject 1.2 m behind (its motion only sets the viewpoint, so it steers on ground truth).

*Encounters* come from the ground truth: a ``sit`` is the moment a subject's hips
reach a seat (the simulator's SITTING onset); a ``pass_by`` is a stretch of at least
``min_pass_s`` during which a subject is within ``pass_radius_m`` of a seat's
front-centre without sitting on it (pauses next to the seat included), and leaving it
again before the episode ends. A *sequence*
in Table I is one encounter: one 5-frame window (sit: ending during the sit-down motion;
pass-by: ending at a random frame of the stretch). Train and test
encounters come from disjoint episodes, so no person's walk is in both.

Episodes are cached under ``$ATTENDANT_CACHE`` (default ``~/.cache/attendant``), keyed
by the seed, the split, the feature source, :data:`DATASET_VERSION`, a hash of the
configuration and (pipeline) a hash of the leg detector's model file.
"""

from __future__ import annotations

import enum
import hashlib
import math
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from attendant import __version__
from attendant.recognition.scenes import SceneConfig, random_scene
from attendant.sim.config import HumanConfig
from attendant.sim.humans import (
    BodyState,
    PersonModel,
    initial_state,
    plan_tasks,
    sample_params,
    step_person,
    torso_outline,
)
from attendant.types import FloatArray, HumanState, Pose2D, Track, Twist2D, wrap_angle
from attendant.validation import require_positive
from attendant.world.furniture import Seat, SeatKind
from attendant.world.scenario import Scenario, Sit, Walk

DATASET_VERSION = 1
"""Bump when the scenes, the simulation or the recording change: it keys the cache."""

STATE_CODES = (HumanState.INITIAL, HumanState.WALKING, HumanState.STANDING, HumanState.SITTING)
"""Ground-truth states as small integers (index in this tuple)."""

TRACK_NONE, TRACK_MEASURED, TRACK_COASTING = 0, 1, 2
"""Per-frame status of the subject's associated track."""


class EncounterKind(enum.Enum):
    """What a subject did at a seat."""

    SIT = "sit"
    PASS_BY = "pass_by"


class FeatureSource(enum.Enum):
    """Where the recognition features come from."""

    PIPELINE = "pipeline"
    TRUTH = "truth"


@dataclass(frozen=True)
class Encounter:
    """One subject at one seat (times in s from the episode start).

    Attributes:
        subject: index of the subject in the episode.
        seat_index: index of the seat in the episode's seats.
        kind: sit or pass-by.
        start_s, end_s: the stretch (pass-by: near the seat; sit: from the end of the
            walk to the seat to the SITTING onset).
        event_s: sit: the SITTING onset (the hips reach the seat); pass-by: closest approach.
        leave_s: sit: when the subject stood up again (NaN if it stayed seated).
    """

    subject: int
    seat_index: int
    kind: EncounterKind
    start_s: float
    end_s: float
    event_s: float
    leave_s: float = math.nan


@dataclass(frozen=True, eq=False)
class EpisodeRecord:
    """One simulated episode: ``P`` subjects over ``N`` frames.

    Attributes:
        seed: the episode's simulator seed.
        seats: the scene's seats.
        stamps_s: ``(N,)`` frame times (s).
        truth_xy_m, truth_vel_mps: ``(P, N, 2)`` true torso position and velocity.
        truth_yaw_rad: ``(P, N)`` true body yaw.
        truth_state: ``(P, N)`` index into :data:`STATE_CODES`.
        track_xy_m, track_vel_mps: ``(P, N, 2)`` the associated track (NaN: none).
        track_yaw_rad: ``(P, N)``.
        track_status: ``(P, N)`` ``TRACK_NONE`` / ``TRACK_MEASURED`` / ``TRACK_COASTING``.
        encounters: the encounters found in the ground truth.
    """

    seed: int
    seats: tuple[Seat, ...]
    stamps_s: FloatArray
    truth_xy_m: FloatArray
    truth_vel_mps: FloatArray
    truth_yaw_rad: FloatArray
    truth_state: NDArray[np.int64]
    track_xy_m: FloatArray
    track_vel_mps: FloatArray
    track_yaw_rad: FloatArray
    track_status: NDArray[np.int64]
    encounters: tuple[Encounter, ...]

    @property
    def num_subjects(self) -> int:
        """``P``."""
        return int(self.truth_xy_m.shape[0])


@dataclass(frozen=True)
class DatasetConfig:
    """Episodes and encounters (distances m, durations s).

    Attributes:
        scenes: the random scenes.
        pass_radius_m: a subject this close to a seat's front-centre is passing it.
        min_pass_s: shortest stretch near a seat that counts as a pass-by.
        tail_s: an episode ends once every subject has been still (or seated) this long
            at the end of its script.
        max_duration_s: hard cap on an episode.
        keep_m, acquire_m: track-to-subject association (see the module docstring).
        follow_distance_m: the robot keeps this far behind the first subject.
        rate_hz: simulation (and scan) rate. 10 Hz (the leg_tracker recordings run at
            7.5 Hz) quarters the generation time against the UTM-30LX's 40 Hz; the
            recognition windows sample at 5 Hz either way.
    """

    scenes: SceneConfig = field(default_factory=SceneConfig)
    pass_radius_m: float = 2.0
    min_pass_s: float = 1.0
    tail_s: float = 1.5
    max_duration_s: float = 22.0
    keep_m: float = 1.0
    acquire_m: float = 0.6
    follow_distance_m: float = 1.2
    rate_hz: float = 10.0

    def __post_init__(self) -> None:
        require_positive(
            self, "pass_radius_m", "min_pass_s", "tail_s", "max_duration_s", "keep_m", "acquire_m", "rate_hz"
        )

    def key(self) -> str:
        """A short hash of every field (part of the cache key)."""
        return hashlib.sha1(repr(asdict(self)).encode()).hexdigest()[:10]


class TrackSource(Protocol):
    """Perception + tracking for one episode: observation and robot pose to map-frame tracks."""

    def __call__(self, scans: Sequence[Any], stamp_s: float, robot_pose: Pose2D) -> list[Track]:
        """Confirmed tracks after this frame's scans."""
        ...


def pipeline_track_source(scenario: Scenario) -> TrackSource:
    """The project's detector (``load_default_detector``) and ``PeopleTracker`` for ``scenario``."""
    from attendant.perception.detector import PeopleDetector, load_default_detector
    from attendant.tracking.static_map import MapBirthFilter
    from attendant.tracking.tracker import PeopleTracker, TrackerConfig

    detector = PeopleDetector(load_default_detector())
    tracker = PeopleTracker(TrackerConfig(fixed_frame_id="map"), MapBirthFilter(scenario.grid))

    def source(scans: Sequence[Any], stamp_s: float, robot_pose: Pose2D) -> list[Track]:
        return tracker.update(detector.detect(scans), stamp_s, robot_pose)

    return source


def _follow_command(robot: Pose2D, target_xy: FloatArray, distance_m: float) -> Twist2D:
    """A proportional follower: get to ``distance_m`` from the target, facing it (base-frame twist)."""
    dx, dy = float(target_xy[0] - robot.x_m), float(target_xy[1] - robot.y_m)
    dist = math.hypot(dx, dy)
    bearing = math.atan2(dy, dx)
    speed = float(np.clip(0.8 * (dist - distance_m), 0.0, 1.0))
    local = bearing - robot.yaw_rad
    return Twist2D(speed * math.cos(local), speed * math.sin(local), float(np.clip(1.5 * wrap_angle(local), -1.5, 1.5)))


def _associate(
    tracks: list[Track], truth_xy: FloatArray, previous: list[int | None], cfg: DatasetConfig
) -> list[Track | None]:
    """The track of each subject (see the module docstring); ``previous`` is updated in place."""
    by_id = {t.track_id: t for t in tracks}
    chosen: list[Track | None] = [None] * truth_xy.shape[0]
    used: set[int] = set()
    for i, xy in enumerate(truth_xy):
        tid = previous[i]
        if tid is not None and tid in by_id:
            t = by_id[tid]
            if math.hypot(t.x_m - xy[0], t.y_m - xy[1]) <= cfg.keep_m:
                chosen[i] = t
                used.add(tid)
    for i, xy in enumerate(truth_xy):
        if chosen[i] is not None:
            continue
        best: Track | None = None
        best_d = cfg.acquire_m
        for t in tracks:
            d = math.hypot(t.x_m - xy[0], t.y_m - xy[1])
            if t.track_id not in used and not t.coasting and d <= best_d:
                best, best_d = t, d
        chosen[i] = best
        if best is not None:
            used.add(best.track_id)
    for i, c in enumerate(chosen):
        previous[i] = c.track_id if c is not None else None
    return chosen


def _final_point(scenario: Scenario, spec_index: int) -> tuple[FloatArray, bool]:
    """Where a subject's script ends and whether it ends seated."""
    spec = (scenario.target, *scenario.others)[spec_index]
    last = spec.script[-1]
    if isinstance(last, Sit):
        p = scenario.seat(last.seat_id).sitting_pose(last.offset_across_m)
        return np.array([p.x_m, p.y_m]), True
    walk = [a for a in spec.script if isinstance(a, Walk)][-1]
    return np.array(walk.waypoints_xy_m[-1]), False


def _people(scenario: Scenario, seed: int, cfg: HumanConfig) -> tuple[list[PersonModel], list[BodyState]]:
    """The scenario's people exactly as ``SimEnv.reset(seed)`` draws them (same random stream)."""
    people_seq = np.random.SeedSequence(seed).spawn(3)[0]
    rng = np.random.default_rng(people_seq)
    seats = {s.seat_id: s for s in scenario.seats}
    models, states = [], []
    for spec in (scenario.target, *scenario.others):
        params = sample_params(spec, cfg, rng)
        model = PersonModel(
            person_id=spec.person_id,
            is_target=spec is scenario.target,
            params=params,
            tasks=plan_tasks(spec.script, seats, params, cfg),
            torso_local_xy_m=torso_outline(params.torso_half_width_m, params.torso_half_depth_m, cfg.torso_vertices),
        )
        models.append(model)
        states.append(initial_state(model, spec.start))
    return models, states


def simulate_episode(seed: int, cfg: DatasetConfig, source: FeatureSource) -> EpisodeRecord:
    """Draw a scene from ``seed`` and simulate it at 40 Hz.

    PIPELINE runs the full simulator (robot, rig, people) and perception + tracking;
    TRUTH steps only the people, with the simulator's own person model and random
    stream, so their motion is the same as in the PIPELINE episode of the same seed.
    """
    from attendant.sim import SimConfig, SimEnv

    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    scenario = random_scene(rng, cfg.scenes, f"recognition-{seed}")
    sim_cfg = SimConfig(rate_hz=cfg.rate_hz)
    dt = sim_cfg.dt_s
    n_sub = 1 + len(scenario.others)
    finals = [_final_point(scenario, i) for i in range(n_sub)]
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "txy", "tvel", "tyaw", "tstate", "kxy", "kvel", "kyaw", "kstat")}
    previous: list[int | None] = [None] * n_sub
    still_s = np.zeros(n_sub)
    env = SimEnv(scenario, sim_cfg) if source is FeatureSource.PIPELINE else None
    tracks_of = pipeline_track_source(scenario) if env is not None else None
    models, states = _people(scenario, seed, sim_cfg.humans) if env is None else ([], [])
    if env is not None:
        env.reset(seed)
        truth = env.truth()
    for step in range(int(cfg.max_duration_s / dt)):
        assoc: list[Track | None] = [None] * n_sub
        if env is not None and tracks_of is not None:
            target = truth.people[0]
            cmd = _follow_command(truth.robot, np.array([target.pose.x_m, target.pose.y_m]), cfg.follow_distance_m)
            obs, truth = env.step(cmd)
            stamp = obs.stamp_s
            people = [(p.pose, p.velocity_xy_mps, p.state) for p in truth.people]
            txy = np.array([[p.pose.x_m, p.pose.y_m] for p in truth.people])
            assoc = _associate(tracks_of(obs.scans, stamp, truth.robot), txy, previous, cfg)
        else:
            states = [step_person(m, b, sim_cfg.humans, dt) for m, b in zip(models, states, strict=True)]
            stamp = (step + 1) * dt
            people = [(b.pose, b.velocity_xy_mps, b.state) for b in states]
            txy = np.array([[b.x_m, b.y_m] for b in states])
        rows["t"].append(stamp)
        rows["txy"].append(txy)
        rows["tvel"].append([p[1] for p in people])
        rows["tyaw"].append([p[0].yaw_rad for p in people])
        rows["tstate"].append([STATE_CODES.index(p[2]) for p in people])
        rows["kxy"].append([(t.x_m, t.y_m) if t else (math.nan, math.nan) for t in assoc])
        rows["kvel"].append([(t.vx_mps, t.vy_mps) if t else (math.nan, math.nan) for t in assoc])
        rows["kyaw"].append([t.yaw_rad if t else math.nan for t in assoc])
        rows["kstat"].append(
            [TRACK_NONE if t is None else (TRACK_COASTING if t.coasting else TRACK_MEASURED) for t in assoc]
        )
        for i, (pose, vel, state) in enumerate(people):
            end, seated = finals[i]
            at_end = math.hypot(pose.x_m - end[0], pose.y_m - end[1]) < 0.35
            done = (state is HumanState.SITTING) if seated else (at_end and math.hypot(*vel) < 0.05)
            still_s[i] = still_s[i] + dt if done else 0.0
        if np.all(still_s >= cfg.tail_s):
            break
    record = EpisodeRecord(
        seed=seed,
        seats=scenario.seats,
        stamps_s=np.asarray(rows["t"], dtype=np.float64),
        truth_xy_m=np.asarray(rows["txy"], dtype=np.float64).transpose(1, 0, 2),
        truth_vel_mps=np.asarray(rows["tvel"], dtype=np.float64).transpose(1, 0, 2),
        truth_yaw_rad=np.asarray(rows["tyaw"], dtype=np.float64).T,
        truth_state=np.asarray(rows["tstate"], dtype=np.int64).T,
        track_xy_m=np.asarray(rows["kxy"], dtype=np.float64).transpose(1, 0, 2),
        track_vel_mps=np.asarray(rows["kvel"], dtype=np.float64).transpose(1, 0, 2),
        track_yaw_rad=np.asarray(rows["kyaw"], dtype=np.float64).T,
        track_status=np.asarray(rows["kstat"], dtype=np.int64).T,
        encounters=(),
    )
    return EpisodeRecord(**{**record.__dict__, "encounters": find_encounters(record, cfg)})


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``[start, end)`` index pairs of the True runs of a 1-D mask."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


def find_encounters(record: EpisodeRecord, cfg: DatasetConfig) -> tuple[Encounter, ...]:
    """Sit and pass-by encounters of every subject, from the ground truth."""
    from attendant.recognition.features import seat_geometry

    t = record.stamps_s
    dt = float(np.median(np.diff(t))) if t.shape[0] > 1 else 0.025
    fronts, _ = seat_geometry(record.seats)
    sitting = STATE_CODES.index(HumanState.SITTING)
    walking = STATE_CODES.index(HumanState.WALKING)
    out: list[Encounter] = []
    for p in range(record.num_subjects):
        state = record.truth_state[p]
        xy = record.truth_xy_m[p]
        dist = np.hypot(xy[:, None, 0] - fronts[None, :, 0], xy[:, None, 1] - fronts[None, :, 1])  # (N, S)
        busy = np.zeros(t.shape[0], dtype=bool)
        sat_on: set[int] = set()
        for a, b in _runs(state == sitting):
            if a == 0:
                continue
            seat_index = int(np.argmin(dist[a]))
            sat_on.add(seat_index)
            walked = np.flatnonzero(state[:a] == walking)
            arrive = int(walked[-1]) + 1 if walked.size else 0
            leave_s = float(t[b]) if b < t.shape[0] else math.nan
            out.append(Encounter(p, seat_index, EncounterKind.SIT, float(t[arrive]), float(t[a]), float(t[a]), leave_s))
            lo = max(0, arrive - round(1.0 / dt))
            hi = min(t.shape[0], b + round(3.0 / dt))
            busy[lo:hi] = True
        for k in range(len(record.seats)):
            if k in sat_on:
                continue
            for a, b in _runs((dist[:, k] < cfg.pass_radius_m) & ~busy):
                # Only completed stretches: one still open at the end of the episode may be
                # a walk to this seat that the time limit cut before the person sat down.
                if (b - a) * dt < cfg.min_pass_s or b >= t.shape[0]:
                    continue
                closest = a + int(np.argmin(dist[a:b, k]))
                out.append(Encounter(p, k, EncounterKind.PASS_BY, float(t[a]), float(t[b - 1]), float(t[closest])))
    return tuple(sorted(out, key=lambda e: (e.start_s, e.subject)))


# ------------------------------------------------------------------------------------ cache


def cache_dir() -> Path:
    """``$ATTENDANT_CACHE`` or ``~/.cache/attendant``, with a ``recognition`` subfolder."""
    root = Path(os.environ.get("ATTENDANT_CACHE", str(Path.home() / ".cache" / "attendant")))
    return root / "recognition"


_KINDS = (SeatKind.CHAIR, SeatKind.BENCH)
_ENC = (EncounterKind.SIT, EncounterKind.PASS_BY)


def save_episodes(path: Path, episodes: Sequence[EpisodeRecord]) -> None:
    """Write episodes to one ``.npz`` (numbers only, loadable without pickle)."""
    arrays: dict[str, Any] = {"version": np.array([DATASET_VERSION]), "count": np.array([len(episodes)])}
    for i, e in enumerate(episodes):
        arrays[f"{i}/seed"] = np.array([e.seed])
        arrays[f"{i}/seats"] = np.array(
            [
                [
                    _KINDS.index(s.kind),
                    s.pose.x_m,
                    s.pose.y_m,
                    s.pose.yaw_rad,
                    s.width_m,
                    s.depth_m,
                    s.backrest_height_m,
                ]
                for s in e.seats
            ]
        )
        arrays[f"{i}/encounters"] = np.array(
            [
                [c.subject, c.seat_index, _ENC.index(c.kind), c.start_s, c.end_s, c.event_s, c.leave_s]
                for c in e.encounters
            ]
        ).reshape(-1, 7)
        for name in (
            "stamps_s",
            "truth_xy_m",
            "truth_vel_mps",
            "truth_yaw_rad",
            "truth_state",
            "track_xy_m",
            "track_vel_mps",
            "track_yaw_rad",
            "track_status",
        ):
            arrays[f"{i}/{name}"] = getattr(e, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)


def load_episodes(path: Path) -> list[EpisodeRecord]:
    """Read :func:`save_episodes` output; ValueError if it is from another dataset version."""
    with np.load(path, allow_pickle=False) as z:
        if int(z["version"][0]) != DATASET_VERSION:
            raise ValueError(f"{path}: dataset version {int(z['version'][0])}, expected {DATASET_VERSION}")
        out = []
        for i in range(int(z["count"][0])):
            seats = tuple(
                Seat(
                    f"seat{j + 1}",
                    _KINDS[int(r[0])],
                    Pose2D(r[1], r[2], r[3]),
                    width_m=r[4],
                    depth_m=r[5],
                    backrest_height_m=r[6],
                )
                for j, r in enumerate(z[f"{i}/seats"])
            )
            encounters = tuple(
                Encounter(int(r[0]), int(r[1]), _ENC[int(r[2])], float(r[3]), float(r[4]), float(r[5]), float(r[6]))
                for r in z[f"{i}/encounters"]
            )
            out.append(
                EpisodeRecord(
                    seed=int(z[f"{i}/seed"][0]),
                    seats=seats,
                    stamps_s=z[f"{i}/stamps_s"],
                    truth_xy_m=z[f"{i}/truth_xy_m"],
                    truth_vel_mps=z[f"{i}/truth_vel_mps"],
                    truth_yaw_rad=z[f"{i}/truth_yaw_rad"],
                    truth_state=z[f"{i}/truth_state"],
                    track_xy_m=z[f"{i}/track_xy_m"],
                    track_vel_mps=z[f"{i}/track_vel_mps"],
                    track_yaw_rad=z[f"{i}/track_yaw_rad"],
                    track_status=z[f"{i}/track_status"],
                    encounters=encounters,
                )
            )
    return out


def _episode_seed(seed: int, split: str, index: int) -> int:
    code = {"train": 1, "test": 2}[split]
    return int(np.random.SeedSequence([seed, code, index]).generate_state(1)[0])


def _run_one(args: tuple[int, DatasetConfig, FeatureSource]) -> EpisodeRecord:
    return simulate_episode(*args)


def generate_episodes(
    seed: int,
    split: str,
    n_sit: int,
    n_pass_by: int,
    cfg: DatasetConfig,
    source: FeatureSource,
    jobs: int,
    usable: Callable[[EpisodeRecord, Encounter], bool],
    progress: Callable[[str], None] | None = None,
    start: Sequence[EpisodeRecord] = (),
    checkpoint: Callable[[list[EpisodeRecord]], None] | None = None,
) -> list[EpisodeRecord]:
    """Simulate episodes (``jobs`` processes) until ``usable`` encounters reach both counts.

    Episode ``i`` of a split always has the same seed, so the result does not depend on
    ``jobs``; ``start`` holds episodes ``0 .. len(start) - 1`` already simulated.
    ``checkpoint`` is called with the episodes so far after every batch.
    """
    episodes = list(start)
    sits = sum(1 for e in episodes for c in e.encounters if c.kind is EncounterKind.SIT and usable(e, c))
    passes = sum(1 for e in episodes for c in e.encounters if c.kind is EncounterKind.PASS_BY and usable(e, c))
    index = len(episodes)
    if sits >= n_sit and passes >= n_pass_by:
        return episodes
    batch = max(4, 4 * jobs)
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    pool = ctx.Pool(jobs) if jobs > 1 else None
    try:
        while sits < n_sit or passes < n_pass_by:
            args = [(_episode_seed(seed, split, index + k), cfg, source) for k in range(batch)]
            index += batch
            results = pool.map(_run_one, args) if pool is not None else [_run_one(a) for a in args]
            for e in results:
                episodes.append(e)
                sits += sum(1 for c in e.encounters if c.kind is EncounterKind.SIT and usable(e, c))
                passes += sum(1 for c in e.encounters if c.kind is EncounterKind.PASS_BY and usable(e, c))
            if progress is not None:
                progress(f"{split}: {len(episodes)} episodes, {sits}/{n_sit} sit, {passes}/{n_pass_by} pass-by")
            if checkpoint is not None:
                checkpoint(episodes)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    return episodes


def episodes_cached(
    seed: int,
    split: str,
    n_sit: int,
    n_pass_by: int,
    cfg: DatasetConfig,
    source: FeatureSource,
    jobs: int,
    usable: Callable[[EpisodeRecord, Encounter], bool],
    progress: Callable[[str], None] | None = None,
) -> tuple[list[EpisodeRecord], Path]:
    """:func:`generate_episodes`, read from / written to the cache."""
    key = cfg.key()
    if source is FeatureSource.PIPELINE:
        from attendant.perception.detector import default_model_path

        key += "-" + hashlib.sha1(default_model_path().read_bytes()).hexdigest()[:8]
    name = f"episodes-{source.value}-{split}-s{seed}-{n_sit}x{n_pass_by}-v{DATASET_VERSION}-{__version__}-{key}.npz"
    path = cache_dir() / name
    cached: list[EpisodeRecord] = []
    if path.exists():
        try:
            # Encounters are recomputed from the recorded ground truth (cheap), so a change of
            # the labelling rules needs no new simulation.
            cached = [refresh_encounters(e, cfg) for e in load_episodes(path)]
        except (OSError, ValueError, KeyError) as exc:
            if progress is not None:
                progress(f"ignoring unreadable cache {path}: {exc}")
    episodes = generate_episodes(
        seed, split, n_sit, n_pass_by, cfg, source, jobs, usable, progress, cached, lambda e: save_episodes(path, e)
    )
    return episodes, path


def refresh_encounters(record: EpisodeRecord, cfg: DatasetConfig) -> EpisodeRecord:
    """``record`` with its encounters found again by :func:`find_encounters`."""
    return EpisodeRecord(**{**record.__dict__, "encounters": find_encounters(record, cfg)})
