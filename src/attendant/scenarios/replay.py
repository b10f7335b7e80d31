"""Real walking paths from the ETH/UCY recordings, fitted into a generated world as someone's ordinary script.

The recordings (``<data>/pedestrians/{eth,zara01}/obsmat.txt``; ``<data>`` is ``$ATTENDANT_DATA``
or ``../shared/data`` beside the project, see its ``README.md``) are read once per process
(:func:`tracks`): every pedestrian's positions, one per annotated frame (0.4 s apart). A family
that wants a real walker asks :func:`fit_walker`, which takes a piece of a track (3.2-20 s),
turns and moves it into the map (the family's :data:`Placement`), cuts it to its longest stretch
that keeps :data:`~attendant.scenarios.checks.PATH_CLEARANCE_M` plus :data:`FIT_MARGIN_M` from
walls, obstacles and seats, starts clear of everyone's start and ends (where the walker then
stands) :data:`~attendant.scenarios.checks.PASSING_M` from the target's path, and writes it
(:func:`replay_script`) as plain script steps: ``walk`` steps through waypoints at least
:data:`SPACING_M` apart, each at the recorded speed of its stretch (a walk per stretch of about
one speed), ``stand`` steps for the recorded stops, and a last ``stand`` for good. The scenario
file therefore needs no recording to load, and can be edited like any other.

Without the recordings :func:`tracks` is empty and says so once per process with a
:class:`ReplayUnavailable` warning; the families then keep their synthetic walkers.
"""

from __future__ import annotations

import functools
import math
import os
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from attendant.scenarios.checks import (
    PASSING_M,
    PATH_CLEARANCE_M,
    PEOPLE_APART_M,
    ROBOT_APART_M,
    START_CLEARANCE_M,
    Scene,
    densify,
    walking_legs,
)
from attendant.scenarios.rooms import Hall
from attendant.scenarios.scripts import person, pose, stand, walk
from attendant.sim.pedestrians import ANNOTATION_PERIOD_S, load_obsmat
from attendant.types import FloatArray, Pose2D
from attendant.world.furniture import Seat
from attendant.world.scenario import Action, PersonSpec, Walk

DATA_ENV = "ATTENDANT_DATA"
"""Environment variable naming the shared real-data folder (default ``../shared/data`` beside the project)."""
RECORDINGS = ("eth", "zara01")
"""The recordings read, by folder under ``<data>/pedestrians``."""
MIN_PIECE_POINTS = 9
"""Fewest annotations in a replayed piece (3.2 s)."""
MAX_PIECE_POINTS = 51
"""Most annotations in a replayed piece (20 s)."""
MIN_PIECE_M = 2.5
"""Shortest distance (m) a replayed piece walks."""
FIT_MARGIN_M = 0.03
"""Clearance (m) kept beyond the checks' own, so that rounding waypoints cannot break them."""
SPACING_M = 0.25
"""Least distance between written waypoints (m); the simulator passes a waypoint 0.3 m from it."""
STOP_MPS = 0.2
"""Below this speed (m/s) for :data:`MIN_STOP_S` or more, a recorded pedestrian is standing."""
MIN_STOP_S = 0.8
"""Shortest recorded stop (s) written as a ``stand`` step."""
MAX_STOP_DRIFT_M = 0.15
"""Most a recorded stop may drift (m); a slow spell that drifts further is walked, slowly."""
SPEED_BAND_MPS = 0.1
"""Waypoints whose speeds (m/s) differ by less than this from their walk's share its one ``speed_mps``."""
SPEED_LIMITS_MPS = (0.1, 2.5)
"""Range a written walk's speed is clipped to (m/s)."""
TRIES = 12
"""Pieces tried per walker before the family keeps its synthetic walker."""
REPLAY_SHARE = 0.6
"""The share of a family's walkers drawn to walk a real recorded path (when the recordings are there)."""

Placement = Callable[[np.random.Generator, FloatArray], Pose2D]
"""Draws the transform (recorded frame -> map) of a piece ``(K, 2)`` of a track (m)."""


class ReplayUnavailable(UserWarning):
    """No ETH/UCY recordings were found: generated worlds use synthetic walkers only."""


