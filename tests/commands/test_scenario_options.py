"""``--scenario`` / ``--family NAME[:SPLIT]`` / ``--scenario-dir DIR``, shared by the commands that simulate.

One helper (``commands/common.py``) parses and resolves them; every result records its
source (family, split and seeds); bad input is one line and exit 2; training refuses the test split.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from attendant.cli import main
from attendant.commands.common import add_scenario_options, chosen_scenarios, family_split
from attendant.errors import AttendantError
from attendant.scenarios.generate import generate, write_scenario


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_scenario_options(parser, "s", "f", "d", count_help="c")
    return parser.parse_args(list(argv))


def test_a_family_spec_takes_the_default_split_and_names_what_is_known() -> None:
    assert family_split("crowd") == ("crowd", "test")
    assert family_split("crowd", "train") == ("crowd", "train")
    assert family_split("crowd:validation", "train", tuning=True) == ("crowd", "validation")
    with pytest.raises(AttendantError, match=r"unknown scenario family 'nope' \(known: open_room, "):
        family_split("nope:train")
    with pytest.raises(AttendantError, match=r"unknown split 'tset' \(known: train, validation, test\)"):
        family_split("crowd:tset")
    with pytest.raises(AttendantError, match="never see test seeds; use crowd:train or crowd:validation"):
        family_split("crowd:test", tuning=True)
    with pytest.raises(AttendantError, match="never see test seeds"):
        family_split("crowd", tuning=True)  # the default split of a tuning command must be given another


def test_a_family_is_generated_for_the_run_and_recorded() -> None:
    with chosen_scenarios(_args("--family", "pass_by:validation", "--count", "3"), None, 1) as chosen:
        assert [p.stem for p in chosen.paths] == [f"pass_by_validation_{s}" for s in (10000, 10001, 10002)]
        assert all(p.exists() for p in chosen.paths)
        folder = chosen.paths[0].parent
    assert not folder.exists()  # generated for the run only
    assert chosen.source == {
        "family": "pass_by:validation",
        "scenario_dir": None,
        "seeds": {"pass_by:validation": [10000, 10001, 10002]},
        "scenarios": ["pass_by_validation_10000", "pass_by_validation_10001", "pass_by_validation_10002"],
    }
    with chosen_scenarios(_args("--family", "bench"), None, 2, default_split="train") as chosen:
        assert chosen.source["seeds"] == {"bench:train": [0, 1]}  # the command's count and split


def test_a_folder_and_files_record_the_seeds_they_were_generated_from(tmp_path: Path) -> None:
    for seed in (10004, 10002):
        write_scenario(generate("crowd", "validation", seed), tmp_path)
    with chosen_scenarios(_args("--scenario-dir", str(tmp_path)), None, 1) as chosen:
        assert chosen.source["seeds"] == {"crowd:validation": [10002, 10004]}
        assert chosen.source["scenario_dir"] == str(tmp_path) and chosen.source["family"] is None
    file = str(tmp_path / "crowd_validation_10004.yaml")
    with chosen_scenarios(_args("--scenario", file, "--scenario", "scenario1"), None, 1) as chosen:
        assert chosen.source["seeds"] == {"crowd:validation": [10004]}
        assert chosen.source["scenarios"] == ["crowd_validation_10004", "scenario1"]
    with chosen_scenarios(_args(), ["scenario2"], 1) as chosen:  # the command's default
        assert chosen.source == {"family": None, "scenario_dir": None, "seeds": {}, "scenarios": ["scenario2"]}
    with chosen_scenarios(_args(), None, 1) as chosen:
        assert chosen.source["scenarios"] == ["scenario1", "scenario2", "scenario3", "scenario4"]


def test_training_refuses_test_scenarios_in_a_folder_or_a_file(tmp_path: Path) -> None:
    write_scenario(generate("crowd", "test", 20001), tmp_path)
    write_scenario(generate("crowd", "train", 5), tmp_path)
    for argv in (("--scenario-dir", str(tmp_path)), ("--scenario", str(tmp_path / "crowd_test_20001.yaml"))):
        with (
            pytest.raises(AttendantError, match=r"test split \(crowd:test seeds 20001\): training and tuning"),
            chosen_scenarios(_args(*argv), None, 1, tuning=True),
        ):
            pass
    with chosen_scenarios(_args("--scenario", str(tmp_path / "crowd_train_00005.yaml")), None, 1, tuning=True) as c:
        assert c.source["seeds"] == {"crowd:train": [5]}


def test_the_options_exclude_each_other_and_count_needs_a_family() -> None:
    for argv in (("--family", "crowd", "--scenario", "x"), ("--family", "crowd", "--scenario-dir", "d")):
        with (
            pytest.raises(AttendantError, match="give at most one of --scenario, --family and --scenario-dir"),
            chosen_scenarios(_args(*argv), None, 1),
        ):
            pass
    with (
        pytest.raises(AttendantError, match="--count is the number of scenarios of --family"),
        chosen_scenarios(_args("--count", "2"), None, 1),
    ):
        pass
    with (
        pytest.raises(AttendantError, match="no such scenario file or shipped scenario"),
        chosen_scenarios(_args("--scenario", "no_such_scenario"), None, 1),
    ):
        pass


COMMANDS = [
    ["eval", "tracking-sim"],
    ["bench", "sim"],
    ["bench", "tracking"],
    ["train", "detector", "--real", "no"],
    ["eval", "detection-lobo"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c[:2]))
def test_bad_input_is_one_line_and_exit_2(
    command: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cases = [
        (["--family", "nope:validation"], "known: open_room"),
        (["--family", "crowd:tset"], "unknown split 'tset' (known: train, validation, test)"),
        (["--family", "crowd:validation", "--scenario", "scenario1"], "give at most one of"),
        (["--family", "crowd:validation", "--count", "1001"], "not all in the validation split"),
        (["--scenario-dir", str(tmp_path)], "no scenario files"),
    ]
    if command[0] == "train" or command[1] == "detection-lobo":
        cases.append((["--family", "crowd:test"], "training and tuning never see test seeds"))
    for options, message in cases:
        assert main([*command, *options]) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, (options, err)


def test_tracking_sim_on_a_family_records_its_source(capsys: pytest.CaptureFixture[str]) -> None:
    from attendant.perception.detector import default_model_path

    if not default_model_path().exists():
        pytest.skip(f"no shipped leg model at {default_model_path()}")
    argv = ["eval", "tracking-sim", "--family", "crowd:validation", "--count", "2", "--duration-s", "1.5"]
    assert main([*argv, "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    # two worlds, one seed each, no crossing variants added to generated worlds
    assert [e["scenario"] for e in out["per_episode"]] == ["crowd_validation_10000", "crowd_validation_10001"]
    assert out["source"]["seeds"] == {"crowd:validation": [10000, 10001]}
    assert out["source"]["family"] == "crowd:validation" and out["frames"] > 0


def test_bench_tracking_on_a_scenario_times_its_people(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["bench", "tracking", "--family", "crowd:validation", "--scans", "20", "--repeats", "40", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    (only,) = out["per_scenario"]
    assert only["scenario"] == "crowd_validation_10000" and only["people"] >= 4
    assert out["tracking_ms_median"] > 0 and out["tracking_legs_ms_median"] > 0
    assert out["source"]["seeds"] == {"crowd:validation": [10000]} and out["ukf_filters_per_batch"] == 10


def test_bench_sim_on_a_family_builds_the_scene_from_it(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import attendant.evaluation.sim.bench as bench

    monkeypatch.setattr(bench, "irsim_available", lambda: False)
    assert main(["bench", "sim", "--family", "bench:validation", "--steps", "3", "--repeats", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scene"]["scenario"] == "bench_validation_10000"
    assert out["source"]["seeds"] == {"bench:validation": [10000]}
    assert out["sim_step_ms_median"] > 0 and out["sim_step_ms_median_8_aware"] > 0
    assert main(["bench", "sim", "--steps", "3", "--repeats", "1", "--json"]) == 0  # the default: scenario 2
    out = json.loads(capsys.readouterr().out)
    assert out["scene"]["scenario"] == "scenario2" and out["source"]["scenarios"] == ["scenario2"]


def test_train_detector_on_a_family_records_it_in_the_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from attendant.perception.classifier import load_classifier
    from attendant.perception.features import FEATURE_NAMES

    model = tmp_path / "m.npz"
    argv = ["train", "detector", "--real", "no", "--sim-scans", "60", "--trees", "3", "--out", str(model)]
    assert main([*argv, "--family", "crowd", "--count", "2", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert out["source"]["seeds"] == {"crowd:train": [0, 1]} and out["sim_legs"] > 0
    assert load_classifier(model, FEATURE_NAMES).metadata["sim_source"] == out["source"]
    assert main([*argv, "--sim-scans", "0", "--scenario", "scenario1"]) == 2
    assert "give --sim-scans > 0" in capsys.readouterr().err
