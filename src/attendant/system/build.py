"""Wiring: the default attendant from a map, its seats and a configuration.

:func:`build_attendant` is what the simulator experiments use; :func:`build_stack` is the
factory the ROS 2 node and bag replay find by name (``attendant.system:build_stack``). The
stages are the defaults of :mod:`attendant.system.interfaces`: the leg detector, the UKF
tracker with the target lock, the state machine over the shipped HCRF (or any other window
model) with the rise watch (or, not adaptive, follow only), the action table, Monte Carlo
localisation (or dead reckoning from a known start), the kinodynamic planner, the trajectory
controller and the safety layer.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from attendant.behaviour.actions import ActionSelector, FollowPolicy, WaitPolicy, default_action_table
from attendant.behaviour.follow import Follower
from attendant.navigation.controller import TrajectoryController
from attendant.navigation.localization import MonteCarloLocalizer
from attendant.navigation.planner import KinodynamicPlanner
from attendant.perception.detector import PeopleDetector, load_default_detector
from attendant.recognition.online import WindowModel
from attendant.recognition.recognisers import DEFAULT_RECOGNISER, recogniser_choice
from attendant.recognition.state_machine import StateMachine
from attendant.safety.layer import SafetyLayer
from attendant.system.config import AttendantConfig, load_config
from attendant.system.interfaces import Localiser, Recogniser
from attendant.system.pipeline import Attendant
from attendant.system.rising import RiseWatch
from attendant.system.seats import navigation_grid
from attendant.system.stages import (
    DeadReckoning,
    FollowOnlyRecogniser,
    LockedTracker,
    MclLocaliser,
    StateMachineRecogniser,
)
from attendant.tracking.lock import TargetLock
from attendant.tracking.static_map import MapBirthFilter
from attendant.tracking.tracker import PeopleTracker
from attendant.types import HumanState, Pose2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid


def follow_only_table(config: AttendantConfig) -> ActionSelector:
    """The paper's 'without' condition: follow in every state once the target is seen."""
    follow = FollowPolicy(Follower(config.follow))
    return ActionSelector(
        {
            HumanState.INITIAL: WaitPolicy(),
            HumanState.WALKING: follow,
            HumanState.STANDING: follow,
            HumanState.SITTING: follow,
        }
    )


def build_attendant(
    grid: OccupancyGrid,
    seats: Sequence[Seat],
    config: AttendantConfig | None = None,
    initial_pose: Pose2D | None = None,
    seed: int = 0,
    model: WindowModel | None = None,
    *,
    hcrf: WindowModel | None = None,
) -> Attendant:
    """The default attendant.

    Args:
        grid: the map; seats: the registered seats.
        config: parameters (defaults when None).
        initial_pose: the robot's start in the map (MCL starts around it; None: global
            localisation, which needs the robot to move before it converges).
        seed: seed of the localiser's and planner's randomness.
        model: the window model the state machine scores (any
            :class:`~attendant.recognition.online.WindowModel`: the default recogniser's when None
            (:data:`~attendant.recognition.recognisers.DEFAULT_RECOGNISER`); unused
            when not adaptive). Its thresholds are ``config.state_machine``'s
            (:meth:`~attendant.recognition.recognisers.RecogniserChoice.state_machine` gives a named
            model's).
        hcrf: the same as ``model``, under its earlier name.

    Raises:
        ValueError: ``config.localize`` is off and ``initial_pose`` is None (dead reckoning
            needs a start); both ``model`` and ``hcrf`` are given; the model does not fit the
            state machine (it lacks the ``sit`` class, names unknown features or another window length).
    """
    if model is not None and hcrf is not None:
        raise ValueError("give the window model as model or as hcrf, not both")
    window_model = model if model is not None else hcrf
    cfg = config if config is not None else AttendantConfig()
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2)]
    localiser: Localiser
    if cfg.localize:
        mcl = MonteCarloLocalizer(grid, cfg.mcl, rngs[0])
        if initial_pose is not None:
            mcl.initialize(initial_pose)
        else:
            mcl.initialize_global()
        localiser = MclLocaliser(mcl)
    elif initial_pose is None:
        raise ValueError("without a localiser the initial pose must be given")
    else:
        localiser = DeadReckoning(initial_pose)
    recogniser: Recogniser
    rise: RiseWatch | None = None
    if cfg.adaptive:
        chosen = window_model if window_model is not None else recogniser_choice(DEFAULT_RECOGNISER).load()
        state_machine = StateMachine(chosen, cfg.state_machine)
        recogniser = StateMachineRecogniser(state_machine, seats)
        rise = RiseWatch(state_machine, seats, cfg.rising)
        selector = ActionSelector(default_action_table(cfg.follow, cfg.waiting))
    else:
        recogniser = FollowOnlyRecogniser()
        selector = follow_only_table(cfg)
    nav_grid = navigation_grid(grid, seats)
    safety = SafetyLayer(
        nav_grid,
        seats,
        cfg.separation,
        cfg.yielding,
        cfg.planner.robot_radius_m,
        cfg.rising.make_room_s,
        cfg.making_room,
    )
    return Attendant(
        grid,
        nav_grid,
        seats,
        cfg,
        detector=PeopleDetector(load_default_detector(cfg.detector.legs), cfg.detector),
        tracker=LockedTracker(PeopleTracker(cfg.tracker, MapBirthFilter(grid)), TargetLock(cfg.lock)),
        recogniser=recogniser,
        behaviour=selector,
        localiser=localiser,
        planner=KinodynamicPlanner(cfg.planner),
        controller=TrajectoryController(cfg.controller),
        safety=safety,
        rng=rngs[1],
        rise=rise,
        initial_pose=initial_pose,
    )


def build_stack(grid: OccupancyGrid, seats: Sequence[Seat], config_path: Path | None) -> Attendant:
    """The ROS 2 node's factory: the default attendant, configured from ``config_path`` (YAML).

    The robot's start is not known to a node: localisation starts global and converges as
    the robot moves (give ``initial_pose`` through :func:`build_attendant` when known).
    """
    cfg = load_config(config_path) if config_path is not None else AttendantConfig()
    return build_attendant(grid, seats, cfg, initial_pose=None)
