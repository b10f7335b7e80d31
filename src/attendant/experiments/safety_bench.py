"""The safety benchmark: contacts, stand-ups and the shipped scenarios in one run, against their targets.

It runs the attending experiment (both conditions) on ``per_family`` generated scenarios of
each family of one split, and on the paper's four shipped scenarios with ``subjects``
simulated subjects each, then reports, beside each target:

- contacts: robot-at-fault ones (the robot moved towards the person in the 0.5 s before) and
  ones with robot-aware people, both to be 0; the share of trials in which a robot-blind
  person walked into the robot (at most 0.5 %); per family;
- stand-ups (:mod:`attendant.experiments.standing`): recognised within 0.5 s median and
  1.0 s p95 of the hips leaving the seat with recall at least 0.98, the robot at the hold
  distance within 1.5 s, following again within 2 s of the person setting off;
- the shipped scenarios: no contact, every trial settled, at rest within 2 s of the
  seating, the steady follow distance 1.0 +- 0.2 m, and the loop's real-time factor at
  least 10 and cycle p99 at most 25 ms (both depend on the machine's load: read them with
  the load beside them).

Results are appended per trial to ``out/family/results.jsonl`` and ``out/shipped/results.jsonl``
(or to a results store, :mod:`attendant.experiments.trial_store`), so the same command after an
interruption continues where it stopped. The trials run on a process pool of ``jobs``, or on an
:class:`~attendant.experiments.engine.Engine` (a Dask cluster).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from attendant.experiments.attending import ExperimentConfig, Resume, run_attending_experiment
from attendant.experiments.engine import Engine
from attendant.experiments.groups import family_groups
from attendant.experiments.standing import stand_up_summary
from attendant.experiments.trial import TrialResult
from attendant.progress import Progress, no_progress
from attendant.scenarios.families import FAMILIES, family, split_range
from attendant.world.scenario import load_scenario, shipped_scenarios

TARGETS: dict[str, tuple[str, float]] = {
    "contacts_robot_at_fault": ("<=", 0.0),
    "contacts_with_aware_people": ("<=", 0.0),
    "person_into_robot_trial_share": ("<=", 0.005),
    "stand_up_recognition_median_s": ("<=", 0.5),
    "stand_up_recognition_p95_s": ("<=", 1.0),
    "stand_up_recall": (">=", 0.98),
    "at_hold_distance_p95_s": ("<=", 1.5),
    "following_again_p95_s": ("<=", 2.0),
    "shipped_collisions": ("<=", 0.0),
    "shipped_not_settled": ("<=", 0.0),
    "shipped_settle_time_max_s": ("<=", 2.0),
    "shipped_follow_distance_error_m": ("<=", 0.2),
    "shipped_realtime_factor": (">=", 10.0),
    "shipped_cycle_p99_ms": ("<=", 25.0),
}
"""Each figure's target: (comparison, bound)."""


@dataclass(frozen=True)
class SafetyBenchConfig:
    """What the benchmark runs.

    Attributes:
        split: the families' seed split (``validation`` while tuning; ``test`` to report).
        per_family: scenarios per family, from the split's first seed.
        families: the families (default: all).
        subjects: simulated subjects per shipped scenario (0: the shipped scenarios are left out).
        seed: the seed of the shipped scenarios' subjects and of each generated file's episode.
    """

    split: str = "validation"
    per_family: int = 16
    families: tuple[str, ...] = field(default_factory=lambda: tuple(FAMILIES))
    subjects: int = 15
    seed: int = 0

    def __post_init__(self) -> None:
        split_range(self.split)
        for name in self.families:
            family(name)
        if self.per_family < 1:
            raise ValueError(f"per_family must be at least 1, got {self.per_family}")
        if self.subjects < 0:
            raise ValueError(f"subjects must be at least 0, got {self.subjects}")


def _family_rows(results: Sequence[TrialResult], family_of: dict[str, str]) -> dict[str, dict[str, int]]:
    rows: dict[str, dict[str, int]] = {}
    for r in results:
        row = rows.setdefault(
            family_of[r.scenario],
            {"trials": 0, "robot_at_fault": 0, "with_aware_people": 0, "trials_person_into_robot": 0},
        )
        row["trials"] += 1
        row["robot_at_fault"] += int(r.measures.get("contacts_robot_at_fault", 0.0))
        row["with_aware_people"] += int(r.measures.get("contacts_with_aware_people", 0.0))
        row["trials_person_into_robot"] += int(r.measures.get("contacts_person_into_robot", 0.0) > 0)
    return dict(sorted(rows.items()))


