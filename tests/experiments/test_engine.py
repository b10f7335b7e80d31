"""The engines run the attending experiment's trials with the same figures wherever they run.

A local Dask cluster whose worker is killed mid-run still ends with every trial once, in the
store too, and the same figures as this process; an unreachable cluster is one line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from attendant.errors import AttendantError
from attendant.experiments.attending import ExperimentConfig, Resume, run_design
from attendant.experiments.engine import EngineChoice, ProcessPool, open_engine
from attendant.experiments.trial import TrialResult
from attendant.world.scenario import SHIPPED_DIR

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from attendant.experiments.engine_dask import DaskEngine
from attendant.experiments.trial_store import read_rows


def _short_scenario(folder: Path, duration_s: float = 2.0) -> Path:
    """scenario1 from 3 m before the chair, cut to ``duration_s`` of simulated time."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "short.yaml"
    path.write_text(
        f"""name: short
description: The target walks a few metres along the corridor towards a chair.
map: {SHIPPED_DIR / "corridor.yaml"}
duration_s: {duration_s}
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


def _figures(results: list[TrialResult]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.summary().items() if k not in ("wall_s", "cycle_ms_median")} for r in results]


def test_the_process_pool_maps_every_item_and_refuses_no_processes() -> None:
    assert sorted(ProcessPool(2).map_unordered(abs, [-3, -1, 2])) == [1, 2, 3]
    assert list(ProcessPool(1).map_unordered(abs, [-4])) == [4]
    with pytest.raises(ValueError, match="at least 1"):
        ProcessPool(0)


def test_workers_and_cluster_together_are_one_line() -> None:
    with pytest.raises(AttendantError, match="not both"):
        open_engine(EngineChoice(workers=2, cluster="tcp://127.0.0.1:9"))


def test_an_unreachable_cluster_is_one_line() -> None:
    with pytest.raises(AttendantError) as err:
        open_engine(EngineChoice(cluster="tcp://127.0.0.1:9", connect_timeout_s=1.0))
    message = str(err.value)
    assert "\n" not in message and message.startswith("--cluster tcp://127.0.0.1:9: no Dask scheduler answered")


@pytest.mark.slow
def test_a_killed_worker_s_trials_are_run_again_each_kept_once_with_the_same_figures(tmp_path: Path) -> None:
    paths = [_short_scenario(tmp_path / "scen")]
    cfg = ExperimentConfig(subjects=4, seed=3)
    serial = run_design(paths, cfg, 1)

    store = tmp_path / "store"
    engine = DaskEngine.start(2, None)
    killed: list[int] = []

    def kill_after_two(done: int, total: int, result: TrialResult) -> None:
        if done == 2 and not killed:
            killed.append(engine.kill_worker())

    try:
        before = set(engine.worker_pids().values())
        run = run_design(paths, cfg, 2, kill_after_two, resume=Resume(store, "test", {}, store=store), engine=engine)
        after = set(engine.worker_pids().values())
    finally:
        engine.close()
    assert killed and killed[0] in before and killed[0] not in after  # the worker died and was replaced
    assert len(run.results) == 8 and _figures(run.results) == _figures(serial.results)
    rows = read_rows(store / "trials", columns=["trial_index", "outcome", "condition"])
    assert sorted(r["trial_index"] for r in rows) == list(range(8))  # every trial once
    assert [r["outcome"] for r in sorted(rows, key=lambda r: r["trial_index"])] == [r.outcome for r in serial.results]


@pytest.mark.slow
def test_a_local_cluster_resumes_from_the_store_and_runs_nothing_twice(tmp_path: Path) -> None:
    paths = [_short_scenario(tmp_path / "scen")]
    cfg = ExperimentConfig(subjects=2, seed=5)
    store = tmp_path / "store"
    resume = Resume(store, "test", {"subjects": 2}, store=store)
    first = run_design(paths, cfg, 1, resume=resume)  # this process
    parts = sorted(p.name for p in (store / "trials").iterdir())
    engine = DaskEngine.start(1, None)
    try:
        again = run_design(paths, cfg, 1, resume=resume, engine=engine)
    finally:
        engine.close()
    assert again.resumed == 4 and _figures(again.results) == _figures(first.results)
    assert sorted(p.name for p in (store / "trials").iterdir()) == parts
