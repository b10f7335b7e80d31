"""The per-stage timing of a closed-loop episode puts each stage's time where it was spent.

The pipeline reports its own stage times (:mod:`attendant.system.timing`);
:func:`attendant.experiments.profile.profile_episode` adds them up over an episode.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import pytest

import attendant.experiments.profile as profile
import attendant.system.timing as timing
from attendant.behaviour.actions import ActionSelector
from attendant.navigation.controller import TrajectoryController
from attendant.navigation.localization import MonteCarloLocalizer
from attendant.navigation.planner import KinodynamicPlanner
from attendant.perception.detector import PeopleDetector
from attendant.recognition import load_default_model
from attendant.recognition.state_machine import StateMachine
from attendant.safety.layer import SafetyLayer
from attendant.sim.env import SimEnv
from attendant.system.pipeline import Attendant
from attendant.system.rising import RiseWatch
from attendant.tracking.tracker import PeopleTracker
from attendant.world.scenario import load_scenario, resolve_scenario

COST_S = {
    "perception": 0.003,
    "tracking": 0.002,
    "planning": 0.011,
    "localisation": 0.0013,
    "recognition": 0.0007,
    "behaviour": 0.0009,
    "control": 0.0004,
    "safety": 0.0006,
    "rising": 0.00015,
    "simulator": 0.005,
    "other": 0.0001,  # the rest of a cycle, spent in Attendant.cycle itself
}
"""What each stage costs on the test's clock (s per call): distinct, so that a mix-up shows."""

STAGES: list[tuple[type, str, str]] = [
    (PeopleDetector, "detect", "perception"),
    (PeopleTracker, "update", "tracking"),
    (KinodynamicPlanner, "plan", "planning"),
    (MonteCarloLocalizer, "update", "localisation"),
    (StateMachine, "update", "recognition"),
    (ActionSelector, "decide", "behaviour"),
    (TrajectoryController, "command", "control"),
    (SafetyLayer, "filter", "safety"),
    (RiseWatch, "watch", "rising"),
    (SimEnv, "step", "simulator"),
    (Attendant, "cycle", "other"),
]

UNCOSTED = ("health", "scan_points")
"""Stages the pipeline times that cost nothing on the test's clock."""


def _costing(fn: Callable[..., Any], clock: list[float], cost_s: float) -> Callable[..., Any]:
    """``fn`` that first advances the test's clock by ``cost_s``."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        clock[0] += cost_s
        return fn(*args, **kwargs)

    return wrapper


def test_each_stage_time_is_what_that_stage_spent(monkeypatch: pytest.MonkeyPatch) -> None:
    # The pipeline and the profiler read a clock that only the stages advance, each by its own
    # cost per call: every total is then known exactly, and a stage timed twice, not at all,
    # or counted in "other" would change them.
    clock = [0.0]
    fake_time = SimpleNamespace(perf_counter=lambda: clock[0])
    monkeypatch.setattr(profile, "time", fake_time)
    monkeypatch.setattr(timing, "time", fake_time)
    for cls, method, name in STAGES:
        monkeypatch.setattr(cls, method, _costing(getattr(cls, method), clock, COST_S[name]))
    scenario = dataclasses.replace(load_scenario(resolve_scenario("scenario1")), duration_s=2.0)
    prof = profile.profile_episode(scenario, 0, load_default_model())
    assert prof.sim_s == pytest.approx(2.0, abs=0.03)
    assert prof.calls["cycle"] == prof.calls["simulator"] == 80  # 40 Hz
    assert 19 <= prof.calls["perception"] <= 21  # perception runs at 10 Hz
    assert prof.calls["behaviour"] == prof.calls["recognition"] == prof.calls["tracking"] == prof.calls["perception"]
    assert prof.calls["localisation"] == prof.calls["health"] == prof.calls["rising"] == 80
    assert prof.calls["safety"] >= 1 and prof.calls["control"] >= 1
    calls = {n: prof.calls.get(n, 0) for n in COST_S}  # a stage never called (the planner, maybe) is absent
    assert calls["other"] == 80
    for name, cost in COST_S.items():
        assert prof.stage_s.get(name, 0.0) == pytest.approx(calls[name] * cost), name
    for name in UNCOSTED:
        assert prof.stage_s[name] == 0.0
    staged = [n for n in COST_S if n not in ("simulator", "other")]
    inner = sum(calls[n] * COST_S[n] for n in staged)
    assert prof.stage_s["cycle"] == pytest.approx(inner + 80 * COST_S["other"])
    assert prof.wall_s == pytest.approx(prof.stage_s["cycle"] + 80 * COST_S["simulator"])
    out = prof.as_dict()
    assert out["realtime_factor"] == pytest.approx(prof.sim_s / prof.wall_s)
    assert out["ms_per_call"]["tracking"] == pytest.approx(1e3 * COST_S["tracking"])
    assert out["ms_per_sim_s"]["localisation"] == pytest.approx(1e3 * 80 * COST_S["localisation"] / prof.sim_s)
