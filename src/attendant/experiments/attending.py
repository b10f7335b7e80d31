"""The paper's attending experiment (Sec. IV-B, IV-C, Table II) over simulated subjects.

Four scenarios x ``subjects`` simulated subjects x two conditions: ``with`` (the adaptive
attendant) and ``without`` (follow-only, the paper's comparison). Each subject is the
same seeded person in both conditions, so the conditions are compared pairwise with
paired t-tests (``t(n-1)``, two-sided) per scenario and measure, laid out like Table II.
Trials run in parallel processes (``jobs``), or on any
:class:`~attendant.experiments.engine.Engine` (a Dask cluster). The adaptive attendant recognises with the
recogniser ``ExperimentConfig.recogniser`` names (:data:`~attendant.recognition.recognisers.RECOGNISERS`:
the model and the state-machine thresholds it was chosen with).
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cache, partial
from pathlib import Path
from typing import Any

import numpy as np

from attendant import __version__
from attendant.experiments.attending_metrics import BY_CONSTRUCTION, MEASURES
from attendant.experiments.engine import Engine, ProcessPool
from attendant.experiments.paired_stats import paired_table_row
from attendant.experiments.results_file import ResultsFile
from attendant.experiments.standing import stand_up_summary
from attendant.experiments.subjects import SubjectConfig, make_subjects
from attendant.experiments.trial import TrialConfig, TrialRecording, TrialResult, run_trial
from attendant.experiments.trial_store import StoreRun, TrialPlace
from attendant.experiments.warmup import WarmUp, warm_up
from attendant.progress import Progress, no_progress
from attendant.recognition.online import WindowModel
from attendant.recognition.recognisers import DEFAULT_RECOGNISER, RecogniserChoice, recogniser_choice
from attendant.world.scenario import Scenario, load_scenario, shipped_scenarios


@dataclass(frozen=True)
class ExperimentConfig:
    """The design: subjects per scenario, the base seed, how trials and subjects are made, and the recogniser.

    ``recogniser``: the name of the adaptive attendant's window model
    (:data:`~attendant.recognition.recognisers.RECOGNISERS`); its thresholds replace those of
    ``trial.attendant.state_machine`` in every trial (:meth:`trial_config`).
    """

    subjects: int = 15
    seed: int = 0
    trial: TrialConfig = field(default_factory=TrialConfig)
    subject: SubjectConfig = field(default_factory=SubjectConfig)
    recogniser: str = DEFAULT_RECOGNISER

    def __post_init__(self) -> None:
        if self.subjects < 1:
            raise ValueError(f"subjects must be >= 1, got {self.subjects}")
        recogniser_choice(self.recogniser)  # ValueError naming the known ones

    @property
    def choice(self) -> RecogniserChoice:
        """The recogniser :attr:`recogniser` names."""
        return recogniser_choice(self.recogniser)

    def trial_config(self) -> TrialConfig:
        """:attr:`trial` with the recogniser's thresholds in the attendant's state machine: what each trial runs."""
        att = self.trial.attendant
        machine = self.choice.state_machine(att.state_machine)
        if machine is att.state_machine:
            return self.trial
        return replace(self.trial, attendant=replace(att, state_machine=machine))


@dataclass(frozen=True)
class Recordings:
    """Record every trial into ``folder`` (one recording per trial, named by scenario, subject and condition).

    ``open``: what writes one (``attendant.io.trial_recording.open_trial_recording`` for rosbag2 / MCAP);
    a module-level function, so that it reaches worker processes.
    """

    folder: Path
    open: TrialRecording


@dataclass(frozen=True)
class _Job:
    scenario_path: str
    subject: int
    seed: int
    adaptive: bool
    scenario: Scenario
    record: Path | None = None
    open_recording: TrialRecording | None = None


@cache
def _model(name: str) -> WindowModel:
    """The recogniser's model, read once per process (and inherited by forked workers)."""
    return recogniser_choice(name).load()


def _run_job(args: tuple[_Job, TrialConfig, str]) -> TrialResult:
    job, cfg, recogniser = args
    model = _model(recogniser) if job.adaptive else None
    return run_trial(job.scenario, job.seed, job.adaptive, model, cfg, job.subject, job.record, job.open_recording)


def _jobs(paths: Sequence[Path], cfg: ExperimentConfig, rec: Recordings | None) -> list[_Job]:
    jobs: list[_Job] = []
    for k, path in enumerate(paths):
        base = load_scenario(path)
        for subject in make_subjects(base, cfg.subjects, cfg.seed * 1000 + k, cfg.subject):
            for adaptive in (True, False):
                cond = "with" if adaptive else "without"
                where = None if rec is None else rec.folder / f"{base.name}_s{subject.index:02d}_{cond}"
                opener = None if rec is None else rec.open
                jobs.append(_Job(str(path), subject.index, subject.seed, adaptive, subject.scenario, where, opener))
    return jobs


