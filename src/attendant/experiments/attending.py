"""The paper's attending experiment (Sec. IV-B, IV-C, Table II) over simulated subjects.

Four scenarios x ``subjects`` simulated subjects x two conditions: ``with`` (the adaptive
attendant) and ``without`` (follow-only, the paper's comparison). Each subject is the
same seeded person in both conditions, so the conditions are compared pairwise with
paired t-tests (``t(n-1)``, two-sided) per scenario and measure, laid out like Table II.
Trials run in parallel processes (``jobs``).
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from attendant.experiments.attending_metrics import MEASURES
from attendant.experiments.paired_stats import paired_table_row
from attendant.experiments.subjects import SubjectConfig, make_subjects
from attendant.experiments.trial import TrialConfig, TrialResult, run_trial
from attendant.recognition import load_default_model
from attendant.recognition.hcrf import HCRF
from attendant.world.scenario import Scenario, load_scenario, shipped_scenarios


@dataclass(frozen=True)
class ExperimentConfig:
    """The design: subjects per scenario, the base seed, and how trials and subjects are made."""

    subjects: int = 15
    seed: int = 0
    trial: TrialConfig = field(default_factory=TrialConfig)
    subject: SubjectConfig = field(default_factory=SubjectConfig)

    def __post_init__(self) -> None:
        if self.subjects < 1:
            raise ValueError(f"subjects must be >= 1, got {self.subjects}")


@dataclass(frozen=True)
class _Job:
    scenario_path: str
    subject: int
    seed: int
    adaptive: bool
    scenario: Scenario
    record: Path | None = None


@lru_cache(maxsize=1)
def _hcrf() -> HCRF:
    return load_default_model()


def _run_job(args: tuple[_Job, TrialConfig]) -> TrialResult:
    job, cfg = args
    hcrf = _hcrf() if job.adaptive else None
    return run_trial(job.scenario, job.seed, job.adaptive, hcrf, cfg, job.subject, job.record)


def _jobs(paths: Sequence[Path], cfg: ExperimentConfig, record_dir: Path | None) -> list[_Job]:
    jobs: list[_Job] = []
    for k, path in enumerate(paths):
        base = load_scenario(path)
        for subject in make_subjects(base, cfg.subjects, cfg.seed * 1000 + k, cfg.subject):
            for adaptive in (True, False):
                cond = "with" if adaptive else "without"
                rec = None if record_dir is None else record_dir / f"{base.name}_s{subject.index:02d}_{cond}"
                jobs.append(_Job(str(path), subject.index, subject.seed, adaptive, subject.scenario, rec))
    return jobs


def run_trials(
    paths: Sequence[Path],
    cfg: ExperimentConfig,
    jobs: int = 1,
    progress: Callable[[int, int, TrialResult], None] | None = None,
    record_dir: Path | None = None,
) -> list[TrialResult]:
    """Every trial of the design, in a fixed order whatever ``jobs`` is; recorded as MCAP into ``record_dir``."""
    if record_dir is not None:
        record_dir.mkdir(parents=True, exist_ok=True)
    work = [(job, cfg.trial) for job in _jobs(paths, cfg, record_dir)]
    results: list[TrialResult] = []
    if jobs <= 1:
        for i, item in enumerate(work):
            results.append(_run_job(item))
            if progress:
                progress(i + 1, len(work), results[-1])
        return results
    ctx = multiprocessing.get_context("fork" if sys.platform != "win32" else "spawn")
    with ctx.Pool(jobs) as pool:
        for i, result in enumerate(pool.imap(_run_job, work)):
            results.append(result)
            if progress:
                progress(i + 1, len(work), result)
    return results


def table_ii(results: Sequence[TrialResult]) -> dict[str, dict[str, dict[str, Any]]]:
    """Per scenario and measure: Table II's row (means with/without, difference, t, p)."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name in sorted({r.scenario for r in results}):
        by_subject: dict[bool, dict[int, TrialResult]] = {True: {}, False: {}}
        for r in results:
            if r.scenario == name:
                by_subject[r.adaptive][r.subject] = r
        subjects = sorted(set(by_subject[True]) & set(by_subject[False]))
        rows: dict[str, dict[str, Any]] = {}
        for measure, (question, better) in MEASURES.items():
            with_v = [by_subject[True][s].measures[measure] for s in subjects]
            without_v = [by_subject[False][s].measures[measure] for s in subjects]
            row = paired_table_row(with_v, without_v)
            rows[measure] = {"question": question, "better": better, **row}
        out[name] = rows
    return out


