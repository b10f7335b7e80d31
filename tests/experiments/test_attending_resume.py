"""``attendant experiment attending`` resumes: killed, then run again, it ends with an uninterrupted run's figures.

Also: Ctrl-C is one line and no worker traceback; a results file of another run is refused and kept.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from attendant.cli import main
from attendant.world.scenario import SHIPPED_DIR

TIMING = {
    "wall_s",
    "realtime_factor",
    "pipeline_cycle_ms_median",
    "pipeline_cycle_ms_p99",
    "pipeline_cycle_ms_max",
    "pipeline_cycles_over_25ms",
    "jobs",
    "resumed_trials",
}
"""Summary figures of the machine and the run, not of the trials: they differ between any two runs."""


def _short_scenario(folder: Path) -> Path:
    """scenario1 from 3 m before the chair: a 16 s trial."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "short.yaml"
    path.write_text(
        f"""name: short
description: The target walks a few metres along the corridor and sits on a chair.
map: {SHIPPED_DIR / "corridor.yaml"}
duration_s: 16
seats:
  - {{id: chair1, kind: chair, pose: {{x_m: 9.0, y_m: 4.05, yaw_deg: -90}}}}
robot:
  start: {{x_m: 5.0, y_m: 2.0, yaw_deg: 0}}
target:
  id: target
  start: {{x_m: 6.0, y_m: 2.0, yaw_deg: 0}}
  script:
    - walk: {{to: [[8.6, 2.9]]}}
    - sit: {{seat: chair1}}
"""
    )
    return path


def _argv(scenario: Path, out: Path, jobs: int) -> list[str]:
    common = ["experiment", "attending", "--scenario", str(scenario), "--subjects", "2"]
    return [*common, "--jobs", str(jobs), "--out", str(out), "--json"]


def _start(argv: list[str], err: Path) -> subprocess.Popen[bytes]:
    command = [sys.executable, "-c", "import sys; from attendant.cli import main; sys.exit(main(sys.argv[1:]))", *argv]
    with open(err, "wb") as stderr:
        return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stderr, start_new_session=True)


def _wait_for_trials(process: subprocess.Popen[bytes], results: Path, trials: int) -> None:
    """Until ``results`` holds ``trials`` finished trials (after its header line)."""
    deadline = time.monotonic() + 600.0
    while time.monotonic() < deadline and process.poll() is None:
        if results.exists() and results.read_bytes().count(b"\n") >= trials + 1:
            return
        time.sleep(0.05)
    raise AssertionError(f"the run ended or stalled before {trials} trials were kept in {results}")


def _trials(out: Path) -> list[dict[str, Any]]:
    rows = json.loads((out / "trials.json").read_text())
    return [{k: v for k, v in row.items() if k not in ("wall_s", "cycle_ms_median")} for row in rows]


@pytest.mark.slow
def test_a_killed_run_resumes_and_ends_with_the_figures_of_an_uninterrupted_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = _short_scenario(tmp_path / "scen")
    assert main(_argv(scenario, tmp_path / "whole", 1)) == 0
    whole = json.loads(capsys.readouterr().out)
    assert whole["trials"] == 4 and whole["resumed_trials"] == 0

    out = tmp_path / "killed"
    process = _start(_argv(scenario, out, 1), tmp_path / "killed.err")
    _wait_for_trials(process, out / "results.jsonl", 2)
    process.kill()  # SIGKILL: no chance to clean up
    process.wait()
    assert not (out / "summary.json").exists()

    assert main(_argv(scenario, out, 2)) == 0  # the same command (--jobs may differ)
    captured = capsys.readouterr()
    resumed = json.loads(captured.out)
    assert f"trials already in {out / 'results.jsonl'}" in captured.err
    assert 2 <= resumed["resumed_trials"] < 4
    assert {k: v for k, v in resumed.items() if k not in TIMING} == {k: v for k, v in whole.items() if k not in TIMING}
    assert _trials(out) == _trials(tmp_path / "whole")
    lines = (out / "results.jsonl").read_text().splitlines()
    assert len(lines) == 5 and sorted(json.loads(line)["index"] for line in lines[1:]) == [0, 1, 2, 3]

    assert main(_argv(scenario, out, 1)) == 0  # run once more: nothing left to run, the same figures
    again = json.loads(capsys.readouterr().out)
    assert again["resumed_trials"] == 4
    assert {k: v for k, v in again.items() if k not in TIMING} == {k: v for k, v in whole.items() if k not in TIMING}


@pytest.mark.slow
def test_ctrl_c_prints_one_line_and_no_worker_traceback(tmp_path: Path) -> None:
    scenario = _short_scenario(tmp_path / "scen")
    out = tmp_path / "out"
    err = tmp_path / "err.txt"
    process = _start(_argv(scenario, out, 2), err)
    _wait_for_trials(process, out / "results.jsonl", 1)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the parent and its workers
    assert process.wait(timeout=120) == 130
    text = err.read_text()
    assert "Traceback" not in text and "KeyboardInterrupt" not in text
    assert text.splitlines()[-1] == "attendant: interrupted" and text.count("interrupted") == 1
    kept = (out / "results.jsonl").read_text().splitlines()
    assert len(kept) >= 2 and all(json.loads(line) for line in kept)


def test_a_results_file_of_another_run_is_refused_and_kept(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    out.mkdir()
    results = out / "results.jsonl"
    other = {"command": "experiment attending", "version": "0.1.0", "format": 1, "design": "x"}
    for header, message in (
        ({**other, "command": "experiment recognition"}, "results of `attendant experiment recognition`"),
        ({**other, "arguments": {"subjects": 5}}, "results of other arguments: "),
    ):
        results.write_text(json.dumps(header) + "\n")
        before = results.read_bytes()
        argv = ["experiment", "attending", "--scenario", "scenario1", "--subjects", "2", "--out", str(out)]
        assert main(argv) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1  # refused before any work: no warm-up, no trial
        assert lines[0].startswith(f"attendant: error: {results}: {message}") and "the file is kept" in lines[0]
        assert results.read_bytes() == before


def test_the_demo_keeps_its_own_results_file_and_refuses_another(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demo"
    out.mkdir()
    results = out / "results.jsonl"
    header = {"command": "demo", "version": "0.1.0", "format": 1, "design": "x", "arguments": {"seed": 7}}
    for written, message in (
        ({**header, "command": "experiment attending"}, "results of `attendant experiment attending`"),
        (header, "results of other arguments: "),
    ):
        results.write_text(json.dumps(written) + "\n")
        before = results.read_bytes()
        assert main(["demo", "--out", str(out), "--quiet"]) == 2
        last = capsys.readouterr().err.strip().splitlines()[-1]
        assert last.startswith(f"attendant: error: {results}: {message}") and "the file is kept" in last
        assert results.read_bytes() == before
