"""What each stage of the attendant must provide: one ``typing.Protocol`` per stage, one work method each.

The :class:`~attendant.system.pipeline.Attendant` sees its stages only through these; the
defaults are wired in :mod:`attendant.system.build` (adapted where needed in
:mod:`attendant.system.stages`). Frames: *base* is the robot's, *map* the map's; positions
in metres, velocities in m/s and rad/s, times in seconds.

The stages, their work methods and their defaults:

- :class:`Detector` ``detect``: leg classifier and leg pairing
  (:class:`~attendant.perception.detector.PeopleDetector`).
- :class:`Tracker` ``track``: one UKF per person, and the target lock
  (:class:`~attendant.system.stages.LockedTracker`).
- :class:`Recogniser` ``recognise``: the state machine over a window model
  (:class:`~attendant.system.stages.StateMachineRecogniser`). The model is any
  :class:`~attendant.recognition.online.WindowModel` (``classes_``, ``predict_proba``): the
  shipped HCRF by default, or one named in :data:`~attendant.recognition.recognisers.RECOGNISERS`.
  That protocol lives in :mod:`attendant.recognition`, below this package, because the state
  machine that calls it does.
- :class:`RiseWatcher` ``watch``: a seated target's torso moving forward
  (:class:`~attendant.system.rising.RiseWatch`).
- :class:`Behaviour` ``decide``: the action table
  (:class:`~attendant.behaviour.actions.ActionSelector`).
- :class:`Localiser` ``localise``: Monte Carlo localisation
  (:class:`~attendant.system.stages.MclLocaliser`).
- :class:`Planner` ``plan``: a kinodynamic tree guided by an arrival-time field
  (:class:`~attendant.navigation.planner.KinodynamicPlanner`).
- :class:`Controller` ``command``: trajectory tracking with a stop check
  (:class:`~attendant.navigation.controller.TrajectoryController`).
- :class:`SafetyFilter` ``filter``: speed and separation monitoring and yielding
  (:class:`~attendant.safety.layer.SafetyLayer`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from attendant.behaviour.actions import AttendMemory, Decision, Scene
from attendant.navigation.collision import PredictedPerson
from attendant.navigation.controller import ControlOutput
from attendant.navigation.trajectory import Trajectory
from attendant.safety.layer import Guarded, SafetyScene
from attendant.types import Detection, FloatArray, HumanState, LaserScan, LockState, Odometry, Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True, eq=False)
class Tracked:
    """What the tracker knows after one update (map frame).

    Attributes:
        tracks: the confirmed tracks, coasting ones flagged.
        target: the target's track, or its extrapolation while it is unseen; None when unknown.
        lock: how sure the tracker is of the target.
        target_id: the target's track id (None before acquisition).
    """

    tracks: tuple[Track, ...] = ()
    target: Track | None = None
    lock: LockState = LockState.NONE
    target_id: int | None = None


class Detector(Protocol):
    """People in one frame of the scanners.

    The default segments each shin-height scan into clusters and scores each as a leg with
    a classifier over the cluster's geometric features (the paper's RBF support vector
    machine, ``f(x) = sum_i a_i exp(-gamma |x - s_i|^2) + b`` mapped to a probability, or
    boosted trees), maps the legs into the base frame through each scan's mount, merges the
    duplicates two scanners see, and pairs legs closer than ``pair_distance_m`` into a
    person at their midpoint with the mean score (an unpaired leg is a weaker candidate);
    a torso contour seen at waist height gives the body yaw (modulo pi).
    """

    def detect(self, scans: Sequence[LaserScan]) -> list[Detection]:
        """The people seen by ``scans`` (one frame: each scan with its mount and height), base frame."""
        ...


class Tracker(Protocol):
    """People followed from frame to frame, and which of them is the target.

    The default runs one unscented Kalman filter per person over ``[x, y, vx, vy, yaw]``:
    constant velocity, ``p' = p + v dt``, driven by white acceleration noise, with the yaw
    relaxing towards the walking direction; legs and people are associated to tracks by
    Mahalanobis-gated assignment, tracks are born from unexplained detections, confirmed
    after ``confirm_hits`` hits and deleted after coasting ``max_coast_s``. The target lock
    then keeps one track as the target: the nearest confirmed person in front of the robot
    at first, then that track, or its extrapolation through an occlusion, until it is lost.
    """

    def track(self, detections: Sequence[Detection], stamp_s: float, pose: Pose2D) -> Tracked:
        """Update with one frame's ``detections`` (base frame) at ``stamp_s``, the robot at ``pose`` (map)."""
        ...


class Recogniser(Protocol):
    """The target's state: initial, walking, standing or sitting.

    The default (the paper's) takes three features of the target's track per frame (speed,
    distance to the nearest seat, orientation relative to it) and scores sliding windows
    of them with a hidden conditional random field,
    ``P(y | x) = sum_h exp Psi(y, h, x) / sum_{y', h} exp Psi(y', h, x)`` (or with any other
    :class:`~attendant.recognition.online.WindowModel`, such as boosted trees on the flattened
    window); its state machine
    moves to SITTING after ``sit_windows`` windows in a row with ``P(sit) >= sit_threshold``
    near a seat, and between walking and standing on the windows' speeds.
    """

    def recognise(self, stamp_s: float, target: Track | None, lock: LockState) -> HumanState:
        """The state after one update with the target's track (map frame) and the lock's state."""
        ...


