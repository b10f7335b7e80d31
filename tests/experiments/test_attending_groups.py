"""``attendant experiment attending --scenario-dir / --family``: per-group outcomes, provenance, bad input."""

from __future__ import annotations

import json
from pathlib import Path

from attendant.cli import main
from attendant.scenarios.generate import generate, write_scenario


def _short(folder: Path, seeds: list[int]) -> None:
    for seed in seeds:
        path = write_scenario(generate("pass_by", "validation", seed), folder)
        text = path.read_text()
        head, _, rest = text.partition("duration_s: ")
        path.write_text(head + "duration_s: 6.0\n" + rest.split("\n", 1)[1])  # a short run


def test_a_folder_of_generated_files_is_summarised_per_family_and_split(tmp_path, capsys):
    folder = tmp_path / "scen"
    _short(folder, [10_000, 10_001])
    out = tmp_path / "rep"
    assert (
        main(["experiment", "attending", "--scenario-dir", str(folder), "--jobs", "1", "--out", str(out), "--json"])
        == 0
    )
    summary = json.loads(capsys.readouterr().out)
    group = summary["groups"]["pass_by:validation"]
    assert group["scenarios"] == ["pass_by_validation_10000", "pass_by_validation_10001"]
    assert group["trials"] == 4 and summary["trials"] == 4
    assert sum(group["outcomes"]["with"].values()) == 2 == sum(group["outcomes"]["without"].values())
    assert summary["source"]["seeds"] == {"pass_by:validation": [10_000, 10_001]}
    assert list(summary["scenarios"]) == ["pass_by:validation"]  # Table II per family and split
    report = (out / "report.md").read_text()
    assert "## Groups: outcomes per family and split" in report and "| pass_by | validation | 2 |" in report
    trials = json.loads((out / "trials.json").read_text())
    assert {t["scenario"] for t in trials} == set(group["scenarios"])
    assert all("contacts" in t and "sittings" in t for t in trials)


def test_bad_family_and_empty_folder_are_one_line_errors(tmp_path, capsys):
    assert (
        main(["experiment", "attending", "--family", "nope:test", "--subjects", "2", "--out", str(tmp_path / "r")]) == 2
    )
    err = capsys.readouterr().err
    assert "known: open_room" in err and len(err.strip().splitlines()) == 1
    assert (
        main(["experiment", "attending", "--family", "bench:test", "--subjects", "1001", "--out", str(tmp_path / "r")])
        == 2
    )
    assert "not all in the test split" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert (
        main(["experiment", "attending", "--scenario-dir", str(tmp_path / "empty"), "--out", str(tmp_path / "r")]) == 2
    )
    assert "no scenario files" in capsys.readouterr().err
    assert (
        main(["experiment", "attending", "--family", "bench", "--scenario", "scenario1", "--out", str(tmp_path / "r")])
        == 2
    )
    assert "at most one of" in capsys.readouterr().err