def _group_jobs(groups: dict[Path, str], cfg: ExperimentConfig, rec: Recordings | None) -> list[_Job]:
    """One subject per scenario file, run as it is: subject ``k`` is the ``k``-th file of its group."""
    jobs: list[_Job] = []
    index: dict[str, int] = {}
    for path, label in groups.items():
        scenario = load_scenario(path)
        k = index[label] = index.get(label, -1) + 1
        seed = int(np.random.SeedSequence([cfg.seed, k]).generate_state(1)[0])  # the episode's, per subject
        for adaptive in (True, False):
            cond = "with" if adaptive else "without"
            where = None if rec is None else rec.folder / f"{scenario.name}_{cond}"
            jobs.append(_Job(str(path), k, seed, adaptive, scenario, where, None if rec is None else rec.open))
    return jobs


@dataclass(frozen=True)
class Resume:
    """Keep each finished trial in the results file ``path`` and take the trials already there.

    ``command`` (``"experiment attending"``) and ``arguments`` (the command line's, JSON-ready)
    go into the file's header beside the attendant's version and a digest of the design; a
    file of another command, version, arguments or design is refused
    (:class:`~attendant.experiments.results_file.ResultsFile`).

    With ``store`` (a results store folder, :mod:`~attendant.experiments.trial_store`), the
    trials are kept there instead, one Parquet row each, under a run named by the command, the
    arguments and the design; ``config`` (parameter name -> value, a sweep's point) goes into
    each row.
    """

    path: Path
    command: str
    arguments: dict[str, Any]
    store: Path | None = None
    config: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class TrialRun:
    """Every trial of a design in its fixed order, and how the run went.

    Attributes:
        results: one per trial. resumed: how many were read from the results file.
        wall_s: wall time of the trials run now (s), the warm-up excluded.
        warm_up: the warm-up before them (None when none ran).
    """

    results: list[TrialResult]
    resumed: int
    wall_s: float
    warm_up: WarmUp | None


def _file_digest(path: Path, h: Any) -> None:
    h.update(path.name.encode())
    h.update(path.read_bytes() if path.is_file() else b"")


def design_digest(planned: Sequence[_Job], cfg: ExperimentConfig) -> str:
    """A digest of everything that decides the trials: order, seeds, scenario and map files, models, configuration."""
    from attendant.perception.detector import default_model_path as detector_model

    h = hashlib.sha256(repr(cfg).encode())
    files: set[Path] = {detector_model(), cfg.choice.path}
    for job in planned:
        h.update(f"{job.scenario.name}|{job.subject}|{job.seed}|{job.adaptive}|{job.record is not None};".encode())
        files |= {Path(job.scenario_path), job.scenario.map_path}
    for path in sorted(files, key=str):
        _file_digest(path, h)
    return h.hexdigest()


def _warm_worker(cfg: TrialConfig, recogniser: str) -> None:
    """A worker's set-up on an engine that does not fork this process: the model read, the kernels warmed up."""
    warm_up(cfg, None, _model(recogniser))


def _places(planned: Sequence[_Job], groups: dict[Path, str] | None) -> list[TrialPlace]:
    """Each trial's family, split and episode seed for the store (``shipped`` for the simulated subjects' scenarios)."""
    labels = {} if groups is None else {str(p): label for p, label in groups.items()}
    places: list[TrialPlace] = []
    for i, job in enumerate(planned):
        family, _, split = labels.get(job.scenario_path, "shipped").partition(":")
        places.append(TrialPlace(i, family, split or None, job.seed))
    return places


def _run_job_at(item: tuple[int, _Job, TrialConfig, str]) -> tuple[int, TrialResult]:
    index, job, cfg, recogniser = item
    return index, _run_job((job, cfg, recogniser))


