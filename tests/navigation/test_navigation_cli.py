"""Navigation commands: JSON output of the planning benchmark, user errors without tracebacks."""

from __future__ import annotations

import json

import pytest

from attendant.cli import main


def test_bench_planning_prints_the_figures(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "planning", "--problems-per-map", "1", "--replans", "1", "--no-ompl", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["problems"] == 3
    ours = out["ours"]
    for key in ("success_rate", "plan_ms_median", "plan_ms_p95", "length_ratio_median", "min_clearance_m"):
        assert key in ours
    assert 0.0 < ours["success_rate"] <= 1.0  # the closed loop's budget: a cold plan on the cluttered map may fail
    assert ours["min_clearance_m"] >= 0.0
    assert out["rrtstar"] == {"available": False, "reason": "skipped (--no-ompl)"}


def test_missing_scenario_is_a_user_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "localization", "no/such/scenario.yaml", "--json"]) == 2
    assert "scenario.yaml" in capsys.readouterr().err


def test_bad_arguments_are_user_errors() -> None:
    assert main(["bench", "planning", "--problems-per-map", "0", "--json"]) == 2
