"""Where a closed-loop episode's time goes: wall time per stage, per simulated second.

The benchmark wraps the entry point of each stage of one :class:`Attendant` (and the
simulator's step) with a wall-clock timer for one episode of a scenario, so that the
real-time factor can be read as a sum: the simulator, localisation, perception, tracking,
recognition, planning, and the rest of the cycle (behaviour, controller, safety layer).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from attendant.experiments.trial import sim_config_for
from attendant.recognition.hcrf import HCRF
from attendant.sim.env import SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
from attendant.world.scenario import Scenario


@dataclass(frozen=True)
class EpisodeProfile:
    """Wall time of one closed-loop episode, split by stage.

    Attributes:
        sim_s: simulated time (s).
        wall_s: wall time of the whole loop, simulator included (s).
        stage_s: wall time (s) spent in each stage; ``"cycle"`` is the attendant's whole cycle,
            ``"other"`` the part of it in no listed stage.
        calls: how often each stage ran.
    """

    sim_s: float
    wall_s: float
    stage_s: dict[str, float]
    calls: dict[str, int]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: per-stage milliseconds per simulated second and per call, and the real-time factor."""
        per_sim_s = {k: 1e3 * v / self.sim_s for k, v in self.stage_s.items()}
        per_call = {k: 1e3 * v / self.calls[k] for k, v in self.stage_s.items() if self.calls.get(k)}
        return {
            "sim_s": self.sim_s,
            "wall_s": self.wall_s,
            "realtime_factor": self.sim_s / self.wall_s,
            "ms_per_sim_s": per_sim_s,
            "ms_per_call": per_call,
            "calls": dict(self.calls),
        }


def _timed(fn: Callable[..., Any], name: str, totals: dict[str, float], calls: dict[str, int]) -> Callable[..., Any]:
    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[name] = totals.get(name, 0.0) + time.perf_counter() - t0
            calls[name] = calls.get(name, 0) + 1

    return wrapper


def profile_episode(
    scenario: Scenario, seed: int, hcrf: HCRF | None, config: AttendantConfig | None = None
) -> EpisodeProfile:
    """Run ``scenario`` once (adaptive unless ``config`` says otherwise) and time every stage."""
    cfg = config or AttendantConfig()
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(seed)
    att = build_attendant(scenario.grid, scenario.seats, cfg, scenario.robot_start, seed=seed, hcrf=hcrf)
    totals: dict[str, float] = {}
    calls: dict[str, int] = {}
    stages: list[tuple[object, str, str]] = [
        (att.detector, "detect", "perception"),
        (att.tracker, "update", "tracking"),
        (att.planner, "plan", "planning"),
    ]
    if att.localizer is not None:
        stages.append((att.localizer, "update", "localisation"))
    if att.state_machine is not None:
        stages.append((att.state_machine, "update", "recognition"))
    for obj, method, name in stages:
        setattr(obj, method, _timed(getattr(obj, method), name, totals, calls))
    cycle = _timed(att.cycle, "cycle", totals, calls)
    step = _timed(env.step, "simulator", totals, calls)
    wall0 = time.perf_counter()
    for _ in range(round(scenario.duration_s / env.dt_s)):
        report = cycle(obs.scans, obs.odometry, obs.stamp_s)
        obs, _truth = step(report.cmd)
    wall = time.perf_counter() - wall0
    inner = sum(v for k, v in totals.items() if k not in ("cycle", "simulator"))
    totals["other"] = totals.get("cycle", 0.0) - inner
    calls["other"] = calls.get("cycle", 0)
    return EpisodeProfile(float(obs.stamp_s), wall, totals, calls)
