"""The results store: one Parquet row per trial, kept once, queryable, refused when it is not this version's."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attendant.errors import AttendantError
from attendant.experiments.attending import ExperimentConfig, Resume, run_design
from attendant.world.scenario import SHIPPED_DIR

pytest.importorskip("pyarrow")

from attendant.experiments.store_summary import summarise_store
from attendant.experiments.trial_store import META_NAME, open_store, read_rows


def _short_scenario(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "short.yaml"
    path.write_text(
        f"""name: short
description: The target walks a few metres along the corridor towards a chair.
map: {SHIPPED_DIR / "corridor.yaml"}
duration_s: 2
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


def _listing(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store holding one run of 2 subjects x 2 conditions on a 2 s scenario."""
    folder = tmp_path_factory.mktemp("store")
    paths = [_short_scenario(folder / "scen")]
    store = folder / "store"
    run_design(paths, ExperimentConfig(subjects=2, seed=1), 1, resume=Resume(store, "test", {"n": 2}, store=store))
    return store


def test_each_trial_is_one_row_with_its_place_configuration_and_measures(store: Path) -> None:
    rows = sorted(read_rows(store / "trials"), key=lambda r: r["trial_index"])
    assert [(r["subject"], r["condition"]) for r in rows] == [(0, "with"), (0, "without"), (1, "with"), (1, "without")]
    first = rows[0]
    assert first["family"] == "shipped" and first["split"] is None and first["scenario"] == "short"
    assert isinstance(first["seed"], int) and first["config"] == "{}" and first["store_format"] == 1
    assert {"face_time_s", "final_distance_error_m", "collisions", "outcome", "trial"} <= set(first)


def test_a_rerun_reads_every_trial_back_and_writes_nothing(store: Path) -> None:
    before = _listing(store)
    paths = [store.parent / "scen" / "short.yaml"]
    run = run_design(
        paths, ExperimentConfig(subjects=2, seed=1), 1, resume=Resume(store, "test", {"n": 2}, store=store)
    )
    assert run.resumed == 4 and _listing(store) == before


def test_the_summary_of_the_store_is_the_run_s(store: Path) -> None:
    report = summarise_store(store)
    (run,) = report["runs"]
    assert run["complete"] and run["trials"] == 4 and run["command"] == "test"
    assert set(run["summary"]["scenarios"]) == {"short"} and run["summary"]["trials"] == 4


def test_duckdb_queries_the_store_directly(store: Path) -> None:
    duckdb = pytest.importorskip("duckdb")
    query = f"SELECT condition, count(*) AS n FROM '{store}/trials/*.parquet' GROUP BY condition ORDER BY condition"
    assert duckdb.sql(query).fetchall() == [("with", 2), ("without", 2)]


def test_a_store_of_another_version_or_a_foreign_folder_is_refused_and_kept(tmp_path: Path) -> None:
    other = tmp_path / "other"
    other.mkdir()
    (other / META_NAME).write_text(json.dumps({"store_format": 1, "attendant_version": "0.0.1"}))
    before = _listing(other)
    with pytest.raises(AttendantError) as err:
        open_store(other)
    assert "\n" not in str(err.value)
    assert "a results store of attendant 0.0.1" in str(err.value) and "nothing was written" in str(err.value)
    assert _listing(other) == before

    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(AttendantError, match="not a results store"):
        open_store(foreign)
    assert _listing(foreign) == {"notes.txt": b"mine"}
    with pytest.raises(AttendantError, match="no results store here"):
        open_store(tmp_path / "missing", create=False)
