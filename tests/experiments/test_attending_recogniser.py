"""``attendant experiment attending --recogniser``: the chosen model and thresholds reach every trial, are recorded, and
decide the results file; false sittings are found against the truth."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import attendant.experiments.attending as attending
from attendant import __version__
from attendant.cli import build_parser, discover_commands, main
from attendant.commands.attending import _resume
from attendant.experiments.attending import ExperimentConfig, design_digest, sittings_summary
from attendant.experiments.attending_metrics import TrialLog
from attendant.experiments.results_file import FORMAT, RESULTS_NAME
from attendant.experiments.trial import SIT_EARLY_S, TrialConfig, recognised_sittings, true_sittings
from attendant.recognition.hcrf import HCRF
from attendant.recognition.state_machine import Transition
from attendant.recognition.trees import TreeWindowModel
from attendant.scenarios.generate import generate, write_scenario
from attendant.types import HumanState
from attendant.world.scenario import resolve_scenario

W, S, T = HumanState.WALKING, HumanState.SITTING, HumanState.STANDING


def test_an_unknown_recogniser_is_refused_and_the_default_changes_nothing() -> None:
    with pytest.raises(ValueError, match="unknown recogniser 'svm'"):
        ExperimentConfig(recogniser="svm")
    default = ExperimentConfig()
    assert default.recogniser == "hcrf-hard"  # the hard benchmark's HCRF, with its thresholds
    assert math.isinf(default.trial_config().attendant.state_machine.dwell_sit_s)
    table1 = ExperimentConfig(recogniser="hcrf")
    assert default.trial_config() == default.trial  # the default recogniser's thresholds are the configured defaults
    assert table1.trial_config().attendant.state_machine.dwell_sit_s == 3.0  # the Table I model keeps its own
    trees = ExperimentConfig(recogniser="trees").trial_config().attendant.state_machine
    assert trees.recognizer.sit_threshold == 0.95 and trees.recognizer.max_sit_distance_m == 1.0
    assert math.isinf(trees.dwell_sit_s) and trees.walk_speed_mps == 0.2
    assert ExperimentConfig(recogniser="trees").trial_config().attendant.planner == TrialConfig().attendant.planner


def test_each_adaptive_trial_gets_the_chosen_model_and_thresholds(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[Any, ...]] = []
    monkeypatch.setattr(attending, "run_trial", lambda *args: calls.append(args) or "result")
    cfg = ExperimentConfig(subjects=2, recogniser="trees")
    planned = attending._jobs([resolve_scenario("scenario1")], cfg, None)
    assert [job.adaptive for job in planned] == [True, False, True, False]
    trial_cfg = cfg.trial_config()
    for job in planned[:2]:
        assert attending._run_job((job, trial_cfg, cfg.recogniser)) == "result"
    (_, _, _, model, passed, *_), (_, _, _, none, *_) = calls
    assert isinstance(model, TreeWindowModel) and none is None  # follow-only trials take no model
    assert passed.attendant.state_machine.recognizer.sit_threshold == 0.95
    calls.clear()
    attending._run_job((planned[0], ExperimentConfig().trial_config(), "hcrf-hard"))
    assert isinstance(calls[0][3], HCRF) and calls[0][3].feature_names_ is not None


def test_the_design_digest_differs_by_recogniser() -> None:
    digests = set()
    for name in ("hcrf", "hcrf-hard", "trees"):
        cfg = ExperimentConfig(subjects=2, recogniser=name)
        digests.add(design_digest(attending._jobs([resolve_scenario("scenario1")], cfg, None), cfg))
    assert len(digests) == 3


def _log(states: list[HumanState]) -> TrialLog:
    n = len(states)
    zeros = np.zeros((n, 2))
    return TrialLog(
        stamps_s=np.arange(n) * 1.0,
        robot_xy_m=zeros,
        target_xy_m=zeros,
        target_yaw_rad=np.zeros(n),
        target_state=tuple(states),
        others_xy_m=np.zeros((n, 0, 2)),
        clearance_m=np.ones(n),
        collided=np.zeros(n, dtype=bool),
    )


def _entered(t: float, seat: str | None, reason: str = "hcrf_sit") -> Transition:
    return Transition(t, W, S, reason, {}, seat)


def test_false_sittings_are_entries_away_from_a_true_sitting_on_that_seat() -> None:
    # walks until 4 s (the arrival), turns 5-6 s, sits on chair1 7-11 s, stands up at 12 s, walks, sits on bench1 at 16 s
    states = [W] * 5 + [T] * 2 + [S] * 5 + [T, W, W, W] + [S] * 3
    seats = tuple(("chair1" if i < 12 else "bench1") if s is S else None for i, s in enumerate(states))
    log = _log(states)
    spans = true_sittings(log, seats)
    assert spans == [("chair1", 4.0 - SIT_EARLY_S, 12.0), ("bench1", 15.0 - SIT_EARLY_S, math.inf)]
    entries = recognised_sittings(
        [
            _entered(1.0, "chair1"),  # 3 s before the arrival: too early
            _entered(2.5, "chair1"),  # 1.5 s before: the sit-down
            Transition(9.0, S, T, "rising", {}, "chair1"),
            _entered(10.0, "chair2", "dwell_at_seat"),  # the target sits on chair1
            _entered(12.5, "chair1"),  # they have stood up
            _entered(16.0, "bench1"),
        ],
        log,
        seats,
    )
    assert [e["false"] for e in entries] == [True, False, True, True, False]
    assert [e["target_seat_id"] for e in entries] == [None, "chair1", "chair1", None, "bench1"]
    assert entries[2]["reason"] == "dwell_at_seat" and entries[2]["seat_id"] == "chair2"
    never = recognised_sittings([_entered(3.0, "chair1")], _log([W] * 8), (None,) * 8)
    assert never[0]["false"] and never[0]["target_seat_id"] is None  # a pass-by: the target never sat


def _parse(*argv: str) -> Any:
    return build_parser(discover_commands()).parse_args(["experiment", "attending", *argv])


def test_an_unknown_recogniser_is_one_line_and_exit_2_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["experiment", "attending", "--recogniser", "svm", "--subjects", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["attendant: error: --recogniser: unknown recogniser 'svm': choose one of hcrf, hcrf-hard, trees"]
    assert not out.exists()
    assert _resume(_parse("--out", str(out))).arguments["recogniser"] == "hcrf-hard"  # the default, recorded


def test_a_results_file_of_another_recogniser_is_refused_and_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    results = out / RESULTS_NAME
    argv = ("--scenario", "scenario1", "--subjects", "2", "--out", str(out))
    written = _resume(_parse(*argv, "--recogniser", "hcrf")).arguments
    header = {"command": "experiment attending", "version": __version__, "format": FORMAT, "design": "x"}
    results.write_text(json.dumps({**header, "arguments": written, "trials": 16}) + "\n")
    before = results.read_bytes()
    assert main(["experiment", "attending", *argv, "--recogniser", "trees"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and 'results of other arguments: recogniser "hcrf" (now "trees")' in lines[0]
    assert results.read_bytes() == before
    assert main(["experiment", "attending", *argv, "--recogniser", "hcrf"]) == 2  # the same arguments: on to the design
    assert "results of other trials with the same arguments" in capsys.readouterr().err
    assert results.read_bytes() == before


def test_a_run_records_its_recogniser_and_counts_false_sittings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "scen"
    for seed in (10_000, 10_001):
        path = write_scenario(generate("pass_by", "validation", seed), folder)
        head, _, rest = path.read_text().partition("duration_s: ")
        path.write_text(head + "duration_s: 6.0\n" + rest.split("\n", 1)[1])  # a short run
    out = tmp_path / "rep"
    argv = ["experiment", "attending", "--scenario-dir", str(folder), "--recogniser", "trees", "--jobs", "1"]
    assert main([*argv, "--out", str(out), "--json", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["recogniser"]["name"] == "trees" and summary["recogniser"]["model"] == "trees_sit_hard.npz"
    assert summary["recogniser"]["state_machine"]["sit_threshold"] == 0.95
    assert summary["false_sittings"] == summary["recognised_sittings"]["false"]
    assert summary["groups"]["pass_by:validation"]["false_sittings_with"] == summary["false_sittings"]
    header = json.loads((out / RESULTS_NAME).read_text().splitlines()[0])
    assert header["arguments"]["recogniser"] == "trees"
    trials = json.loads((out / "trials.json").read_text())
    assert all("recognised_sittings" in t and t["false_sittings"] == 0 for t in trials if t["condition"] == "without")
    assert "--recogniser trees" in (out / "report.md").read_text()


def test_the_sittings_summary_counts_adaptive_entries_only() -> None:
    class Result:
        def __init__(self, adaptive: bool, flags: list[bool], on: list[str | None]) -> None:
            self.adaptive = adaptive
            self.recognised_sittings = tuple({"false": f, "target_seat_id": s} for f, s in zip(flags, on, strict=True))
            self.false_sittings = sum(flags)

    results = [Result(True, [True, False], [None, "c"]), Result(True, [True], ["c"]), Result(False, [True], [None])]
    assert sittings_summary(results) == {  # type: ignore[arg-type]
        "entered": 3,
        "false": 2,
        "false_on_another_seat": 1,
        "trials_with_false": 2,
    }
