"""``attendant sweep`` runs, resumes and summarises; bad input is one line, exit 2, nothing overwritten.

Also ``attendant results summarise`` and the engine options of ``experiment attending``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attendant.cli import main
from attendant.world.scenario import SHIPPED_DIR

pytest.importorskip("pyarrow")


def _short_scenario(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "short.yaml"
    path.write_text(
        f"""name: short
description: The target walks a few metres along the corridor towards a chair.
map: {SHIPPED_DIR / "corridor.yaml"}
duration_s: 1.5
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


def _sweep(folder: Path, grid: str) -> Path:
    scenario = _short_scenario(folder)
    path = folder / "sweep.yaml"
    path.write_text(f"subjects: 2\nscenarios: [{scenario}]\ngrid:\n{grid}")
    return path


TIMING = {
    "realtime_factor",
    "pipeline_cycle_ms_median",
    "pipeline_cycle_ms_p99",
    "pipeline_cycle_ms_max",
    "pipeline_cycles_over_25ms",
}
"""Summary figures of the machine, not of the trials: they differ between any two runs."""


def _figures(report: dict[str, object]) -> list[dict[str, object]]:
    runs = report["runs"]
    assert isinstance(runs, list)
    return [{**r, "summary": {k: v for k, v in r["summary"].items() if k not in TIMING}} for r in runs]


def _listing(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.slow
def test_a_sweep_runs_resumes_and_summarises(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = _sweep(
        tmp_path, "  trial.attendant.follow.distance_m: [0.9, 1.1]\n  trial.attendant.waiting.goal_distance_m: [0.5]\n"
    )
    store = tmp_path / "store"
    argv = ["sweep", str(config), "--store", str(store), "--jobs", "1", "--json", "--quiet"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["sweep"]["points"] == 2 and first["trials"] == 8 and first["trials_run"] == 8
    assert [r["config"] for r in first["runs"]] == [
        {"trial.attendant.follow.distance_m": 0.9, "trial.attendant.waiting.goal_distance_m": 0.5},
        {"trial.attendant.follow.distance_m": 1.1, "trial.attendant.waiting.goal_distance_m": 0.5},
    ]

    parts = sorted((store / "trials").glob("*.parquet"))
    parts[-1].unlink()  # as if the sweep had been stopped before its last trial
    parts[0].unlink()
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["resumed_trials"] == 6 and again["trials_run"] == 2
    assert _figures(again) == _figures(first)

    assert main(["results", "summarise", str(store), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert _figures(summary) == _figures(again)
    assert main(["results", "summarise", str(store)]) == 0
    text = capsys.readouterr().out
    assert "sweep points" in text and "trial.attendant.follow.distance_m=0.9" in text


def test_a_sweep_naming_a_parameter_that_does_not_exist_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = _sweep(tmp_path, "  trial.attendant.follow.distanse_m: [0.9, 1.1]\n")
    store = tmp_path / "store"
    assert main(["sweep", str(config), "--store", str(store)]) == 2
    line = _one_error_line(capsys)
    assert str(config) in line and "trial.attendant.follow.distanse_m" in line
    assert "did you mean trial.attendant.follow.distance_m" in line
    assert not store.exists()


def test_a_sweep_refuses_test_seeds_and_wrong_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "sweep.yaml"
    config.write_text("subjects: 2\nfamilies: [bench:test]\ngrid:\n  trial.after_seated_s: [2.0]\n")
    assert main(["sweep", str(config), "--store", str(tmp_path / "s")]) == 2
    assert "tuning never sees test seeds" in _one_error_line(capsys)
    config.write_text("subjects: 2\nfamilies: [bench:validation]\ngrid:\n  trial.after_seated_s: [-1.0]\n")
    assert main(["sweep", str(config), "--store", str(tmp_path / "s")]) == 2
    assert "is refused" in _one_error_line(capsys)
    config.write_text("subjects: 2\nfamilies: [bench:validation]\ngrid:\n  trial.after_seated_s: [fast]\n")
    assert main(["sweep", str(config), "--dry-run"]) == 2
    assert "expected a float" in _one_error_line(capsys)
    assert not (tmp_path / "s").exists()


def test_a_dry_run_counts_the_sweep(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "sweep.yaml"
    grid = "".join(f"  trial.attendant.{name}: [0.1, 0.2, 0.3, 0.4]\n" for name in ("goal_change_m", "person_radius_m"))
    config.write_text(
        f"subjects: 20\nfamilies: [bench:validation, stand_up]\ngrid:\n{grid}  trial.after_seated_s: [9, 10, 11, 12]\n"
    )
    assert main(["sweep", str(config), "--dry-run", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["points"] == 64 and out["trials_per_point"] == 80 and out["trials"] == 5120


def test_a_store_of_another_version_is_refused_by_each_command_and_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    store = tmp_path / "store"
    (store / "trials").mkdir(parents=True)
    (store / "store.json").write_text(json.dumps({"store_format": 1, "attendant_version": "0.0.1"}))
    (store / "trials" / "part-x-000000.parquet").write_bytes(b"an earlier version's row")
    before = _listing(store)
    config = _sweep(tmp_path / "sw", "  trial.after_seated_s: [2.0]\n")
    scenario = tmp_path / "sw" / "short.yaml"
    attending = [
        "experiment",
        "attending",
        "--scenario",
        str(scenario),
        "--subjects",
        "2",
        "--out",
        str(tmp_path / "o"),
    ]
    for argv in (
        ["results", "summarise", str(store)],
        ["sweep", str(config), "--store", str(store)],
        [*attending, "--store", str(store)],
    ):
        assert main(argv) == 2
        line = _one_error_line(capsys)
        assert line.startswith(f"attendant: error: {store}: a results store of attendant 0.0.1"), line
        assert _listing(store) == before
    assert not (tmp_path / "o").exists()


def test_an_unreachable_cluster_is_one_line_and_the_store_is_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("distributed")
    scenario = _short_scenario(tmp_path / "scen")
    argv = ["experiment", "attending", "--scenario", str(scenario), "--subjects", "2", "--out", str(tmp_path / "o")]
    argv += ["--cluster", "tcp://127.0.0.1:9", "--cluster-timeout", "1", "--store", str(tmp_path / "store")]
    assert main(argv) == 2
    line = _one_error_line(capsys)
    assert line.startswith("attendant: error: --cluster tcp://127.0.0.1:9: no Dask scheduler answered within 1 s")
    assert not list((tmp_path / "store" / "trials").iterdir())
