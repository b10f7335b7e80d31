"""``attendant bench engine``: throughput, per-trial overhead and faults of the engines, on short trials.

One design (scenario1 cut to ``trial_s`` of simulated time, ``trials / 2`` simulated subjects,
both conditions) runs on each engine, every trial appended to a results store as a real run does:

- ``serial``: this process, one trial after the other (the baseline);
- ``dask_1`` and ``dask_2``: a local Dask cluster of 1 and 2 workers;
- ``pool_2``: the process pool of 2 forks;
- ``dask_2_killed``: 2 workers, one killed (SIGKILL) once a quarter of the trials are in.

Per run: wall time of the trials (s; the cluster's start and the workers' warm-up, a first
design of two trials, excluded), throughput (trials/s), CPU time (s) of this process and of the
workers (pool forks and Dask workers; not measurable across a killed worker), and the 1-minute
load average before and after (the machine is shared: read every figure with it). The per-trial
overhead of the engine is its wall time per trial over the serial run's (ms) and, independent
of the load, its CPU time per trial over the serial run's. ``same_figures``: every trial's
outcome and measures equal the serial run's; ``each_trial_once``: the store of a run holds each
trial exactly once.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from attendant.experiments.attending import ExperimentConfig, Resume, TrialRun, _jobs, run_design
from attendant.experiments.engine import Engine, ProcessPool
from attendant.experiments.trial import TrialResult
from attendant.experiments.trial_store import TrialPlace, open_store, read_rows, trial_row, write_part
from attendant.world.scenario import resolve_scenario
from attendant.yaml_input import read_yaml

TIMING = ("wall_s", "cycle_ms_median")
"""Entries of a trial's summary that are the machine's, not the trial's."""


def short_scenario(folder: Path, trial_s: float) -> Path:
    """scenario1 cut to ``trial_s`` s of simulated time, written into ``folder`` (its map by absolute path)."""
    import yaml

    source = resolve_scenario("scenario1")
    doc = read_yaml(source, "scenario")
    doc["duration_s"] = trial_s
    doc["name"] = "short"
    doc["map"] = str((source.parent / doc["map"]).resolve())
    path = folder / "short.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def source_digest() -> str:
    """A digest of the attendant package's Python sources: a worker started later imports them anew."""
    import hashlib

    import attendant

    h = hashlib.sha256()
    for path in sorted(Path(attendant.__file__).parent.rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _figures(results: list[TrialResult]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.summary().items() if k not in TIMING} for r in results]


def _load() -> float | None:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _workers_cpu_s(engine: Engine) -> float | None:
    client = getattr(engine, "client", None)
    if client is None:
        return None
    return float(sum(client.run(time.process_time).values()))


def _echo(item: tuple[int, Any, Any, str, TrialResult]) -> tuple[int, TrialResult]:
    """A job of a trial's size that does no work: it hands back the result it was given."""
    return item[0], item[4]


def _overhead(
    engine: Engine, paths: list[Path], cfg: ExperimentConfig, sample: TrialResult, store: Path
) -> dict[str, Any]:
    """The engine's own cost per trial: jobs carrying a real trial (330 kB in, 18 kB out) that do nothing, each stored."""
    trials = open_store(store)
    items = [(i, job, cfg.trial_config(), cfg.recogniser, sample) for i, job in enumerate(_jobs(paths, cfg, None))]
    run = {"command": "bench engine overhead", "run": "overhead", "design": "", "arguments": {}, "trials": len(items)}
    list(engine.map_unordered(_echo, items[:4]))  # the first jobs of a fresh worker import the modules
    workers0, cpu0, wall0 = _workers_cpu_s(engine), time.process_time(), time.perf_counter()
    for index, result in engine.map_unordered(_echo, items):
        write_part(trials, trial_row(result, TrialPlace(index, "shipped", None, 0), run, {}))
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    after = _workers_cpu_s(engine)
    workers = None if workers0 is None or after is None else after - workers0
    n = len(items)
    return {
        "jobs": n,
        "wall_ms_per_trial": 1000.0 * wall / n,
        "client_cpu_ms_per_trial": 1000.0 * cpu / n,
        "workers_cpu_ms_per_trial": None if workers is None else 1000.0 * workers / n,
        "load_1min": _load(),
    }


