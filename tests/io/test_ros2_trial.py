"""A sitting trial run over DDS (two processes, lockstep, the adaptive attendant) ends as it does in-process."""

import json
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")

from dds_domain import free_domain

from attendant.cli import main

ROOT = Path(__file__).resolve().parents[2]

SHORT_SCENARIO = """\
name: short_sit
description: The target walks three metres and sits on a chair.
map: {map}
duration_s: 14
seats:
  - {{id: chair1, kind: chair, pose: {{x_m: 5.0, y_m: 4.05, yaw_deg: -90}}}}
robot:
  start: {{x_m: 1.2, y_m: 2.0, yaw_deg: 0}}
target:
  id: target
  start: {{x_m: 2.2, y_m: 2.0, yaw_deg: 0}}
  script:
    - walk: {{to: [[3.6, 2.3], [4.6, 2.9]]}}
    - sit: {{seat: chair1}}
"""


def test_sitting_trial_over_dds_has_the_in_process_outcome(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("CYCLONEDDS_URI", (ROOT / "config" / "cyclonedds-loopback.xml").as_uri())
    scenario = tmp_path / "short.yaml"
    scenario.write_text(SHORT_SCENARIO.format(map=ROOT / "src/attendant/world/data/corridor.yaml"))
    args = ["bench", "ros2", "--trial", "--lockstep", "--scenario", str(scenario), "--after-seated", "2.5", "--json"]
    args += ["--domain-id", str(free_domain())]  # not a domain another test worker is on
    assert main(args) == 0
    result = json.loads(capsys.readouterr().out)
    trial = result["trial"]
    dds, ref = trial["dds"], trial["in_process"]
    assert trial["condition"] == "with" and "attendant_exited_early" not in result
    assert ref["outcome"] == "settled" and dds["outcome"] == "settled" and trial["same_outcome"]
    assert dds["collisions"] == 0 and dds["sat_at_s"] == ref["sat_at_s"]
    assert dds["recognised_at_s"] is not None and abs(trial["recognised_at_difference_s"]) <= 0.5
    assert abs(trial["final_distance_difference_m"]) < 0.15 and abs(trial["final_bearing_difference_deg"]) < 20
    assert dds["final_distance_error_m"] < 0.15  # the waiting position reached: within reach of the seated target
    node = result["attendant_node"]  # the node's summary, printed when the bench stopped it with SIGTERM
    assert node is not None and node["stack_errors"] == 0 and node["frames"] >= result["steps"] - 2
    assert result["frames_answered"] >= result["steps"] - 2 and result["stale_command_steps"] <= 2


def test_bench_ros2_refuses_a_domain_out_of_range(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "ros2", "--domain-id", "300", "--json"]) == 2
    assert "--domain-id must be in 0-232, got 300" in capsys.readouterr().err
