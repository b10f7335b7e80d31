"""Scenario files: the map, the seats, the robot's start, the target's script, other people.

The format is documented in ``docs/scenarios.md``. Loading validates everything and
raises :class:`~attendant.errors.InputFileError` naming the file and the dotted field
(``target.script[2].sit.seat``) for the first problem found: the limits of every YAML
input (:mod:`attendant.yaml_input`), unknown or misspelt keys in every mapping (poses
included), every number finite and in the range of its constant below, seats and
starting positions in free space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attendant.errors import InputFileError, quote, shorten_path
from attendant.types import Pose2D
from attendant.validation import Range
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OccupancyGrid, load_map
from attendant.yaml_input import named_file, read_yaml

SHIPPED_DIR = Path(__file__).resolve().parent / "data"
"""Folder of the shipped maps and scenarios."""

POSITION_M = Range(-1e6, 1e6, "m")
"""Coordinates of poses and waypoints (m); they must also lie on the map."""
YAW_DEG = Range(-360.0, 360.0, "deg")
"""Headings (``yaw_deg``, degrees)."""
DURATION_S = Range(0.0, 3600.0, "s", open_low=True)
"""The episode's ``duration_s`` and any finite step duration (s; a step may also last for good)."""
SPEED_MPS = Range(0.0, 3.0, "m/s", open_low=True)
"""A person's or a walk's ``speed_mps`` (m/s)."""
BODY_SCALE = Range(0.5, 1.5)
"""A person's ``body_scale`` (the simulator draws 0.9-1.1)."""
OFFSET_ACROSS_M = Range(-5.0, 5.0, "m")
"""A sitter's ``offset_across_m`` along the seat (m; clipped to the seat's width)."""
SEAT_WIDTH_M = Range(0.0, 10.0, "m", open_low=True)
"""A seat's ``width_m`` (m)."""
SEAT_DEPTH_M = Range(0.0, 3.0, "m", open_low=True)
"""A seat's ``depth_m`` (m)."""
SEAT_HEIGHT_M = Range(0.0, 1.5, "m", open_low=True)
"""A seat's ``seat_height_m`` (m)."""
BACKREST_HEIGHT_M = Range(0.0, 2.0, "m")
"""A seat's ``backrest_height_m`` (m; 0: none)."""
PEDESTRIAN_ID = Range(0.0, 1e9, integer=True)
"""A replayed pedestrian's ``id`` in its recording."""
RECORDING_START_S = Range(0.0, 86400.0, "s")
"""A replayed pedestrian's ``start_s`` into the recording (s)."""
MAX_SEATS = 100
"""The most seats a scenario registers."""
MAX_OTHERS = 50
"""The most other people (``others``) in a scenario."""
MAX_STEPS = 1000
"""The most steps in one person's script."""
MAX_WAYPOINTS = 1000
"""The most waypoints in one walk."""
FOREVER = ("inf", ".inf", "forever")
"""How a step's ``duration_s`` may also say "for good" (besides YAML's ``.inf``)."""


@dataclass(frozen=True)
class Walk:
    """Walk through ``waypoints_xy_m`` in order at ``speed_mps`` (None: the person's own speed)."""

    waypoints_xy_m: tuple[tuple[float, float], ...]
    speed_mps: float | None = None


@dataclass(frozen=True)
class Sit:
    """Approach ``seat_id``, turn, sit down, and stay seated ``duration_s`` (inf: for good)."""

    seat_id: str
    offset_across_m: float = 0.0
    duration_s: float = math.inf


@dataclass(frozen=True)
class StandUp:
    """Stand up from the seat one is on."""


@dataclass(frozen=True)
class Stand:
    """Stand still for ``duration_s`` (inf: for good)."""

    duration_s: float = math.inf


Action = Walk | Sit | StandUp | Stand


