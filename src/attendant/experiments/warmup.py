"""The compiled kernels warmed up before anything is timed, so that no reported figure includes compiling.

The simulator and the stack run their inner loops in numba kernels (``cache=True``). The first
run after installing compiles them (tens of seconds on a busy 2-core machine); every later run
loads them from numba's cache beside the sources (``__pycache__/*.nbi|*.nbc``, well under a
second), and even that load falls on the first call of each kernel in a process. :func:`warm_up`
makes those first calls before the timed trials: a short closed-loop episode with the whole
stack (simulator, perception, tracking, recognition, localisation, planning, control, safety)
and one plan that arrives at a goal. Trials forked after it inherit the compiled kernels.
"""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from attendant.experiments.trial import TrialConfig, run_trial
from attendant.navigation.errors import PlanningError
from attendant.navigation.planner import KinodynamicPlanner
from attendant.recognition import load_default_model
from attendant.recognition.online import WindowModel
from attendant.types import Pose2D, Twist2D
from attendant.world.scenario import load_scenario, resolve_scenario

WARM_UP_SCENARIO = "scenario2"
"""The shipped scenario whose start the warm-up episode runs (a walking target and a bystander)."""
WARM_UP_S = 3.0
"""Simulated time of the warm-up episode (s)."""


def kernels() -> dict[str, Any]:
    """Every numba kernel (dispatcher) of the loaded attendant modules, by ``module.function``."""
    from numba.core.registry import CPUDispatcher

    found: dict[str, Any] = {}
    for name, module in list(sys.modules.items()):
        if name == "attendant" or name.startswith("attendant."):
            for value in list(vars(module).values()):
                if isinstance(value, CPUDispatcher):
                    found[f"{value.py_func.__module__}.{value.py_func.__name__}"] = value
    return found


def compiled_signatures() -> dict[str, int]:
    """How many compiled versions each kernel of :func:`kernels` holds in this process (compiled or loaded)."""
    return {name: len(kernel.signatures) for name, kernel in kernels().items()}


@dataclass(frozen=True)
class WarmUp:
    """What a warm-up did: its wall time (s), and how many kernel versions it compiled or loaded from the cache."""

    wall_s: float
    compiled: int
    loaded: int

    def describe(self) -> str:
        """One line for the user: how long it took and what it was."""
        if self.compiled:
            what = f"compiled {self.compiled} kernel version(s), cached on disk for the next runs"
        elif self.loaded:
            what = f"loaded {self.loaded} compiled kernel version(s) from numba's cache"
        else:
            what = "kernels already compiled in this process"
        return f"warm-up done in {self.wall_s:.1f} s ({what}); timing starts now"


def _cache_counts() -> tuple[int, int]:
    """Kernel versions compiled (cache misses) and loaded from numba's cache (hits), over all kernels."""
    misses = hits = 0
    for kernel in kernels().values():
        stats = getattr(kernel, "stats", None)
        if stats is not None:
            misses += sum(stats.cache_misses.values())
            hits += sum(stats.cache_hits.values())
    return misses, hits


def _arrive(cfg: TrialConfig) -> None:
    """One plan to a goal just ahead of the robot's start, which ends in the braking arrival."""
    scenario = load_scenario(resolve_scenario(WARM_UP_SCENARIO))
    start = scenario.robot_start
    goal = start.compose(Pose2D(0.6, 0.0, 0.0))
    planner = KinodynamicPlanner(cfg.attendant.planner)
    with contextlib.suppress(PlanningError):  # the plan is not the point: its kernels are
        planner.plan(start, Twist2D(0.0, 0.0, 0.0), goal, scenario.grid, (), np.random.default_rng(0))


def warm_up(
    cfg: TrialConfig | None = None, note: Callable[[str], None] | None = None, model: WindowModel | None = None
) -> WarmUp:
    """Make the first call of every kernel a closed-loop trial uses; ``note`` hears what is happening.

    ``cfg``: the trials' configuration (the attendant's planner and state machine among it);
    ``model``: the recogniser's window model (default: the shipped HCRF), so that its kernel
    (the HCRF's, or the trees') is loaded too. Returns the wall time and what was compiled
    or loaded; nothing a trial reports includes this time.
    """
    cfg = cfg or TrialConfig()
    if note is not None:
        note(
            "warming up: the compiled kernels of the simulator and the stack (numba compiles them on the first "
            "run after installing, up to a minute; later runs load them from its cache in about a second) ..."
        )
    misses0, hits0 = _cache_counts()
    t0 = time.perf_counter()
    scenario = load_scenario(resolve_scenario(WARM_UP_SCENARIO))
    short = dataclasses.replace(scenario, duration_s=min(WARM_UP_S, scenario.duration_s))
    run_trial(short, 0, True, model if model is not None else load_default_model(), cfg)
    _arrive(cfg)
    wall = time.perf_counter() - t0
    misses, hits = _cache_counts()
    done = WarmUp(wall, max(misses - misses0, 0), max(hits - hits0, 0))
    if note is not None:
        note(done.describe())
    return done