def run_design(
    paths: Sequence[Path],
    cfg: ExperimentConfig,
    jobs: int = 1,
    progress: Callable[[int, int, TrialResult], None] | None = None,
    recordings: Recordings | None = None,
    groups: dict[Path, str] | None = None,
    resume: Resume | None = None,
    steps: Progress = no_progress,
    note: Callable[[str], None] | None = None,
    warm: bool = True,
    engine: Engine | None = None,
) -> TrialRun:
    """Every trial of the design, in a fixed order whatever ``jobs`` is; recorded as ``recordings`` says.

    With ``groups`` (scenario file -> group label, e.g. ``bench:test``), ``paths`` is not used:
    each file is one subject of its group, run as it is in both conditions. With ``resume``,
    each finished trial is appended to its results file and the trials already there are not
    run again. ``warm``: first warm up the compiled kernels (:func:`~attendant.experiments.warmup.warm_up`,
    telling ``note``), so that no trial's times include compiling. ``progress`` hears each
    finished trial (done, total, result) and ``steps`` the count (first with the resumed ones).
    Trials run in ``jobs`` processes (or on ``engine`` when given) in any order, and are put back
    in the design's order.
    """
    if recordings is not None:
        recordings.folder.mkdir(parents=True, exist_ok=True)
    planned = _jobs(paths, cfg, recordings) if groups is None else _group_jobs(groups, cfg, recordings)
    keys = [[job.scenario.name, job.subject, "with" if job.adaptive else "without"] for job in planned]
    done: dict[int, TrialResult] = {}
    store: ResultsFile | StoreRun | None = None
    runner: Engine = engine if engine is not None else ProcessPool(max(jobs, 1))
    if resume is not None:
        header = {
            "command": resume.command,
            "version": __version__,
            "arguments": resume.arguments,
            "design": design_digest(planned, cfg),
            "trials": len(planned),
        }
        if resume.store is not None:
            header["recogniser"] = cfg.recogniser
            store = StoreRun(resume.store, header, _places(planned, groups), keys, resume.config)
        else:
            store = ResultsFile(resume.path, header, keys)
        done = dict(store.done)
        if done and note is not None:
            where = resume.path if resume.store is None else resume.store
            note(f"resuming: {len(done)} of {len(planned)} trials already in {where}")
    try:
        trial_cfg = cfg.trial_config()
        todo = [(i, job, trial_cfg, cfg.recogniser) for i, job in enumerate(planned) if i not in done]
        warmed = None
        if runner.inherits:
            # loaded once, before the fork and outside the trials' times
            model = _model(cfg.recogniser) if todo else None
            warmed = warm_up(trial_cfg, note, model) if warm and todo else None
        elif todo:  # each worker reads the model and warms up once, before its first trial
            if warm and note is not None:
                note(
                    f"warming up the workers of {runner.description} (each once: the model and the compiled kernels) ..."
                )
            setup = partial(_warm_worker, trial_cfg, cfg.recogniser) if warm else partial(_model, cfg.recogniser)
            runner.prepare(setup, hashlib.sha256(repr((trial_cfg, cfg.recogniser, warm)).encode()).hexdigest()[:16])
        resumed = len(done)
        steps(resumed, len(planned), "")
        start = time.perf_counter()

        def finished(index: int, result: TrialResult) -> None:
            if store is not None:
                store.append(index, result)
            done[index] = result
            if progress is not None:
                progress(len(done), len(planned), result)
            cond = "with" if result.adaptive else "without"
            steps(len(done), len(planned), f"{result.scenario} subject {result.subject} {cond}")

        for index, result in runner.map_unordered(_run_job_at, todo):
            if index not in done:  # a trial run twice (its first worker lost after finishing it) counts once
                finished(index, result)
        wall = time.perf_counter() - start
    finally:
        if store is not None:
            store.close()
    return TrialRun([done[i] for i in range(len(planned))], resumed, wall, warmed)


def run_trials(
    paths: Sequence[Path],
    cfg: ExperimentConfig,
    jobs: int = 1,
    progress: Callable[[int, int, TrialResult], None] | None = None,
    recordings: Recordings | None = None,
    groups: dict[Path, str] | None = None,
) -> list[TrialResult]:
    """Every trial of the design in its fixed order (:func:`run_design` without a results file)."""
    return run_design(paths, cfg, jobs, progress, recordings, groups).results


def table_ii(
    results: Sequence[TrialResult], group_of: dict[str, str] | None = None
) -> dict[str, dict[str, dict[str, Any]]]:
    """Per scenario (or per group of ``group_of``: scenario name -> label) and measure: Table II's row."""
    label = (lambda r: r.scenario) if group_of is None else (lambda r: group_of[r.scenario])
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name in sorted({label(r) for r in results}):
        by_subject: dict[bool, dict[int, TrialResult]] = {True: {}, False: {}}
        for r in results:
            if label(r) == name:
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


def _outcomes(results: Sequence[TrialResult]) -> dict[str, dict[str, int]]:
    outcomes: dict[str, dict[str, int]] = {"with": {}, "without": {}}
    for r in results:
        cond = outcomes["with" if r.adaptive else "without"]
        cond[r.outcome] = cond.get(r.outcome, 0) + 1
    return outcomes


