"""Where a closed-loop episode's time goes: wall time per stage, per simulated second.

One episode of a scenario runs with the default attendant; every cycle's report carries the
wall time of each stage that ran in it (:mod:`attendant.system.pipeline` measures them), and
the loop here times the attendant's whole cycle and the simulator's step, so that the
real-time factor can be read as a sum: the simulator, the attendant's stages (localisation,
perception, tracking, recognition, planning, control, the safety layer, ...) and the rest of
the cycle.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from attendant.experiments.trial import sim_config_for
from attendant.recognition.online import WindowModel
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
            ``"simulator"`` the simulator's step, ``"other"`` the part of the cycle in no stage.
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


def profile_episode(
    scenario: Scenario, seed: int, model: WindowModel | None, config: AttendantConfig | None = None
) -> EpisodeProfile:
    """Run ``scenario`` once (adaptive unless ``config`` says otherwise) and time every stage.

    ``model``: the recogniser's window model (the shipped HCRF when None), with the thresholds of
    ``config.state_machine``.
    """
    cfg = config or AttendantConfig()
    env = SimEnv(scenario, sim_config_for(cfg))
    obs = env.reset(seed)
    att = build_attendant(scenario.grid, scenario.seats, cfg, scenario.robot_start, seed=seed, model=model)
    totals: dict[str, float] = {}
    calls: dict[str, int] = {}

    def add(name: str, seconds: float, count: int = 1) -> None:
        totals[name] = totals.get(name, 0.0) + seconds
        calls[name] = calls.get(name, 0) + count

    wall0 = time.perf_counter()
    for _ in range(round(scenario.duration_s / env.dt_s)):
        t0 = time.perf_counter()
        report = att.cycle(obs.scans, obs.odometry, obs.stamp_s)
        t1 = time.perf_counter()
        obs, _truth = env.step(report.cmd)
        add("cycle", t1 - t0)
        add("simulator", time.perf_counter() - t1)
        for name, seconds in report.stage_s.items():
            add(name, seconds, report.stage_calls.get(name, 0))
    wall = time.perf_counter() - wall0
    inner = sum(v for k, v in totals.items() if k not in ("cycle", "simulator"))
    totals["other"] = totals.get("cycle", 0.0) - inner
    calls["other"] = calls.get("cycle", 0)
    return EpisodeProfile(float(obs.stamp_s), wall, totals, calls)
