"""Scenario files: the map, the seats, the robot's start, the target's script, other people.

The format is documented in ``docs/scenarios.md``. Loading validates everything and
raises :class:`~attendant.errors.InputFileError` naming the file and the dotted field
(``target.script[2].sit.seat``) for the first problem found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from attendant.errors import InputFileError, one_line
from attendant.types import Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OccupancyGrid, load_map

SHIPPED_DIR = Path(__file__).resolve().parent / "data"
"""Folder of the shipped maps and scenarios."""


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
    seeded generator (speed in 0.8-1.4 m/s).
    """

    person_id: str
    start: Pose2D
    script: tuple[Action, ...] = ()
    speed_mps: float | None = None
    body_scale: float | None = None
    pedestrian: PedestrianTrack | None = None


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

    def number(self, key: str, default: float | None = None, positive: bool = False) -> float:
        if key not in self.doc:
            if default is None:
                raise self.fail(key, "missing required field")
            return default
        value = self.doc[key]
        if isinstance(value, str) and value.strip().lower() in ("inf", ".inf", "forever"):
            return math.inf
        if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(float(value)):
            raise self.fail(key, f"expected a number, got {value!r}")
        if positive and not float(value) > 0:
            raise self.fail(key, f"must be positive, got {value!r}")
        return float(value)

    def text(self, key: str, default: str | None = None) -> str:
        if key not in self.doc:
            if default is None:
                raise self.fail(key, "missing required field")
            return default
        value = self.doc[key]
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"expected a non-empty string, got {value!r}")
        return value

    def sub(self, key: str) -> _Fields:
        return _Fields(self.path, self.raw(key), self.name(key))

    def items(self, key: str) -> list[Any]:
        if key not in self.doc:
            return []
        value = self.doc[key]
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list, got {type(value).__name__}")
        return value

    def pose(self, key: str) -> Pose2D:
        p = self.sub(key)
        pose = Pose2D(p.number("x_m"), p.number("y_m"), math.radians(p.number("yaw_deg", 0.0)))
        if not (math.isfinite(pose.x_m) and math.isfinite(pose.y_m)):
            raise self.fail(key, "position must be finite")
        return pose

    def check_keys(self, allowed: set[str]) -> None:
        unknown = sorted(set(self.doc) - allowed)
        if unknown:
            raise self.fail(unknown[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")


def _point(path: Path, value: Any, name: str) -> tuple[float, float]:
    ok = (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    )
    if not ok:
        raise InputFileError(path, f"expected [x_m, y_m], got {value!r}", name)
    return (float(value[0]), float(value[1]))


def _action(path: Path, doc: Any, name: str) -> Action:
    if not isinstance(doc, dict) or len(doc) != 1:
        raise InputFileError(path, "each script step is a mapping with one key: walk, sit, stand_up or stand", name)
    ((kind, body),) = doc.items()
    body = {} if body is None else body
    f = _Fields(path, body, f"{name}.{kind}")
    if kind == "walk":
        f.check_keys({"to", "speed_mps"})
        pts = f.items("to")
        if not pts:
            raise f.fail("to", "needs at least one waypoint")
        waypoints = tuple(_point(path, p, f"{f.name('to')}[{i}]") for i, p in enumerate(pts))
        speed = f.number("speed_mps", positive=True) if f.has("speed_mps") else None
        return Walk(waypoints, speed)
    if kind == "sit":
        f.check_keys({"seat", "offset_across_m", "duration_s"})
        return Sit(f.text("seat"), f.number("offset_across_m", 0.0), f.number("duration_s", math.inf, positive=True))
    if kind == "stand_up":
        f.check_keys(set())
        return StandUp()
    if kind == "stand":
        f.check_keys({"duration_s"})
        return Stand(f.number("duration_s", math.inf, positive=True))
    raise InputFileError(path, f"unknown action {kind!r} (walk, sit, stand_up, stand)", name)


def _person(path: Path, doc: Any, name: str, default_id: str) -> PersonSpec:
    f = _Fields(path, doc, name)
    f.check_keys({"id", "start", "script", "speed_mps", "body_scale", "pedestrian"})
    script = tuple(_action(path, a, f"{name}.script[{i}]") for i, a in enumerate(f.items("script")))
    pedestrian = None
    if f.has("pedestrian"):
        p = f.sub("pedestrian")
        p.check_keys({"file", "id", "transform", "start_s"})
        file = Path(p.text("file"))
        if not file.is_absolute():
            file = (path.parent / file).resolve()
        transform = p.pose("transform") if p.has("transform") else Pose2D(0.0, 0.0, 0.0)
        pid = p.number("id")
        if pid != int(pid):
            raise p.fail("id", f"expected an integer, got {pid}")
        pedestrian = PedestrianTrack(file, int(pid), transform, p.number("start_s", 0.0))
    if pedestrian is None and not f.has("start"):
        raise f.fail("start", "missing required field")
    start = f.pose("start") if f.has("start") else Pose2D(0.0, 0.0, 0.0)
    speed = f.number("speed_mps", positive=True) if f.has("speed_mps") else None
    scale = f.number("body_scale", positive=True) if f.has("body_scale") else None
    return PersonSpec(f.text("id", default_id), start, script, speed, scale, pedestrian)


def _seat(path: Path, doc: Any, name: str) -> Seat:
    f = _Fields(path, doc, name)
    f.check_keys({"id", "kind", "pose", "width_m", "depth_m", "seat_height_m", "backrest_height_m"})
    kind_text = f.text("kind")
    try:
        kind = SeatKind(kind_text)
    except ValueError:
        raise f.fail("kind", f"expected 'chair' or 'bench', got {kind_text!r}") from None
    default_width = 0.45 if kind is SeatKind.CHAIR else 1.5
    return Seat(
        seat_id=f.text("id"),
        kind=kind,
        pose=f.pose("pose"),
        width_m=f.number("width_m", default_width, positive=True),
        depth_m=f.number("depth_m", 0.45, positive=True),
        seat_height_m=f.number("seat_height_m", 0.45, positive=True),
        backrest_height_m=f.number("backrest_height_m", 0.85 if kind is SeatKind.CHAIR else 0.0),
    )


def _check_standing_room(path: Path, grid: OccupancyGrid, pose: Pose2D, name: str, radius_m: float) -> None:
    xy = np.array([[pose.x_m, pose.y_m]])
    if not grid.inside(xy)[0]:
        raise InputFileError(path, f"({pose.x_m:.2f}, {pose.y_m:.2f}) is outside the map", name)
    if not grid.is_free(xy)[0] or grid.clearance_m(xy)[0] < radius_m:
        raise InputFileError(path, f"({pose.x_m:.2f}, {pose.y_m:.2f}) is inside or touching an obstacle", name)


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario YAML file (see ``docs/scenarios.md``)."""
    src = Path(path)
    try:
        doc = yaml.safe_load(src.read_text())
    except FileNotFoundError:
        names = ", ".join(p.stem for p in shipped_scenarios())
        raise InputFileError(src, f"scenario file does not exist (shipped scenarios by name: {names})") from None
    except (OSError, yaml.YAMLError) as exc:
        raise InputFileError(src, f"cannot read scenario YAML: {one_line(exc)}") from None
    f = _Fields(src, doc, "")
    f.check_keys({"name", "description", "map", "seats", "robot", "target", "others", "duration_s"})
    given = Path(f.text("map"))
    map_path = given if given.is_absolute() else (src.parent / given).resolve()
    if not map_path.exists() and not given.is_absolute() and (SHIPPED_DIR / given).exists():
        map_path = SHIPPED_DIR / given  # a shipped map by name, e.g. in a copy of a shipped scenario
    if not map_path.exists():
        raise f.fail("map", f"map file {map_path} does not exist (nor is {given} a shipped map)")
    grid = load_map(map_path)
    seats: list[Seat] = []
    for i, s in enumerate(f.items("seats")):
        try:
            seat = _seat(src, s, f"seats[{i}]")
        except ValueError as exc:
            raise InputFileError(src, str(exc), f"seats[{i}]") from None
        if any(seat.seat_id == other.seat_id for other in seats):
            raise InputFileError(src, f"duplicate seat id {seat.seat_id!r}", f"seats[{i}].id")
        hx, hy = seat.depth_m / 2.0, seat.width_m / 2.0
        corners = seat.pose.transform_points(np.array([[hx, hy], [hx, -hy], [-hx, hy], [-hx, -hy]]))
        if not grid.inside(corners).all():
            p = seat.pose
            raise InputFileError(
                src, f"the seat at ({p.x_m:.2f}, {p.y_m:.2f}) m reaches outside the map", f"seats[{i}].pose"
            )
        seats.append(seat)
    robot = f.sub("robot")
    robot.check_keys({"start"})
    robot_start = robot.pose("start")
    target = _person(src, f.raw("target"), "target", "target")
    others = tuple(_person(src, p, f"others[{i}]", f"person{i + 1}") for i, p in enumerate(f.items("others")))
    ids = [target.person_id] + [p.person_id for p in others]
    if len(set(ids)) != len(ids):
        raise f.fail("others", f"person ids must be unique, got {ids}")
    seat_ids = {s.seat_id for s in seats}
    for pname, person in [("target", target)] + [(f"others[{i}]", p) for i, p in enumerate(others)]:
        for j, action in enumerate(person.script):
            if isinstance(action, Sit) and action.seat_id not in seat_ids:
                raise InputFileError(
                    src,
                    f"no seat named {action.seat_id!r} (known: {sorted(seat_ids)})",
                    f"{pname}.script[{j}].sit.seat",
                )
            if isinstance(action, Walk):
                for k, wp in enumerate(action.waypoints_xy_m):
                    if not grid.inside(np.array([wp]))[0]:
                        raise InputFileError(
                            src, f"waypoint {wp} is outside the map", f"{pname}.script[{j}].walk.to[{k}]"
                        )
            if person.pedestrian is not None and not person.pedestrian.file.exists():
                raise InputFileError(src, f"{person.pedestrian.file} does not exist", f"{pname}.pedestrian.file")
        if person.pedestrian is None:
            _check_standing_room(src, grid, person.start, f"{pname}.start", 0.1)
    _check_standing_room(src, grid, robot_start, "robot.start", 0.25)
    return Scenario(
        name=f.text("name", src.stem),
        description=f.text("description", ""),
        source=src.resolve(),
        map_path=map_path,
        grid=grid,
        seats=tuple(seats),
        robot_start=robot_start,
        target=target,
        others=others,
        duration_s=f.number("duration_s", 40.0, positive=True),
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
