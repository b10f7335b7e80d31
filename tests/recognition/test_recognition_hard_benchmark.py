"""The hard recognition benchmark end to end on a few scenarios: the keys, the order of the splits, the model file."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from attendant.experiments import recognition_hard
from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
from attendant.experiments.recognition_hard_report import hard_markdown
from attendant.recognition.features import TRACK_EXTRAS
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import model_features

SMALL = HardBenchmarkConfig(
    families=("bench",),
    heldout=("open_room",),
    train_count=2,
    validation_count=1,
    test_count=1,
    heldout_count=1,
    max_train_windows=300,
    num_hidden=(2,),
    l2=(1.0,),
    n_restarts=1,
    pyhcrf=False,
)
"""A benchmark of a few scenarios (its episodes simulated once per module, in a temporary cache)."""


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("cache")


def _run_small(
    cache: Path, cfg: HardBenchmarkConfig, model: Path | None = None
) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    mp = pytest.MonkeyPatch()
    mp.setenv("ATTENDANT_CACHE", str(cache))
    order: list[tuple[str, str]] = []
    real = recognition_hard.load_split

    def spy(cfg, split, families, count, progress, label=None):  # type: ignore[no-untyped-def]
        order.append((label or split, ",".join(families)))
        return real(cfg, split, families, count, progress, label)

    mp.setattr(recognition_hard, "load_split", spy)
    try:
        result = recognition_hard.run_hard_benchmark(cfg, save_model=model)
    finally:
        mp.undo()
    return result, order


@pytest.fixture(scope="module")
def result_and_order(
    cache: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[dict[str, Any], list[tuple[str, str]], HCRF]:
    path = tmp_path_factory.mktemp("model") / "hcrf.json"
    result, order = _run_small(cache, SMALL, path)
    return result, order, HCRF.load(path)


def test_the_result_has_the_issue_keys(result_and_order) -> None:
    result, _, _ = result_and_order
    json.dumps(result)  # JSON-ready
    for kind in ("sit_down", "stand_up", "stop", "start"):
        e = result["events"][kind]
        for key in ("precision", "recall", "f1"):
            assert 0.0 <= e[key] <= 1.0
        assert "latency_median_s" in e and "latency_p90_s" in e
    for key in ("total_f1", "recogniser_only_total_f1", "heldout_family_total_f1", "fit_s"):
        assert isinstance(result[key], float)
    assert result["false_sit_rate"] is None or 0.0 <= result["false_sit_rate"] <= 1.0
    names = set(result["baselines"])
    assert {"seat_distance_threshold", "speed_threshold", "logistic_regression", "gradient_boosted_trees"} <= names
    assert all(0.0 <= b["total_f1"] <= 1.0 for b in result["baselines"].values())
    assert result["paper_table_i"]["total"]["f1"] == 93.4
    assert result["splits"]["train"]["seeds"] == {"bench": "0-1"}
    assert result["splits"]["validation"]["seeds"] == {"bench": "10000-10000"}
    assert result["splits"]["test"]["seeds"] == {"bench": "20000-20000"}
    assert result["splits"]["heldout"]["seeds"] == {"open_room": "20000-20000"}
    assert result["scored_on"] == "test"
    assert result["families"] == {"trained": ["bench"], "heldout": ["open_room"]}
    assert "| sit_down |" in hard_markdown(result)


def test_the_test_split_is_read_after_every_choice(result_and_order) -> None:
    _, order, _ = result_and_order
    assert order == [("train", "bench"), ("validation", "bench"), ("test", "bench"), ("heldout", "open_room")]


def test_a_validation_only_run_reads_neither_the_test_split_nor_the_heldout_family(cache: Path) -> None:
    result, order = _run_small(cache, replace(SMALL, read_test=False))
    assert order == [("train", "bench"), ("validation", "bench")]
    assert result["scored_on"] == "validation" and set(result["splits"]) == {"train", "validation"}
    assert result["heldout_family_total_f1"] is None
    assert result["total_f1"] == result["validation_total_f1"]  # the validation split, scored as the test would be
    for name, row in result["baselines"].items():
        assert row["predict_one_window_us"] > 0.0, name


def test_the_saved_model_is_the_chosen_hcrf_on_track_features(result_and_order) -> None:
    result, _, model = result_and_order
    assert list(model_features(model)) == result["hcrf"]["features"]
    assert set(model_features(model)) <= {"speed_mps", "seat_distance_m", "seat_angle_rad", *TRACK_EXTRAS}
    variants = result["design"]["hcrf_variants"]
    assert len(variants) == 8 + 4  # every subset of the track extras, then the scan features on the best
    assert sum(not v["shippable"] for v in variants) == 4


def test_the_command_refuses_what_the_hard_benchmark_does_not_do(capsys) -> None:
    from attendant.cli import main

    assert main(["experiment", "recognition", "--benchmark", "hard", "--features", "truth"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pipeline features" in err[0]
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "recognition", "--benchmark", "hard", "--test-count", "0"])
    assert exc.value.code == 2


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--family", "nowhere"], "unknown scenario family 'nowhere' (known: open_room"),
        (["--family", "bench:test"], "--family bench:test: the benchmark reads every split of a family itself"),
        (["--family", "bench", "--heldout", "bench"], "both trained on and held out: bench"),
        (["--heldout", "crowd"], "both trained on and held out: crowd"),  # crowd is trained on by default
    ],
)
def test_the_families_of_the_hard_benchmark_are_checked_before_any_work(
    extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from attendant.cli import main

    assert main(["experiment", "recognition", "--benchmark", "hard", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_families_belong_to_the_hard_benchmark_only(capsys: pytest.CaptureFixture[str]) -> None:
    from attendant.cli import main

    assert main(["experiment", "recognition", "--family", "bench"]) == 2
    assert "--family and --heldout choose the families of --benchmark hard" in capsys.readouterr().err


def test_the_chosen_families_reach_the_benchmark(monkeypatch: pytest.MonkeyPatch) -> None:
    from attendant.cli import main

    seen: list[HardBenchmarkConfig] = []

    def fake(cfg: HardBenchmarkConfig, **_: object) -> dict:
        seen.append(cfg)
        raise SystemExit(0)

    monkeypatch.setattr(recognition_hard, "run_hard_benchmark", fake)
    with pytest.raises(SystemExit):
        main(["experiment", "recognition", "--benchmark", "hard", "--family", "bench", "--family", "stand_up",
              "--heldout", "waiting_room"])  # fmt: skip
    assert seen[0].families == ("bench", "stand_up") and seen[0].heldout == ("waiting_room",)
    assert seen[0].read_test
    with pytest.raises(SystemExit):
        main(["experiment", "recognition", "--benchmark", "hard", "--no-test"])
    assert not seen[1].read_test