def _run(
    name: str,
    engine: Engine,
    paths: list[Path],
    cfg: ExperimentConfig,
    store: Path,
    progress: Callable[[int, int, TrialResult], None] | None = None,
) -> tuple[TrialRun, dict[str, Any]]:
    # a first design of two trials warms every worker up (the compiled kernels, the model), outside the figures
    warm_cfg = ExperimentConfig(subjects=1, seed=cfg.seed + 1)
    run_design(paths, warm_cfg, engine.workers, resume=Resume(store, "warm-up", {}, store=store), engine=engine)
    load0 = _load()
    resume = Resume(store, "bench engine", {"engine": name}, store=store)
    workers0, children0 = _workers_cpu_s(engine), _children_cpu_s()
    cpu0 = time.process_time()
    run = run_design(paths, cfg, engine.workers, progress, resume=resume, warm=False, engine=engine)
    cpu = time.process_time() - cpu0
    children = _children_cpu_s() - children0
    workers = None
    if progress is None and workers0 is not None:
        after = _workers_cpu_s(engine)
        workers = None if after is None else after - workers0
    elif progress is None:
        workers = children
    n = len(run.results)
    rows = [
        r for r in read_rows(store / "trials", columns=["command", "trial_index"]) if r["command"] == "bench engine"
    ]
    indices = [int(r["trial_index"]) for r in rows]
    figures = {
        "engine": engine.description,
        "workers": engine.workers,
        "trials": n,
        "wall_s": run.wall_s,
        "trials_per_s": n / run.wall_s if run.wall_s > 0 else None,
        "trial_wall_s_sum": sum(r.wall_s for r in run.results),
        "client_cpu_s": cpu,
        "workers_cpu_s": workers,
        "cpu_s_per_trial": None if workers is None else (cpu + workers) / n,
        "stored_rows": len(rows),
        "each_trial_once": sorted(indices) == list(range(n)),
        "load_1min_before": load0,
        "load_1min_after": _load(),
    }
    return run, figures