def _finite(values: Sequence[float]) -> list[float]:
    return [v for v in values if v is not None and math.isfinite(v)]


def _median(values: Sequence[float]) -> float | None:
    finite = _finite(values)
    return float(np.median(finite)) if finite else None


def _max(values: Sequence[float]) -> float | None:
    finite = _finite(values)
    return float(max(finite)) if finite else None


def summarise(results: Sequence[TrialResult], wall_s: float, jobs: int = 1) -> dict[str, Any]:
    """The experiment's JSON: Table II per scenario, collisions, outcomes, and timing.

    ``wall_s`` is the whole run's wall time (s) and ``jobs`` how many trials ran at a time;
    ``realtime_factor`` is the simulated time over the trials' own wall time, so with
    ``jobs`` above the number of free cores each trial's share of the machine lowers it.
    """
    outcomes: dict[str, dict[str, int]] = {"with": {}, "without": {}}
    for r in results:
        cond = outcomes["with" if r.adaptive else "without"]
        cond[r.outcome] = cond.get(r.outcome, 0) + 1
    adaptive = [r for r in results if r.adaptive]
    latencies = [
        r.recognised_at_s - r.arrived_at_s
        for r in adaptive
        if r.arrived_at_s is not None and r.recognised_at_s is not None
    ]
    from_seated = [
        r.recognised_at_s - r.sat_at_s for r in adaptive if r.sat_at_s is not None and r.recognised_at_s is not None
    ]
    settle = [r.measures["settle_time_s"] for r in adaptive]
    settle_switch = [r.settle_after_switch_s for r in adaptive]
    sim_s = sum(r.sim_s for r in results)
    # each trial's first cycle is left out: in a fresh process it loads the compiled kernels (up to 0.2 s)
    cycle = np.concatenate([r.cycle_ms[1:] for r in results]) if results else np.zeros(0)
    return {
        "scenarios": table_ii(results),
        "collisions": int(sum(r.measures["collisions"] for r in results)),
        "trials": len(results),
        "outcomes": outcomes,
        "follow_distance_m_median": _median([r.follow_distance_m for r in results]),
        "follow_distance_steady_m_median": _median([r.follow_distance_steady_m for r in results]),
        "recognition_latency_s_median": _median(latencies),
        "recognition_latency_from_seated_s_median": _median(from_seated),
        "settle_time_s_median_with": _median(settle),
        "settle_time_s_max_with": _max(settle),
        "settle_after_switch_s_median_with": _median(settle_switch),
        "settle_after_switch_s_max_with": _max(settle_switch),
        "pipeline_cycle_ms_median": float(np.median(cycle)) if cycle.size else None,
        "pipeline_cycle_ms_p99": float(np.percentile(cycle, 99)) if cycle.size else None,
        "pipeline_cycle_ms_max": float(cycle.max()) if cycle.size else None,
        # cycles that overran one 40 Hz frame (25 ms): the command came a frame late
        "pipeline_cycles_over_25ms": float(np.mean(cycle > 25.0)) if cycle.size else None,
        "realtime_factor": sim_s / max(sum(r.wall_s for r in results), 1e-9),
        "wall_s": wall_s,
        "jobs": jobs,
    }


def run_attending_experiment(
    cfg: ExperimentConfig,
    jobs: int = 1,
    scenario_paths: Sequence[Path] | None = None,
    progress: Callable[[int, int, TrialResult], None] | None = None,
    record_dir: Path | None = None,
) -> tuple[dict[str, Any], list[TrialResult]]:
    """Run the whole design; the summary JSON and every trial's result (recorded as MCAP into ``record_dir``)."""
    paths = list(scenario_paths) if scenario_paths is not None else shipped_scenarios()
    start = time.perf_counter()
    results = run_trials(paths, cfg, jobs, progress, record_dir)
    return summarise(results, time.perf_counter() - start, jobs), results