@dataclass(frozen=True)
class PedestrianTrack:
    """Replay a real pedestrian path from an ETH/UCY ``obsmat.txt`` file.

    The recorded positions are mapped into the scenario's map by ``transform``
    (recorded frame -> map frame), starting ``start_s`` seconds into the recording.
    """

    file: Path
    pedestrian_id: int
    transform: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    start_s: float = 0.0


@dataclass(frozen=True)
class PersonSpec:
    """One person in the scene: where they start and what they do.

    ``speed_mps`` and ``body_scale`` of None are drawn per person from the episode's
    seeded generator (speed in 0.8-1.4 m/s). ``aware``: they notice the robot and keep
    their distance from it and from the others while walking (default: robot-blind).
    """

    person_id: str
    start: Pose2D
    script: tuple[Action, ...] = ()
    speed_mps: float | None = None
    body_scale: float | None = None
    pedestrian: PedestrianTrack | None = None
    aware: bool = False


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario, with its map loaded."""

    name: str
    description: str
    source: Path
    map_path: Path
    grid: OccupancyGrid
    seats: tuple[Seat, ...]
    robot_start: Pose2D
    target: PersonSpec
    others: tuple[PersonSpec, ...]
    duration_s: float

    def seat(self, seat_id: str) -> Seat:
        """The seat named ``seat_id``; KeyError if there is none."""
        for s in self.seats:
            if s.seat_id == seat_id:
                return s
        raise KeyError(seat_id)

    def final_target_pose(self) -> Pose2D | None:
        """Where the target ends its script seated, or None if it does not end seated."""
        seated: Pose2D | None = None
        for action in self.target.script:
            if isinstance(action, Sit):
                seat = self.seat(action.seat_id)
                seated = seat.sitting_pose(action.offset_across_m)
            elif isinstance(action, (Walk, StandUp)):
                seated = None
        return seated


class _Fields:
    """Reads one mapping of a scenario file, naming the dotted field on every error."""

    def __init__(self, path: Path, doc: Any, prefix: str) -> None:
        self.path = path
        self.prefix = prefix
        if not isinstance(doc, dict):
            raise InputFileError(path, f"expected a mapping, got {type(doc).__name__}", prefix or None)
        self.doc: dict[str, Any] = doc

    def name(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix else key

    def fail(self, key: str, message: str) -> InputFileError:
        return InputFileError(self.path, message, self.name(key))

    def has(self, key: str) -> bool:
        return key in self.doc

    def raw(self, key: str) -> Any:
        if key not in self.doc:
            raise self.fail(key, "missing required field")
        return self.doc[key]

    def number(self, key: str, allowed: Range, default: float | None = None) -> float:
        """The number at ``key`` within ``allowed`` (``default`` if absent; required if that is None)."""
        if key not in self.doc and default is not None:
            return default
        try:
            return allowed.read(self.raw(key))
        except ValueError as exc:
            raise self.fail(key, str(exc)) from None

    def duration(self, key: str) -> float:
        """A step's duration (s): :data:`DURATION_S`, or for good (inf, the default)."""
        value = self.doc.get(key, math.inf)
        if value == math.inf or (isinstance(value, str) and value.strip().lower() in FOREVER):
            return math.inf
        return self.number(key, DURATION_S)

    def flag(self, key: str, default: bool) -> bool:
        """The boolean at ``key`` (``default`` if absent); YAML's ``true`` / ``false`` only."""
        value = self.doc.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {quote(value)}")
        return value

    def text(self, key: str, default: str | None = None) -> str:
        if key not in self.doc:
            if default is None:
                raise self.fail(key, "missing required field")
            return default
        value = self.doc[key]
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"expected a non-empty string, got {quote(value)}")
        return value

    def file(self, key: str, base: Path) -> Path:
        """The file named at ``key``, relative to the folder ``base``."""
        try:
            return named_file(base, self.text(key))
        except ValueError as exc:
            raise self.fail(key, str(exc)) from None

    def sub(self, key: str) -> _Fields:
        return _Fields(self.path, self.raw(key), self.name(key))

    def items(self, key: str, most: int) -> list[Any]:
        """The list at ``key`` (empty if absent), of at most ``most`` entries."""
        if key not in self.doc:
            return []
        value = self.doc[key]
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list, got {type(value).__name__}")
        if len(value) > most:
            raise self.fail(key, f"at most {most} entries, got {len(value)}")
        return value

    def pose(self, key: str) -> Pose2D:
        """``{x_m, y_m, yaw_deg}`` at ``key`` (yaw 0 if absent; any other key is an error)."""
        p = self.sub(key)
        p.check_keys({"x_m", "y_m", "yaw_deg"})
        return Pose2D(
            p.number("x_m", POSITION_M), p.number("y_m", POSITION_M), math.radians(p.number("yaw_deg", YAW_DEG, 0.0))
        )

    def check_keys(self, allowed: set[str]) -> None:
        unknown = sorted(set(self.doc) - allowed)
        if unknown:
            raise self.fail(unknown[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")


def _exists(path: Path) -> bool:
    """Whether ``path`` exists; False also for a name the system refuses (too long)."""
    try:
        return path.exists()
    except OSError:
        return False


def _point(path: Path, value: Any, name: str) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2):
        raise InputFileError(path, f"expected [x_m, y_m], got {quote(value)}", name)
    try:
        return (POSITION_M.read(value[0]), POSITION_M.read(value[1]))
    except ValueError as exc:
        raise InputFileError(path, f"expected [x_m, y_m]: {exc}", name) from None


ACTIONS = ("walk", "sit", "stand_up", "stand")
"""The kinds of script step."""


def _action(path: Path, doc: Any, name: str) -> Action:
    if not isinstance(doc, dict) or len(doc) != 1:
        raise InputFileError(path, "each script step is a mapping with one key: walk, sit, stand_up or stand", name)
    ((kind, body),) = doc.items()
    if kind not in ACTIONS:
        raise InputFileError(path, f"unknown action {quote(kind)} (walk, sit, stand_up, stand)", name)
    f = _Fields(path, {} if body is None else body, f"{name}.{kind}")
    if kind == "walk":
        f.check_keys({"to", "speed_mps"})
        pts = f.items("to", MAX_WAYPOINTS)
        if not pts:
            raise f.fail("to", "needs at least one waypoint")
        waypoints = tuple(_point(path, p, f"{f.name('to')}[{i}]") for i, p in enumerate(pts))
        speed = f.number("speed_mps", SPEED_MPS) if f.has("speed_mps") else None
        return Walk(waypoints, speed)
    if kind == "sit":
        f.check_keys({"seat", "offset_across_m", "duration_s"})
        return Sit(f.text("seat"), f.number("offset_across_m", OFFSET_ACROSS_M, 0.0), f.duration("duration_s"))
    if kind == "stand_up":
        f.check_keys(set())
        return StandUp()
    f.check_keys({"duration_s"})
    return Stand(f.duration("duration_s"))


def _person(path: Path, doc: Any, name: str, default_id: str) -> PersonSpec:
    f = _Fields(path, doc, name)
    f.check_keys({"id", "start", "script", "speed_mps", "body_scale", "pedestrian", "aware"})
    script = tuple(_action(path, a, f"{name}.script[{i}]") for i, a in enumerate(f.items("script", MAX_STEPS)))
    pedestrian = None
    if f.has("pedestrian"):
        p = f.sub("pedestrian")
        p.check_keys({"file", "id", "transform", "start_s"})
        file = p.file("file", path.parent)
        if not _exists(file):
            raise p.fail("file", f"{shorten_path(file)} does not exist")
        transform = p.pose("transform") if p.has("transform") else Pose2D(0.0, 0.0, 0.0)
        pid = int(p.number("id", PEDESTRIAN_ID))
        pedestrian = PedestrianTrack(file, pid, transform, p.number("start_s", RECORDING_START_S, 0.0))
    if pedestrian is None and not f.has("start"):
        raise f.fail("start", "missing required field")
    start = f.pose("start") if f.has("start") else Pose2D(0.0, 0.0, 0.0)
    speed = f.number("speed_mps", SPEED_MPS) if f.has("speed_mps") else None
    scale = f.number("body_scale", BODY_SCALE) if f.has("body_scale") else None
    aware = f.flag("aware", False)
    return PersonSpec(f.text("id", default_id), start, script, speed, scale, pedestrian, aware)


def _seat(path: Path, doc: Any, name: str) -> Seat:
    f = _Fields(path, doc, name)
    f.check_keys({"id", "kind", "pose", "width_m", "depth_m", "seat_height_m", "backrest_height_m"})
    kind_text = f.text("kind")
    try:
        kind = SeatKind(kind_text)
    except ValueError:
        raise f.fail("kind", f"expected 'chair' or 'bench', got {quote(kind_text)}") from None
    default_width = 0.45 if kind is SeatKind.CHAIR else 1.5
    return Seat(
        seat_id=f.text("id"),
        kind=kind,
        pose=f.pose("pose"),
        width_m=f.number("width_m", SEAT_WIDTH_M, default_width),
        depth_m=f.number("depth_m", SEAT_DEPTH_M, 0.45),
        seat_height_m=f.number("seat_height_m", SEAT_HEIGHT_M, 0.45),
        backrest_height_m=f.number("backrest_height_m", BACKREST_HEIGHT_M, 0.85 if kind is SeatKind.CHAIR else 0.0),
    )


SEAT_SAMPLES = 200
"""Most points per side at which a seat's footprint is checked for obstacles."""


def _check_seat_floor(path: Path, grid: OccupancyGrid, seat: Seat, name: str) -> None:
    """Refuse a seat that reaches off the map or stands on an obstacle (a seat inside a pillar).

    The footprint, less one cell along its edge (a seat may touch a wall), is sampled at
    half a cell, or at :data:`SEAT_SAMPLES` points per side for a very fine map.
    """
    p = seat.pose
    if not grid.inside(seat.corners_xy()).all():
        raise InputFileError(path, f"the seat at ({p.x_m:.2f}, {p.y_m:.2f}) m reaches outside the map", name)
    half_depth = max(seat.depth_m / 2.0 - grid.resolution_m, 0.0)
    half_width = max(seat.width_m / 2.0 - grid.resolution_m, 0.0)
    along, across = (
        np.linspace(-h, h, min(SEAT_SAMPLES, math.ceil(4.0 * h / grid.resolution_m) + 1))
        for h in (half_depth, half_width)
    )
    local = np.stack(np.meshgrid(along, across), axis=-1).reshape(-1, 2)
    if not grid.is_free(p.transform_points(local)).all():
        raise InputFileError(
            path, f"the seat at ({p.x_m:.2f}, {p.y_m:.2f}) m stands on an obstacle or unknown cells", name
        )


def _check_standing_room(path: Path, grid: OccupancyGrid, pose: Pose2D, name: str, radius_m: float) -> None:
    xy = np.array([[pose.x_m, pose.y_m]])
    if not grid.inside(xy)[0]:
        raise InputFileError(path, f"({pose.x_m:.2f}, {pose.y_m:.2f}) is outside the map", name)
    if not grid.is_free(xy)[0] or grid.clearance_m(xy)[0] < radius_m:
        raise InputFileError(path, f"({pose.x_m:.2f}, {pose.y_m:.2f}) is inside or touching an obstacle", name)


def _map_path(f: _Fields, src: Path) -> Path:
    """The map file named by the scenario: beside it, else a shipped map of that name."""
    map_path = f.file("map", src.parent)
    given = Path(f.text("map"))
    if not _exists(map_path) and not given.is_absolute() and _exists(SHIPPED_DIR / given):
        map_path = SHIPPED_DIR / given  # a shipped map by name, e.g. in a copy of a shipped scenario
    if not _exists(map_path):
        raise f.fail("map", f"map file {shorten_path(map_path)} does not exist (nor is it a shipped map)")
    return map_path


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario YAML file (see ``docs/scenarios.md``)."""
    src = Path(path)
    try:
        doc = read_yaml(src, "scenario")
    except FileNotFoundError:
        names = ", ".join(p.stem for p in shipped_scenarios())
        raise InputFileError(src, f"scenario file does not exist (shipped scenarios by name: {names})") from None
    f = _Fields(src, doc, "")
    f.check_keys({"name", "description", "map", "seats", "robot", "target", "others", "duration_s"})
    name = f.text("name", src.stem)
    description = f.text("description", "")
    duration_s = f.number("duration_s", DURATION_S, 40.0)
    map_path = _map_path(f, src)
    grid = load_map(map_path)
    seats: list[Seat] = []
    for i, s in enumerate(f.items("seats", MAX_SEATS)):
        try:
            seat = _seat(src, s, f"seats[{i}]")
        except ValueError as exc:
            raise InputFileError(src, str(exc), f"seats[{i}]") from None
        if any(seat.seat_id == other.seat_id for other in seats):
            raise InputFileError(src, f"duplicate seat id {quote(seat.seat_id)}", f"seats[{i}].id")
        _check_seat_floor(src, grid, seat, f"seats[{i}].pose")
        seats.append(seat)
    robot = f.sub("robot")
    robot.check_keys({"start"})
    robot_start = robot.pose("start")
    target = _person(src, f.raw("target"), "target", "target")
    others = tuple(
        _person(src, p, f"others[{i}]", f"person{i + 1}") for i, p in enumerate(f.items("others", MAX_OTHERS))
    )
    ids = [target.person_id] + [p.person_id for p in others]
    if len(set(ids)) != len(ids):
        raise f.fail("others", f"person ids must be unique, got {quote(ids)}")
    seat_ids = {s.seat_id for s in seats}
    for pname, person in [("target", target)] + [(f"others[{i}]", p) for i, p in enumerate(others)]:
        for j, action in enumerate(person.script):
            if isinstance(action, Sit) and action.seat_id not in seat_ids:
                raise InputFileError(
                    src,
                    f"no seat named {quote(action.seat_id)} (known: {quote(sorted(seat_ids))})",
                    f"{pname}.script[{j}].sit.seat",
                )
            if isinstance(action, Walk):
                for k, wp in enumerate(action.waypoints_xy_m):
                    if not grid.inside(np.array([wp]))[0]:
                        raise InputFileError(
                            src, f"waypoint {wp} is outside the map", f"{pname}.script[{j}].walk.to[{k}]"
                        )
        if person.pedestrian is None:
            _check_standing_room(src, grid, person.start, f"{pname}.start", 0.1)
    _check_standing_room(src, grid, robot_start, "robot.start", 0.25)
    return Scenario(
        name=name,
        description=description,
        source=src.resolve(),
        map_path=map_path,
        grid=grid,
        seats=tuple(seats),
        robot_start=robot_start,
        target=target,
        others=others,
        duration_s=duration_s,
    )


def shipped_scenarios() -> list[Path]:
    """Paths of the shipped scenario files, sorted by name."""
    return sorted(SHIPPED_DIR.glob("scenario*.yaml"))


def resolve_scenario(name_or_path: str) -> Path:
    """A path for ``name_or_path``: an existing file, or a shipped scenario's name (``scenario1``)."""
    p = Path(name_or_path)
    if p.exists():
        return p
    shipped = SHIPPED_DIR / f"{name_or_path}.yaml"
    if shipped.exists():
        return shipped
    return p