def sittings_summary(results: Sequence[TrialResult]) -> dict[str, int]:
    """How often the adaptive attendant entered Sitting, and how often falsely (:func:`~attendant.experiments.trial.recognised_sittings`).

    ``false``: entries while the target was not sitting down on that seat; ``false_on_another_seat``:
    those of them while the target sat on another seat; ``trials_with_false``: trials with any.
    """
    adaptive = [r for r in results if r.adaptive]
    entries = [e for r in adaptive for e in r.recognised_sittings]
    return {
        "entered": len(entries),
        "false": sum(bool(e["false"]) for e in entries),
        "false_on_another_seat": sum(bool(e["false"]) and e["target_seat_id"] is not None for e in entries),
        "trials_with_false": sum(r.false_sittings > 0 for r in adaptive),
    }


def group_summary(results: Sequence[TrialResult], group_of: dict[str, str]) -> dict[str, dict[str, Any]]:
    """Per group (``family:split``): its scenarios, outcome counts per condition, contacts and false sittings."""
    out: dict[str, dict[str, Any]] = {}
    for label in sorted(set(group_of.values())):
        mine = [r for r in results if group_of[r.scenario] == label]
        family, _, split = label.partition(":")
        out[label] = {
            "family": family,
            "split": split or None,
            "scenarios": sorted({r.scenario for r in mine}),
            "trials": len(mine),
            "outcomes": _outcomes(mine),
            "contacts_with": sum(len(r.contacts) for r in mine if r.adaptive),
            "contacts_without": sum(len(r.contacts) for r in mine if not r.adaptive),
            "false_sittings_with": sum(r.false_sittings for r in mine if r.adaptive),
        }
    return out


def summarise(
    results: Sequence[TrialResult], wall_s: float, jobs: int = 1, group_of: dict[str, str] | None = None
) -> dict[str, Any]:
    """The experiment's JSON: Table II per scenario, collisions, outcomes, and timing.

    ``wall_s`` is the run's wall time (s; the trials', after the warm-up of the compiled kernels) and
    ``jobs`` how many trials ran at a time;
    ``realtime_factor`` is the simulated time over the trials' own wall time, so with
    ``jobs`` above the number of free cores each trial's share of the machine lowers it.
    With ``group_of`` (scenario name -> ``family:split``), Table II is per group and
    ``groups`` gives each group's scenarios and outcome counts. ``false_sittings`` counts the
    adaptive attendant's entries into Sitting while the target was not sitting down on that seat
    (``recognised_sittings``: :func:`sittings_summary`).
    """
    outcomes = _outcomes(results)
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
    out: dict[str, Any] = {
        "scenarios": table_ii(results, group_of),
        "collisions": int(sum(r.measures["collisions"] for r in results)),
        "by_construction": dict(BY_CONSTRUCTION),
        "contacts_robot_at_fault": int(sum(r.measures.get("contacts_robot_at_fault", 0.0) for r in results)),
        "contacts_person_into_robot": int(sum(r.measures.get("contacts_person_into_robot", 0.0) for r in results)),
        "contacts_with_aware_people": int(sum(r.measures.get("contacts_with_aware_people", 0.0) for r in results)),
        "trials_with_contacts_person_into_robot": sum(
            r.measures.get("contacts_person_into_robot", 0.0) > 0 for r in results
        ),
        "trials": len(results),
        "stand_ups": stand_up_summary(results),
        "false_sittings": sum(r.false_sittings for r in adaptive),
        "recognised_sittings": sittings_summary(results),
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
    if group_of is not None:
        out["groups"] = group_summary(results, group_of)
    return out


def run_attending_experiment(
    cfg: ExperimentConfig,
    jobs: int = 1,
    scenario_paths: Sequence[Path] | None = None,
    progress: Callable[[int, int, TrialResult], None] | None = None,
    recordings: Recordings | None = None,
    groups: dict[Path, str] | None = None,
    resume: Resume | None = None,
    steps: Progress = no_progress,
    note: Callable[[str], None] | None = None,
    engine: Engine | None = None,
) -> tuple[dict[str, Any], list[TrialResult]]:
    """Run the whole design; the summary JSON and every trial's result (recorded as ``recordings`` says).

    ``groups`` (scenario file -> ``family:split``): run each file once as it is, one subject
    of its group, and summarise per group. ``resume``, ``steps``, ``note``: see :func:`run_design`;
    the summary's ``resumed_trials`` counts the trials read from the results file, and
    ``recogniser`` says which model and thresholds recognised (:meth:`RecogniserChoice.describe`).
    """
    paths = list(scenario_paths) if scenario_paths is not None else shipped_scenarios()
    run = run_design(paths, cfg, jobs, progress, recordings, groups, resume, steps, note, engine=engine)
    group_of = None if groups is None else {load_scenario(p).name: label for p, label in groups.items()}
    summary = summarise(run.results, run.wall_s, jobs if engine is None else engine.workers, group_of)
    summary["resumed_trials"] = run.resumed
    summary["recogniser"] = cfg.choice.describe(cfg.trial_config().attendant.state_machine, _model(cfg.recogniser))
    return summary, run.results
