"""``attendant bench safety`` end to end on one generated world: its figures, its targets, and a resumed rerun."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attendant.cli import main
from attendant.experiments.safety_bench import TARGETS


def test_one_world_of_one_family_runs_both_conditions_and_checks_every_target(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "safety"
    argv = ["bench", "safety", "--family", "turn_back", "--per-family", "1", "--subjects", "0"]
    argv += ["--out", str(out), "--json", "--quiet"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["trials"] == 2 and report["split"] == "validation" and report["seeds"] == [10000, 10000]
    assert set(report["by_family"]) == {"turn_back"} and report["by_family"]["turn_back"]["trials"] == 2
    assert set(report["targets"]) == set(TARGETS)
    assert report["targets"]["shipped_collisions"]["met"] is None  # the shipped scenarios were left out
    assert "shipped" not in report
    contacts = report["targets"]["contacts_robot_at_fault"]["measured"]
    assert contacts == sum(row["robot_at_fault"] for row in report["by_family"].values())
    assert json.loads((out / "safety.json").read_text()) == report
    assert (out / "families" / "results.jsonl").is_file()
    # the same command again reads both trials back and prints the same report
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out) == report


def test_a_negative_subject_count_is_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["bench", "safety", "--subjects", "-1", "--out", str(tmp_path / "s")]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("attendant: error: --subjects")
