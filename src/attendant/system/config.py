"""One configuration for the whole attendant: every stage's own config, plus the wiring's.

Loaded from YAML with :func:`load_config` (keys are the field names below; nested
sections are the stages' config dataclasses), so a robot team changes a parameter
without touching code. Unknown keys are errors naming the file and the key, and so
is a value of the wrong type or out of range: every number must be finite and, by the
unit its name ends in, at most :data:`UNIT_LIMITS` in size (any count at most
:data:`MAX_COUNT`); each stage's config checks its own signs and relations.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from attendant.behaviour.follow import FollowConfig
from attendant.behaviour.waiting_position import WaitingConfig
from attendant.errors import InputFileError, quote, shorten
from attendant.navigation.controller import ControllerConfig
from attendant.navigation.localization import MclConfig
from attendant.navigation.planner import PlannerConfig
from attendant.navigation.pursuit import PursuitConfig
from attendant.perception.detector import PeopleDetectorConfig
from attendant.recognition.recognisers import DEFAULT_RECOGNISER, recogniser_choice
from attendant.recognition.state_machine import StateMachineConfig
from attendant.safety.making_room import MakeRoomConfig
from attendant.safety.separation import SeparationConfig
from attendant.safety.watchdog import WatchdogConfig
from attendant.safety.yielding import YieldConfig
from attendant.system.rising import RiseConfig
from attendant.system.unseen import UnseenConfig
from attendant.tracking.lock import LockConfig
from attendant.tracking.motion import MotionConfig
from attendant.tracking.tracker import TrackerConfig
from attendant.validation import Range, require_non_negative, require_positive
from attendant.yaml_input import read_yaml

MAX_SPEED_MPS = 1.5
"""Robot speed limit of the default configuration: above the fastest walker (1.4 m/s)."""


@dataclass(frozen=True)
class AttendantConfig:
    """The attendant's parameters.

    Attributes:
        adaptive: True runs the paper's adaptive attendance; False is its 'without'
            condition: the robot follows as in Walking and never recognises the state.
        decide_period_s: perception, tracking, recognition and behaviour run at most this
            often (s; 0.1 = 10 Hz); localisation, the safety checks and the controller run
            every frame.
        replan_period_s: the planner runs at most this often (s); the controller every frame.
        goal_change_m: a goal that moved farther than this replans at once (m).
        arrive_radius_m, arrive_speed_mps, arrive_release_m: a goal other than the follow goal
            (the waiting position) is reached within ``arrive_radius_m`` (m) at under
            ``arrive_speed_mps`` (m/s); the robot then stands still until it is more than
            ``arrive_release_m`` (m) from the goal or the goal moves by ``goal_change_m``.
        seat_margin_m: detections inside a registered seat's footprint grown by this margin
            are the seat's own legs, not people (m).
        target_radius_m: the target's disc for planning (m). The tracked position of a seated
            person is between their legs; with the planner's robot radius (0.3 m) and person
            margin (0.15 m) a zero radius keeps the robot 0.45 m from it, so that the waiting
            position 0.5 m away stays reachable.
        person_radius_m: other people's disc for planning (m).
        follow_lead_max_m: the most the follow goal is moved ahead along the target's motion
            for planning, so that the robot keeps pace instead of braking towards it (m).
        goal_search_radius_m, goal_search_step_m: a goal where the robot cannot stand (beside
            a person, too close to a wall) is moved to the nearest point that it can, searched
            on rings this far out and this far apart (m).
        person_points_radius_m: scan points this close to a tracked person are that person
            (a walker's legs reach 0.35 m and more from the tracked centre), checked as a moving
            disc and by the separation rule rather than as a static obstacle (m).
        safety_beams_per_scan: beams of each scan the controller's stop check looks at
            (360 of a UTM-30LX's 1081: a point every 0.75 deg, 2.6 cm apart at 2 m).
        safety_range_m: scan points farther than this from their scanner are left out of the
            safety checks (m): the stop check looks ``controller.check_horizon_s`` ahead at
            most at ``controller.max_speed_mps`` (1.0 m in 1 s) plus the footprint, and a
            speed limit towards a point only bites within the braking distance; it must be
            at least the former plus ``planner.robot_radius_m`` and 0.5 m for the scanner's
            offset from the centre and the points around the footprint's edge.
        velocity_mismatch_mps: plans start from the last command unless odometry's velocity
            (low-passed) differs from it by more than this (m/s).
        velocity_filter_s: time constant of that low-pass filter (s; 0: none).
        localize: run Monte Carlo localisation; False trusts odometry from the initial pose
            (for maps that do not match the world).
        tracker: the tracker, in the map frame, with the process noise raised to 1.5 m/s^2 so
            that a target who stops or turns back shows in its velocity within about 0.3 s
            (the separation rule reads that velocity).
        pursuit: while following, the follow goal is pursued directly (the person's velocity
            plus a correction) when it is near and the way to it is clear; the planner otherwise.
        unseated_hold_m, staging_radius_m: a target recognised as sitting who does not count as
            seated yet (:class:`~attendant.safety.separation.SeatedTimer`: still, the torso over
            the seat) is not approached nearer than ``unseated_hold_m``: the robot goes to the
            point that far from them on the line to the waiting position
            (:func:`~attendant.system.goals.staging_goal`) and stands once within
            ``staging_radius_m`` of it, until they are seated (m).
        unseen: when a walking target gone unmeasured stops the robot, and how it looks for them
            (:mod:`attendant.system.unseen`).
        watchdog, separation, yielding, rising, making_room, detector, lock, state_machine, follow, waiting, mcl, planner,
        controller: each stage's own configuration. The planner keeps 0.15 m between the
            robot's footprint and the map (tracking errors of up to 0.1 m were measured when the
            robot brakes while turning), and the waiting-position search inflates obstacles by
            the same clearance (0.3 m + 0.15 m), so that every candidate it picks is a goal the
            planner accepts. In the loop a cold plan gets 120 expansions (about 0.1 s when it
            fails; a failed replan keeps the last plan and retries 0.2 s later, while a longer
            search would stall the 40 Hz loop) and the arrival-time field is reused while the
            goal moves less than 0.3 m. The controller stops for scan points within 0.05 m of the footprint
            along the path ahead.
    """

    adaptive: bool = True
    decide_period_s: float = 0.1
    replan_period_s: float = 0.2
    goal_change_m: float = 0.2
    arrive_radius_m: float = 0.05
    arrive_speed_mps: float = 0.1
    arrive_release_m: float = 0.15
    seat_margin_m: float = 0.05
    target_radius_m: float = 0.0
    person_radius_m: float = 0.3
    velocity_mismatch_mps: float = 0.3
    velocity_filter_s: float = 0.1
    safety_beams_per_scan: int = 360
    safety_range_m: float = 2.5
    person_points_radius_m: float = 0.6
    follow_lead_max_m: float = 0.8
    unseated_hold_m: float = 1.1
    staging_radius_m: float = 0.15
    goal_search_radius_m: float = 1.0
    goal_search_step_m: float = 0.1
    localize: bool = True
    unseen: UnseenConfig = field(default_factory=UnseenConfig)
    watchdog: WatchdogConfig = field(default_factory=WatchdogConfig)
    separation: SeparationConfig = field(default_factory=SeparationConfig)
    yielding: YieldConfig = field(default_factory=YieldConfig)
    rising: RiseConfig = field(default_factory=RiseConfig)
    making_room: MakeRoomConfig = field(default_factory=MakeRoomConfig)
    detector: PeopleDetectorConfig = field(default_factory=PeopleDetectorConfig)
    tracker: TrackerConfig = field(
        default_factory=lambda: TrackerConfig(motion=MotionConfig(accel_std_mps2=1.5), fixed_frame_id="map")
    )
    lock: LockConfig = field(default_factory=LockConfig)
    state_machine: StateMachineConfig = field(
        default_factory=lambda: recogniser_choice(DEFAULT_RECOGNISER).state_machine(StateMachineConfig())
    )
    follow: FollowConfig = field(default_factory=FollowConfig)
    pursuit: PursuitConfig = field(default_factory=PursuitConfig)
    waiting: WaitingConfig = field(default_factory=lambda: WaitingConfig(robot_radius_m=0.45, person_radius_m=0.0))
    mcl: MclConfig = field(default_factory=MclConfig)
    planner: PlannerConfig = field(
        default_factory=lambda: PlannerConfig(
            max_speed_mps=MAX_SPEED_MPS, map_margin_m=0.15, max_expansions=120, field_reuse_m=0.3
        )
    )
    controller: ControllerConfig = field(
        default_factory=lambda: ControllerConfig(max_speed_mps=MAX_SPEED_MPS, stop_margin_m=0.05)
    )

    def __post_init__(self) -> None:
        require_positive(self, "goal_search_step_m")
        if self.safety_beams_per_scan < 1:
            raise ValueError(f"safety_beams_per_scan must be >= 1, got {self.safety_beams_per_scan}")
        require_non_negative(
            self,
            "decide_period_s",
            "replan_period_s",
            "goal_change_m",
            "arrive_radius_m",
            "arrive_speed_mps",
            "arrive_release_m",
            "seat_margin_m",
            "target_radius_m",
            "person_radius_m",
            "velocity_mismatch_mps",
            "velocity_filter_s",
            "follow_lead_max_m",
            "unseated_hold_m",
            "staging_radius_m",
            "goal_search_radius_m",
            "person_points_radius_m",
        )
        reach = self.controller.max_speed_mps * self.controller.check_horizon_s + self.planner.robot_radius_m + 0.5
        if not self.safety_range_m >= reach:
            raise ValueError(
                f"safety_range_m ({self.safety_range_m}) must be at least the stop check's reach plus 0.5 m ({reach:.2f})"
            )
        if self.arrive_release_m < self.arrive_radius_m:
            raise ValueError("arrive_release_m must be at least arrive_radius_m (hysteresis)")


UNIT_LIMITS: tuple[tuple[str, float, str], ...] = (
    ("_per_s", 100.0, "1/s"),
    ("_mps2", 50.0, "m/s^2"),
    ("_radps2", 100.0, "rad/s^2"),
    ("_mps", 10.0, "m/s"),
    ("_radps", 50.0, "rad/s"),
    ("_hz", 1000.0, "Hz"),
    ("_s", 3600.0, "s"),
    ("_m", 100.0, "m"),
    ("_rad", 2.0 * math.pi, "rad"),
    ("_deg", 360.0, "deg"),
    ("", 1000.0, ""),
)
"""The largest magnitude of a configuration number by the end of its name (first match; "": the rest)."""

MAX_COUNT = 100_000
"""The largest integer (a count: beams, particles, expansions ...) in a configuration file."""


def _number_range(name: str) -> Range:
    """The :class:`Range` of the float field ``name``, by its unit (:data:`UNIT_LIMITS`)."""
    limit, unit = next((limit, unit) for suffix, limit, unit in UNIT_LIMITS if name.endswith(suffix))
    return Range(-limit, limit, unit)


def _value(hint: Any, current: Any, value: Any, field_name: str, path: Path, name: str) -> Any:
    """``value`` from the file for the field ``field_name`` of type ``hint`` (default ``current``)."""
    if dataclasses.is_dataclass(current):
        return _build(current, value, path, name)
    try:
        if hint is bool:
            if not isinstance(value, bool):
                raise ValueError(f"expected true or false, got {quote(value)}")
            return value
        if hint is int:
            return int(Range(0, MAX_COUNT, integer=True).read(value))
        if hint is float:
            if isinstance(value, float) and value == math.inf and current == math.inf:
                return value  # a rule that is off by default (an infinite threshold) may be written off
            return _number_range(field_name).read(value)
        if hint is str:
            if not isinstance(value, str) or not value:
                raise ValueError(f"expected a non-empty string, got {quote(value)}")
            return value
        if isinstance(hint, type) and issubclass(hint, enum.Enum):
            choices = [e.value for e in hint]
            if value not in choices:
                raise ValueError(f"expected one of {', '.join(map(str, choices))}, got {quote(value)}")
            return hint(value)
    except ValueError as exc:
        raise InputFileError(path, str(exc), name) from None
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        variadic = args[-1] is Ellipsis
        if not isinstance(value, list) or (not variadic and len(value) != len(args)):
            size = "a list" if variadic else f"a list of {len(args)}"
            raise InputFileError(path, f"expected {size}, got {quote(value)}", name)
        item_hints = [args[0]] * len(value) if variadic else list(args)
        return tuple(
            _value(h, None, v, field_name, path, f"{name}[{i}]")
            for i, (h, v) in enumerate(zip(item_hints, value, strict=True))
        )
    raise InputFileError(path, "cannot be set from a configuration file", name)


def _build(defaults: Any, doc: Any, path: Path, prefix: str) -> Any:
    """``defaults`` (a config dataclass) with the fields that the mapping ``doc`` sets."""
    if not isinstance(doc, dict):
        raise InputFileError(path, f"expected a mapping, got {type(doc).__name__}", prefix or None)
    hints = typing.get_type_hints(type(defaults))
    fields = {f.name for f in dataclasses.fields(defaults)}
    values: dict[str, Any] = {}
    for key, value in doc.items():
        name = f"{prefix}.{key}" if prefix else key
        if key not in fields:
            raise InputFileError(path, f"unknown key (known: {', '.join(sorted(fields))})", name)
        values[key] = _value(hints[key], getattr(defaults, key), value, key, path, name)
    try:
        return dataclasses.replace(defaults, **values)
    except (TypeError, ValueError) as exc:
        raise InputFileError(path, shorten(str(exc), 200), prefix or None) from None


def load_config(path: str | Path) -> AttendantConfig:
    """An :class:`AttendantConfig` from a YAML file (missing keys keep their defaults)."""
    p = Path(path)
    try:
        doc = read_yaml(p, "configuration")
    except FileNotFoundError:
        raise InputFileError(p, "configuration file does not exist") from None
    config: AttendantConfig = _build(AttendantConfig(), doc if doc is not None else {}, p, "")
    return config
