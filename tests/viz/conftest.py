"""Trials made up for the figure tests: a known scenario, known paths and known contacts, no simulation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from attendant.experiments.attending_metrics import TrialLog
from attendant.experiments.trial import TrialResult
from attendant.types import HumanState
from attendant.world.scenario import Scenario, load_scenario, resolve_scenario

DT_S = 0.1
STEPS = 201
"""20 s at 10 Hz: the target walks for 10 s to the bench, sits from 12 s."""

SEATED_FROM = 120
WAITING_XY = (10.8, 1.75)
BYSTANDER_XY = (9.1, 1.43)


@pytest.fixture(scope="session")
def scenario4() -> Scenario:
    """The shipped scenario 4: a 16 m x 5 m corridor, ``bench1`` at (10.5, 0.95) facing +y, a bystander."""
    return load_scenario(resolve_scenario("scenario4"))


def paths() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stamps, the target's and the robot's positions ``(T, 2)``: walk to the bench, then wait beside it."""
    t = np.arange(STEPS) * DT_S
    walk = np.clip(t / 10.0, 0.0, 1.0)[:, None]
    target = np.array([2.0, 2.5]) + walk * (np.array([10.4, 1.4]) - np.array([2.0, 2.5]))
    robot = target - np.array([1.0, 0.0])
    settle = np.clip((t - 10.0) / 4.0, 0.0, 1.0)[:, None]
    robot = robot + settle * (np.array(WAITING_XY) - robot[-1])
    return t, target, robot


def contact(t_s: float, xy: np.ndarray, fault: str, **extra: Any) -> dict[str, Any]:
    """A contact entry as :func:`attendant.experiments.trial.contact_event` writes one."""
    return {
        "t_s": t_s,
        "x_m": float(xy[0]),
        "y_m": float(xy[1]),
        "with": "target",
        "person_speed_mps": 0.8,
        "person_state": "walking",
        "robot_towards_mps": 0.4 if fault == "robot" else -0.1,
        "fault": fault,
        "robot_speed_mps": 0.5,
        **extra,
    }


@pytest.fixture
def make_trial() -> Callable[..., TrialResult]:
    """``make_trial(adaptive=True, contacts=(), waiting=True)``: a trial of scenario 4 along :func:`paths`."""

    def build(adaptive: bool = True, contacts: tuple[dict[str, Any], ...] = (), waiting: bool = True) -> TrialResult:
        t, target, robot = paths()
        states = tuple(HumanState.SITTING if i >= SEATED_FROM else HumanState.WALKING for i in range(STEPS))
        log = TrialLog(
            stamps_s=t,
            robot_xy_m=robot,
            target_xy_m=target,
            target_yaw_rad=np.zeros(STEPS),
            target_state=states,
            others_xy_m=np.tile(np.array(BYSTANDER_XY), (STEPS, 1, 1)),
            clearance_m=np.ones(STEPS),
            collided=np.zeros(STEPS, dtype=bool),
            target_body_xy_m=target + np.array([0.0, -0.1]),
        )
        return TrialResult(
            scenario="scenario4",
            subject=0,
            adaptive=adaptive,
            outcome="collision" if contacts else "settled",
            measures={},
            log=log,
            robot_estimate_xy_m=robot,
            states=states,
            waiting_xy_m=WAITING_XY if waiting else None,
            waiting=None,
            waiting_scene=None,
            sat_at_s=12.0,
            arrived_at_s=10.0,
            recognised_at_s=9.5 if adaptive else None,
            settle_after_switch_s=4.0,
            follow_distance_m=1.0,
            follow_distance_steady_m=1.0,
            cycle_ms=np.ones(STEPS),
            sim_s=20.0,
            wall_s=2.0,
            sittings=({"seat_id": "bench1", "sat_at_s": 12.0},),
            contacts=contacts,
        )

    return build