@dataclass(frozen=True, eq=False)
class Track:
    """One recorded pedestrian: ``xy_m`` ``(K, 2)`` their positions (recorded frame, m), 0.4 s apart."""

    recording: str
    pedestrian_id: int
    xy_m: FloatArray

    @property
    def label(self) -> str:
        """``recording:id``, e.g. ``eth:171``."""
        return f"{self.recording}:{self.pedestrian_id}"


DEFAULT_DATA = Path(__file__).resolve().parents[4] / "shared" / "data"
"""The shared real-data folder without ``$ATTENDANT_DATA``: ``../shared/data`` beside the project."""


def data_root() -> Path:
    """The shared real-data folder: ``$ATTENDANT_DATA``, or :data:`DEFAULT_DATA`."""
    env = os.environ.get(DATA_ENV)
    return Path(env) if env else DEFAULT_DATA


def _tracks_of(recording: str, rows: FloatArray) -> list[Track]:
    """The usable tracks of one obsmat table: per pedestrian, their longest run of consecutive frames."""
    frames = np.unique(rows[:, 0])
    step = float(np.diff(frames).min()) if frames.size > 1 else 1.0
    out = []
    for pid in np.unique(rows[:, 1]):
        mine = rows[rows[:, 1] == pid]
        mine = mine[np.argsort(mine[:, 0], kind="stable")]
        breaks = np.flatnonzero(np.diff(mine[:, 0]) > 1.5 * step) + 1
        runs = np.split(mine, breaks)
        run = max(runs, key=lambda r: r.shape[0])
        xy = np.ascontiguousarray(run[:, [2, 4]], dtype=np.float64)
        if xy.shape[0] >= MIN_PIECE_POINTS and float(np.hypot(*np.diff(xy, axis=0).T).sum()) >= MIN_PIECE_M:
            out.append(Track(recording, int(pid), xy))
    return out


@functools.cache
def _library(root: str) -> tuple[Track, ...]:
    """The tracks of every recording of :data:`RECORDINGS` found under ``root``, in that order (cached)."""
    found: list[Track] = []
    for recording in RECORDINGS:
        path = Path(root) / "pedestrians" / recording / "obsmat.txt"
        if path.is_file():
            found += _tracks_of(recording, load_obsmat(path))
    return tuple(found)


_TOLD: set[str] = set()
"""The data folders already reported missing in this process."""


def tracks() -> tuple[Track, ...]:
    """Every usable track of the recordings found under :func:`data_root` (read once per process).

    Empty without them, with a :class:`ReplayUnavailable` warning the first time for that
    folder. An unreadable recording raises :class:`~attendant.errors.InputFileError`.
    """
    root = str(data_root())
    library = _library(root)
    if not library and root not in _TOLD:
        _TOLD.add(root)
        warnings.warn(
            ReplayUnavailable(
                f"real walking paths not replayed: no ETH/UCY recordings in {root}/pedestrians "
                f"(set {DATA_ENV}); generated worlds use synthetic walkers instead"
            ),
            stacklevel=2,
        )
    return library