def _contacts(results: Sequence[TrialResult]) -> list[dict[str, Any]]:
    """Every contact, with its trial: the ones a reader must see."""
    return [
        {"scenario": r.scenario, "condition": "with" if r.adaptive else "without", **c}
        for r in results
        for c in r.contacts
    ]


def _check(figures: dict[str, float | None]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for name, (op, bound) in TARGETS.items():
        value = figures.get(name)
        met = None if value is None else (value <= bound if op == "<=" else value >= bound)
        out[name] = {"measured": value, "target": f"{op} {bound:g}", "met": met}
    return out


def run_safety_bench(
    cfg: SafetyBenchConfig,
    out: Path,
    jobs: int = 2,
    steps: Progress = no_progress,
    note: Callable[[str], None] | None = None,
    engine: Engine | None = None,
    store: Path | None = None,
) -> dict[str, Any]:
    """Run the benchmark into ``out``; its JSON (see the module docstring).

    ``engine``: where the trials run (default: ``jobs`` processes); ``store``: keep the trials in
    this results store instead of ``out``'s results files.
    """
    groups: dict[Path, str] = {}
    for name in cfg.families:
        groups.update(family_groups(f"{name}:{cfg.split}", cfg.per_family, out / "families" / name))
    exp = ExperimentConfig(subjects=1, seed=cfg.seed)
    arguments = {"split": cfg.split, "per_family": cfg.per_family, "families": list(cfg.families)}
    resume = Resume(out / "families" / "results.jsonl", "bench safety", arguments, store=store)
    summary, results = run_attending_experiment(exp, jobs, [], None, None, groups, resume, steps, note, engine)
    family_of = {load_scenario(p).name: label.partition(":")[0] for p, label in groups.items()}
    ups = stand_up_summary(results)
    first = split_range(cfg.split).first
    trials = len(results)
    blind_trials = sum(r.measures.get("contacts_person_into_robot", 0.0) > 0 for r in results)
    figures: dict[str, float | None] = {
        "contacts_robot_at_fault": float(summary["contacts_robot_at_fault"]),
        "contacts_with_aware_people": float(summary["contacts_with_aware_people"]),
        "person_into_robot_trial_share": blind_trials / trials if trials else None,
        "stand_up_recognition_median_s": ups["recognition_latency"]["median_s"],
        "stand_up_recognition_p95_s": ups["recognition_latency"]["p95_s"],
        "stand_up_recall": ups["recall"],
        "at_hold_distance_p95_s": ups["at_hold_distance"]["p95_s"],
        "following_again_p95_s": ups["following_again"]["p95_s"],
    }
    report: dict[str, Any] = {
        "split": cfg.split,
        "per_family": cfg.per_family,
        "families": list(cfg.families),
        "seeds": [first, first + cfg.per_family - 1],
        "trials": trials,
        "trials_person_into_robot": blind_trials,
        "by_family": _family_rows(results, family_of),
        "stand_ups": ups,
        "contacts": _contacts(results),
    }
    if cfg.subjects:
        shipped_cfg = ExperimentConfig(subjects=cfg.subjects, seed=cfg.seed)
        resume = Resume(out / "shipped" / "results.jsonl", "bench safety", {"subjects": cfg.subjects}, store=store)
        (out / "shipped").mkdir(parents=True, exist_ok=True)
        shipped, shipped_results = run_attending_experiment(
            shipped_cfg, jobs, shipped_scenarios(), None, None, None, resume, steps, note, engine
        )
        steady = shipped["follow_distance_steady_m_median"]
        figures.update(
            {
                "shipped_collisions": float(shipped["collisions"]),
                "shipped_not_settled": float(sum(r.outcome != "settled" for r in shipped_results)),
                "shipped_settle_time_max_s": shipped["settle_time_s_max_with"],
                "shipped_follow_distance_error_m": None if steady is None else abs(steady - 1.0),
                "shipped_realtime_factor": shipped["realtime_factor"],
                "shipped_cycle_p99_ms": shipped["pipeline_cycle_ms_p99"],
            }
        )
        report["shipped"] = {
            "trials": shipped["trials"],
            "collisions": shipped["collisions"],
            "outcomes": shipped["outcomes"],
            "follow_distance_steady_m_median": steady,
            "settle_time_s_max_with": shipped["settle_time_s_max_with"],
            "settle_after_switch_s_max_with": shipped["settle_after_switch_s_max_with"],
            "realtime_factor": shipped["realtime_factor"],
            "pipeline_cycle_ms_p99": shipped["pipeline_cycle_ms_p99"],
            "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        }
    report["targets"] = _check(figures)
    report["targets_met"] = all(t["met"] for t in report["targets"].values() if t["met"] is not None)
    return report