class RiseWatcher(Protocol):
    """A seated target rising, seen before their legs move.

    The default keeps the centroid ``c`` of the waist-height scan points around the seated
    torso; a shift ``(c - c_0) . f >= shift_m`` forward of its baseline ``c_0`` (``f``: the
    seat's facing) moves the state machine from SITTING to STANDING at once.
    """

    def watch(
        self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None, seated: bool
    ) -> HumanState | None:
        """The new state when the target is seen rising in this frame, else None.

        ``seated``: whether the target counts as seated (the safety layer's verdict).
        """
        ...

    def torso_seated(self, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None) -> bool | None:
        """Whether a target recognised as sitting has their torso over the seat (None: no verdict).

        The default: the waist points' centroid ``c`` around the seat is at least ``seated_behind_m``
        behind the tracked legs ``l``, ``(l - c) . f >= seated_behind_m``.
        """
        ...


class Behaviour(Protocol):
    """What the robot does for the target's state: wait, follow, keep its distance, go to a waiting position.

    The default looks the state up in the action table; following aims at the point
    ``distance_m`` behind the target along their direction of motion, and the waiting
    position beside a seated person is the best cell of the paper's score maps (Eq. 1-4:
    collision safety, comfortable attendance, social distance).
    """

    def decide(self, scene: Scene, memory: AttendMemory) -> Decision:
        """The action and its goal (map frame) for ``scene``, with the memory to carry on."""
        ...


class Localiser(Protocol):
    """The robot's pose in the map.

    The default is Monte Carlo localisation: particles moved by odometry,
    ``x_t ~ p(x_t | x_{t-1}, u_t)``, weighted by the likelihood field of every scan beam,
    ``w ∝ prod_b p(z_b | x_t)``, resampled when the effective sample size drops; the
    estimate is the particles' weighted mean.
    """

    def localise(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D:
        """The pose (map frame) for one odometry reading and the scans taken with it.

        Raises:
            NavigationError: localisation failed (:mod:`attendant.navigation.errors`); the
                robot stops for the frame.
        """
        ...


class Planner(Protocol):
    """A trajectory to rest at a goal, clear of the map and of the people's predicted motion.

    The default grows a tree of feasible motions (speed and acceleration limited) from the
    robot's state, expanding the node with the least ``t + w T(p)`` (time so far plus the
    arrival-time field's time to go), and checks each step against the inflated map and
    the people at constant velocity in ``(x, y, t)``. ``reset`` forgets any warm start.
    """

    def plan(
        self,
        start: Pose2D,
        start_velocity: Twist2D,
        goal: Pose2D,
        grid: OccupancyGrid,
        people_predicted: Sequence[PredictedPerson],
        rng: np.random.Generator,
    ) -> Trajectory:
        """From ``start`` (moving at ``start_velocity``, base frame) to rest at ``goal``, in ``grid``.

        Times in the result start at 0 (now). Raises
        :class:`~attendant.navigation.errors.PlanningError` when there is no way.
        """
        ...

    def reset(self) -> None:
        """Forget the last plan (the next one starts afresh)."""
        ...


class Controller(Protocol):
    """The command that follows a trajectory, or zero when its next moments are blocked.

    The default commands ``v = sat( v_ref(t) + k_p (p_ref(t) - p) )`` (map frame) with
    ``|v - v_measured| <= a_max dt``, turning to the heading by ``wz = sat(k_yaw wrap(h - yaw))``,
    and zero at once when the positions of the next ``check_horizon_s`` come within the
    footprint of a scan point or of a person's predicted disc.
    """

    def command(
        self,
        trajectory: Trajectory | None,
        t_now_s: float,
        pose: Pose2D,
        velocity: Twist2D,
        dt_s: float,
        obstacles_xy_m: FloatArray,
        people: Sequence[PredictedPerson],
        heading_rad: float | None = None,
    ) -> ControlOutput:
        """The command (base frame) at ``t_now_s`` on the trajectory's clock.

        ``velocity``: the reference velocity (base frame); ``dt_s``: the control period;
        ``obstacles_xy_m``: scan points ``(M, 2)`` (map frame); ``heading_rad``: the yaw to
        turn to (map frame), None to face the direction of travel.
        """
        ...


class SafetyFilter(Protocol):
    """The last word on every command: it can always stop short of people and obstacles.

    The default limits the speed towards each person at distance ``d`` to
    ``sqrt(2 a_robot max(0, d - d_min + s_h^2 / (2 a_human)))`` and towards each scan point
    and blocked cell likewise, backs off from people closer than ``d_min``, and steps out of
    the way of a person walking at the robot (:mod:`attendant.safety.layer`).
    """

    def filter(self, cmd: Twist2D, reason: str, scene: SafetyScene) -> Guarded:
        """``cmd`` (base frame; given for ``reason``, "" for none) made safe for ``scene``."""
        ...