def replay_script(xy_m: FloatArray, period_s: float = ANNOTATION_PERIOD_S) -> tuple[Pose2D, list[Action]]:
    """The start pose and script steps that walk the positions ``xy_m`` ``(K, 2)`` (m), one per ``period_s``.

    Recorded stops (below :data:`STOP_MPS` for :data:`MIN_STOP_S` or more, drifting no more
    than :data:`MAX_STOP_DRIFT_M`) become ``stand`` steps of their length (the drift is walked in
    the first stretch after the stop, so that its end is reached on time); the motion between becomes ``walk`` steps through waypoints at
    least :data:`SPACING_M` apart, at the recorded mean speed of each stretch of about one
    speed (within :data:`SPEED_BAND_MPS`). A last ``stand`` for good ends the script. The
    script's walking time equals the recording's (up to rounding and :data:`SPEED_LIMITS_MPS`).
    """
    pts = np.asarray(xy_m, dtype=np.float64)
    speeds = np.hypot(*np.diff(pts, axis=0).T) / period_s
    still = speeds < STOP_MPS
    stop_len = math.ceil(MIN_STOP_S / period_s - 1e-9)
    steps: list[Action] = []
    legs: list[tuple[tuple[float, float], float, float]] = []  # waypoint, distance (m), time (s)
    anchor, elapsed, i = pts[0], 0.0, 0
    while i < speeds.shape[0]:
        run = 0
        while i + run < speeds.shape[0] and still[i + run]:
            run += 1
        whole = i == 0 or not still[i - 1]  # a still spell is stood whole or walked whole
        if whole and run >= stop_len and float(np.hypot(*(pts[i + run] - pts[i]))) <= MAX_STOP_DRIFT_M:
            if elapsed > 0.0 and float(np.hypot(*(pts[i] - anchor))) >= 0.05:
                legs.append(((float(pts[i, 0]), float(pts[i, 1])), float(np.hypot(*(pts[i] - anchor))), elapsed))
                anchor = pts[i]
            steps += _walks(legs)
            legs = []
            steps.append(stand(run * period_s))
            elapsed, i = 0.0, i + run
            continue
        elapsed += period_s
        i += 1
        gap = float(np.hypot(*(pts[i] - anchor)))
        if gap >= SPACING_M or (i == speeds.shape[0] and gap >= 0.05):
            legs.append(((float(pts[i, 0]), float(pts[i, 1])), gap, elapsed))
            anchor, elapsed = pts[i], 0.0
    steps += _walks(legs)
    steps.append(stand())
    first = next((s.waypoints_xy_m[0] for s in steps if isinstance(s, Walk)), None)
    heading = 0.0 if first is None else math.atan2(first[1] - pts[0, 1], first[0] - pts[0, 0])
    return pose(float(pts[0, 0]), float(pts[0, 1]), heading), steps


def _walks(legs: Sequence[tuple[tuple[float, float], float, float]]) -> list[Action]:
    """``walk`` steps through the waypoints of ``legs``, one per stretch of about one speed."""
    out: list[Action] = []
    points: list[tuple[float, float]] = []
    distance = time = 0.0
    for waypoint, d, t in legs:
        if points and abs(d / t - distance / time) > SPEED_BAND_MPS:
            out.append(walk(points, min(max(distance / time, SPEED_LIMITS_MPS[0]), SPEED_LIMITS_MPS[1])))
            points, distance, time = [], 0.0, 0.0
        points.append(waypoint)
        distance += d
        time += t
    if points:
        out.append(walk(points, min(max(distance / time, SPEED_LIMITS_MPS[0]), SPEED_LIMITS_MPS[1])))
    return out


def _segment_clearance_m(scene: Scene, xy_m: FloatArray) -> FloatArray:
    """Least clearance (m) along each segment ``(K - 1,)`` of the polyline ``xy_m`` ``(K, 2)``, sampled at 5 cm."""
    seg = np.diff(xy_m, axis=0)
    n = max(2, math.ceil(float(np.hypot(*seg.T).max(initial=0.0)) / 0.05) + 1)
    u = np.linspace(0.0, 1.0, n)
    samples = xy_m[:-1, None, :] + u[None, :, None] * seg[:, None, :]
    return np.asarray(scene.clearance_m(samples.reshape(-1, 2)).reshape(seg.shape[0], n).min(axis=1))


def _distance_to(points_xy_m: FloatArray, others_xy_m: FloatArray) -> FloatArray:
    """Distance (m) from each point ``(K, 2)`` to the nearest of the points ``others_xy_m`` ``(M, 2)``."""
    if others_xy_m.shape[0] == 0:
        return np.full(points_xy_m.shape[0], np.inf)
    d = points_xy_m[:, None, :] - others_xy_m[None, :, :]
    return np.asarray(np.sqrt((d**2).sum(axis=2)).min(axis=1))