def engine_bench(
    trials: int = 200,
    trial_s: float = 3.0,
    note: Callable[[str], None] | None = None,
    kill: bool = True,
    only_overhead: bool = False,
) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); its JSON."""
    from attendant.experiments.engine_dask import DaskEngine

    say = note or (lambda _message: None)
    cfg = ExperimentConfig(subjects=max(trials // 2, 2), seed=0)
    out: dict[str, Any] = {"trials": 2 * cfg.subjects, "trial_s": trial_s, "runs": {}, "source_before": source_digest()}
    with tempfile.TemporaryDirectory(prefix="attendant-bench-engine-") as tmp:
        folder = Path(tmp)
        paths = [short_scenario(folder, trial_s)]
        say(f"serial: {out['trials']} trials of {trial_s:g} s in this process ...")
        baseline, out["runs"]["serial"] = _run("serial", ProcessPool(1), paths, cfg, folder / "serial")
        reference = _figures(baseline.results)
        say("the engines' own cost: jobs of a trial's size that do nothing ...")
        sample = baseline.results[0]
        out["overhead"] = {"serial": _overhead(ProcessPool(1), paths, cfg, sample, folder / "o_serial")}
        for workers in (1, 2):
            dask = DaskEngine.start(workers, None)
            try:
                out["overhead"][f"dask_{workers}"] = _overhead(dask, paths, cfg, sample, folder / f"o_dask_{workers}")
            finally:
                dask.close()
        out["overhead"]["pool_2"] = _overhead(ProcessPool(2), paths, cfg, sample, folder / "o_pool_2")
        base = out["overhead"]["serial"]["wall_ms_per_trial"]
        out["overhead_ms_per_trial"] = {k: v["wall_ms_per_trial"] - base for k, v in out["overhead"].items()}
        if only_overhead:
            return out
        dask_reference = reference
        plan: list[tuple[str, Callable[[], Engine]]] = [
            ("dask_1", lambda: DaskEngine.start(1, None)),
            ("dask_2", lambda: DaskEngine.start(2, None)),
            ("pool_2", lambda: ProcessPool(2)),
        ]
        for name, make in plan:
            say(f"{name}: {out['trials']} trials ...")
            engine = make()
            try:
                run, figures = _run(name, engine, paths, cfg, folder / name)
            finally:
                engine.close()
            figures["same_figures"] = _figures(run.results) == reference
            if name == "dask_1":
                dask_reference = _figures(run.results)
            figures["same_figures_as_dask_1"] = _figures(run.results) == dask_reference
            out["runs"][name] = figures
        if kill:
            say("dask_2_killed: 2 workers, one killed a quarter of the way ...")
            dask = DaskEngine.start(2, None)
            killed: list[int] = []

            def kill_one(done: int, total: int, _result: TrialResult) -> None:
                if not killed and done >= total // 4:
                    killed.append(dask.kill_worker())

            try:
                run, figures = _run("dask_2_killed", dask, paths, cfg, folder / "killed", kill_one)
            finally:
                dask.close()
            figures["killed_worker_pid"] = killed[0] if killed else None
            figures["same_figures"] = _figures(run.results) == reference
            figures["same_figures_as_dask_1"] = _figures(run.results) == dask_reference
            out["runs"]["dask_2_killed"] = figures
    runs = out["runs"]
    serial = runs["serial"]
    per_trial = {name: r["wall_s"] / r["trials"] for name, r in runs.items()}
    out["throughput_ratio_dask_2_over_1"] = runs["dask_2"]["trials_per_s"] / runs["dask_1"]["trials_per_s"]
    out["throughput_ratio_pool_2_over_serial"] = runs["pool_2"]["trials_per_s"] / serial["trials_per_s"]
    out["run_overhead_ms_per_trial_dask_1_wall"] = 1000.0 * (per_trial["dask_1"] - per_trial["serial"])
    cpu = {name: r["cpu_s_per_trial"] for name, r in runs.items() if r["cpu_s_per_trial"] is not None}
    if "dask_1" in cpu and "serial" in cpu:
        out["run_overhead_ms_per_trial_dask_1_cpu"] = 1000.0 * (cpu["dask_1"] - cpu["serial"])
    if "dask_2" in cpu and "serial" in cpu:
        out["run_overhead_ms_per_trial_dask_2_cpu"] = 1000.0 * (cpu["dask_2"] - cpu["serial"])
        # two free cores and nothing but CPU limiting: the throughput ratio the CPU times allow
        out["cpu_bound_ratio_dask_2_over_1"] = 2.0 * cpu["dask_1"] / cpu["dask_2"] if "dask_1" in cpu else None
    out["same_figures"] = all(r.get("same_figures", True) for r in runs.values())
    out["source_after"] = source_digest()
    out["source_changed_during_run"] = out["source_after"] != out["source_before"]
    out["each_trial_once"] = all(r["each_trial_once"] for r in runs.values())
    out["targets"] = {
        "throughput_ratio_dask_2_over_1": ">= 1.8",
        "overhead_ms_per_trial": "<= 50",
        "same_figures": "true, also with a worker killed",
    }
    out["cpus"] = os.cpu_count()
    out["note"] = (
        "wall_s: the trials' wall time, the cluster's start and the workers' warm-up excluded; the machine may "
        "be shared: read each run with its load average; overhead: jobs that carry a trial (its scenario and "
        "configuration in, a whole result out) and do nothing, each result stored: the engine's own cost per "
        "trial (overhead_ms_per_trial: its wall time over the serial one's); run_overhead_ms_per_trial_*: the "
        "real runs' wall (or CPU: this process + workers) time per trial over the serial run's, which includes "
        "the machine's load; cpu_bound_ratio: 2 x CPU per trial with 1 worker over that with 2 (the ratio two "
        "free cores would give); source_changed_during_run: the package's sources changed while the benchmark "
        "ran (a Dask worker starts a new process that imports them, pool forks do not): its same_figures then "
        "compare different code"
    )
    return out
