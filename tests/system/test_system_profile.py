"""The per-stage timing of a closed-loop episode adds up."""

from __future__ import annotations

import dataclasses

import pytest

from attendant.recognition import load_default_model
from attendant.system.profile import profile_episode
from attendant.world.scenario import load_scenario, resolve_scenario


def test_stage_times_add_up_to_the_cycle() -> None:
    scenario = dataclasses.replace(load_scenario(resolve_scenario("scenario1")), duration_s=2.0)
    prof = profile_episode(scenario, 0, load_default_model())
    assert prof.sim_s == pytest.approx(2.0, abs=0.03)
    assert prof.calls["cycle"] == prof.calls["simulator"] == 80  # 40 Hz
    assert 19 <= prof.calls["perception"] <= 21  # perception runs at 10 Hz
    assert prof.calls["localisation"] == 80
    inner = sum(v for k, v in prof.stage_s.items() if k not in ("cycle", "simulator", "other"))
    assert inner + prof.stage_s["other"] == pytest.approx(prof.stage_s["cycle"])
    assert inner <= prof.stage_s["cycle"] and prof.stage_s["cycle"] + prof.stage_s["simulator"] <= prof.wall_s
    out = prof.as_dict()
    assert out["realtime_factor"] == pytest.approx(prof.sim_s / prof.wall_s)
    assert set(out["ms_per_sim_s"]) >= {"perception", "tracking", "localisation", "simulator", "cycle", "other"}