def _segments_distance(points_xy_m: FloatArray, segments_m: FloatArray) -> FloatArray:
    """Distance (m) from each point ``(K, 2)`` to the nearest segment ``(S, 4)`` (``x0, y0, x1, y1``)."""
    if segments_m.shape[0] == 0:
        return np.full(points_xy_m.shape[0], np.inf)
    a, ab = segments_m[None, :, :2], segments_m[None, :, 2:] - segments_m[None, :, :2]
    ap = points_xy_m[:, None, :] - a
    length2 = (ab**2).sum(axis=2)
    u = np.clip((ap * ab).sum(axis=2) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    d = ap - u[:, :, None] * ab
    return np.asarray(np.sqrt((d**2).sum(axis=2)).min(axis=1))


def path_segments(person_: PersonSpec, seats: Sequence[Seat]) -> FloatArray:
    """The segments ``(S, 4)`` (m) of everything ``person_`` walks (a point: one segment of length 0)."""
    legs = walking_legs(person_, {s.seat_id: s for s in seats})
    segs = [np.concatenate([np.asarray(g.points_xy_m[:-1]), np.asarray(g.points_xy_m[1:])], axis=1) for g in legs]
    if not segs:
        here = [person_.start.x_m, person_.start.y_m]
        return np.array([here + here], dtype=np.float64)
    return np.concatenate(segs).astype(np.float64)


@dataclass(frozen=True, eq=False)
class Keep:
    """What a replayed walker keeps clear of (m): people's starts ``(N, 2)``, the robot's start, the target's path.

    ``target_segments_m`` ``(S, 4)``: the segments the target walks (:func:`path_segments`).
    """

    starts_xy_m: FloatArray
    robot_xy_m: tuple[float, float]
    target_segments_m: FloatArray


def _best_run(scene: Scene, xy: FloatArray, keep: Keep) -> slice | None:
    """The longest stretch of ``xy`` that keeps clear of everything and may start and end where it does."""
    ok = _segment_clearance_m(scene, xy) >= PATH_CLEARANCE_M + FIT_MARGIN_M
    room = scene.clearance_m(xy) >= START_CLEARANCE_M + FIT_MARGIN_M
    off_path = _segments_distance(xy, keep.target_segments_m) >= PASSING_M + 0.1
    apart = _distance_to(xy, keep.starts_xy_m) >= PEOPLE_APART_M + 0.1
    robot = np.hypot(xy[:, 0] - keep.robot_xy_m[0], xy[:, 1] - keep.robot_xy_m[1]) >= ROBOT_APART_M + 0.4
    can_start = room & off_path & apart & robot
    can_end = room & off_path
    best: slice | None = None
    k = 0
    while k < ok.shape[0]:
        if not ok[k]:
            k += 1
            continue
        j = k
        while j < ok.shape[0] and ok[j]:
            j += 1
        # segments k..j-1 are clear: points k..j
        starts = np.flatnonzero(can_start[k : j + 1]) + k
        ends = np.flatnonzero(can_end[k : j + 1]) + k
        long_enough = starts.size and ends.size and ends[-1] - starts[0] + 1 >= MIN_PIECE_POINTS
        if long_enough and (best is None or ends[-1] - starts[0] > best.stop - 1 - best.start):
            best = slice(int(starts[0]), int(ends[-1]) + 1)
        k = j
    return best


@dataclass(frozen=True, eq=False)
class Fitted:
    """A replayed walker: their ``spec``, the ``label`` naming the path, and where it came from.

    ``xy_m`` ``(K, 2)``: the recorded positions walked, in the map (m), 0.4 s apart;
    ``first``: the index of the first of them in ``track.xy_m``; ``transform``: recorded
    frame -> map.
    """

    spec: PersonSpec
    label: str
    track: Track
    first: int
    transform: Pose2D
    xy_m: FloatArray


def fit_walker(
    person_id: str,
    library: Sequence[Track],
    rng: np.random.Generator,
    scene: Scene,
    place: Placement,
    keep: Keep,
) -> Fitted | None:
    """A person walking a real path of ``library`` fitted into ``scene`` by ``place``; None if none fits.

    Up to :data:`TRIES` pieces are drawn: a track, a start in it, :data:`MAX_PIECE_POINTS` at
    most; the piece is placed, cut to its best stretch (see the module's description) of at
    least :data:`MIN_PIECE_POINTS` annotations and :data:`MIN_PIECE_M`, and written as a
    script whose waypoints are checked once more as written. The label reads
    ``<person>=<recording>:<pedestrian>@<seconds into their track>s``.
    """
    if not library:
        return None
    for _ in range(TRIES):
        track = library[int(rng.integers(len(library)))]
        first = int(rng.integers(0, track.xy_m.shape[0] - MIN_PIECE_POINTS + 1))
        piece = track.xy_m[first : first + MAX_PIECE_POINTS]
        transform = place(rng, piece)
        xy = transform.transform_points(piece)
        run = _best_run(scene, xy, keep)
        if run is None:
            continue
        fitted = xy[run]
        if float(np.hypot(*np.diff(fitted, axis=0).T).sum()) < MIN_PIECE_M:
            continue
        start, script = replay_script(fitted)
        written = [(start.x_m, start.y_m)] + [p for s in script if isinstance(s, Walk) for p in s.waypoints_xy_m]
        if len(written) < 2 or not scene.walkable(densify(written)):
            continue
        at = (first + run.start) * ANNOTATION_PERIOD_S
        label = f"{person_id}={track.label}@{at:.1f}s"
        return Fitted(person(person_id, start, script), label, track, first + run.start, transform, fitted)
    return None


def _chord_heading(piece: FloatArray) -> float:
    """Direction (rad) from a piece's first to its last position (0 for a piece that ends where it began)."""
    d = piece[-1] - piece[0]
    return math.atan2(float(d[1]), float(d[0])) if float(np.hypot(*d)) > 0.5 else 0.0


def along_placement(start_xy_m: Callable[[np.random.Generator], tuple[float, float]], heading_rad: float) -> Placement:
    """Place a piece to start at a drawn point (m) and head ``heading_rad`` overall (within about 5 deg)."""

    def place(rng: np.random.Generator, piece: FloatArray) -> Pose2D:
        yaw = heading_rad - _chord_heading(piece) + float(rng.normal(0.0, math.radians(5.0)))
        x, y = start_xy_m(rng)
        turned = Pose2D(0.0, 0.0, yaw).transform_points(piece[:1])[0]
        return Pose2D(x - float(turned[0]), y - float(turned[1]), yaw)

    return place


def anywhere_placement(hall: Hall, margin_m: float = 0.5) -> Placement:
    """Place a piece turned any way with its middle position anywhere ``margin_m`` inside ``hall`` (m)."""

    def place(rng: np.random.Generator, piece: FloatArray) -> Pose2D:
        yaw = float(rng.uniform(-math.pi, math.pi))
        x, y = hall.uniform(rng, margin_m)
        turned = Pose2D(0.0, 0.0, yaw).transform_points(piece[piece.shape[0] // 2 : piece.shape[0] // 2 + 1])[0]
        return Pose2D(x - float(turned[0]), y - float(turned[1]), yaw)

    return place


def start_points(people: Sequence[PersonSpec]) -> FloatArray:
    """The starts ``(N, 2)`` of ``people`` (m)."""
    return np.array([[p.start.x_m, p.start.y_m] for p in people], dtype=np.float64).reshape(-1, 2)


class ReplaySlots:
    """The walkers of one draw that may walk a real path: how many were drawn to, and the paths they walk.

    Made once the map, the seats, the robot's and the target's starts and the target's
    script are final; :meth:`maybe` then decides each walker in turn.
    """

    def __init__(self, scene: Scene, robot: Pose2D, target: PersonSpec, seats: Sequence[Seat]) -> None:
        self.library = tracks()
        self.scene = scene
        self.robot_xy_m = (robot.x_m, robot.y_m)
        self.target_segments_m = path_segments(target, seats)
        self.slots = 0
        self.used: list[str] = []

    def maybe(
        self, rng: np.random.Generator, synthetic: PersonSpec, others: Sequence[PersonSpec], place: Placement
    ) -> PersonSpec:
        """``synthetic``, or in :data:`REPLAY_SHARE` of the draws a real walker placed by ``place``, if one fits.

        ``others``: everyone placed so far (their starts are kept clear of). Draws the same
        from ``rng`` whether or not the recordings are there (the fit has its own stream), so
        a world without them differs only in its walkers.
        """
        slot = rng.uniform() < REPLAY_SHARE
        sub_seed = int(rng.integers(2**32))
        if not slot:
            return synthetic
        self.slots += 1
        if not self.library:
            return synthetic
        keep = Keep(start_points(others), self.robot_xy_m, self.target_segments_m)
        fitted = fit_walker(synthetic.person_id, self.library, np.random.default_rng(sub_seed), self.scene, place, keep)
        if fitted is None:
            return synthetic
        self.used.append(fitted.label)
        return fitted.spec

    def note(self) -> str:
        """The summary's words on the slots: how many walk real paths ('' without slots)."""
        if not self.slots:
            return ""
        if not self.library:
            return f"; {self.slots} walker(s) synthetic (no ETH/UCY recordings)"
        return f"; {len(self.used)} of {self.slots} walker(s) on real ETH/UCY paths"
