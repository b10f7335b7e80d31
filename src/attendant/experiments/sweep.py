"""``attendant sweep``: the attending experiment at each point of a sweep, every trial kept in a results store.

Each point (:mod:`attendant.experiments.sweep_config`) is one run of the attending experiment
(both conditions, paired) with the point's parameters set, over the sweep's families (their
first ``subjects`` worlds of the split, generated into ``STORE/worlds``) or scenarios (with
``subjects`` simulated subjects each). The points run one after the other on one engine, each
trial appended to the store as it finishes; the same sweep run again skips every trial already
there, so a stopped sweep continues where it stopped. The summary is the store's
(:func:`~attendant.experiments.store_summary.summarise_store`), restricted to the sweep's runs.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from attendant.experiments.attending import ExperimentConfig, Resume, run_design
from attendant.experiments.engine import Engine
from attendant.experiments.groups import family_groups
from attendant.experiments.store_summary import summarise_store
from attendant.experiments.sweep_config import SweepConfig, apply_point
from attendant.experiments.trial_store import open_store
from attendant.progress import Progress, no_progress
from attendant.world.scenario import resolve_scenario

COMMAND = "sweep"
"""The command name a sweep's runs carry in the store."""


def _worlds(cfg: SweepConfig, store: Path) -> tuple[dict[Path, str] | None, list[Path]]:
    """The sweep's scenario groups (generated families) or scenario files (with simulated subjects)."""
    if cfg.families:
        groups: dict[Path, str] = {}
        for spec in cfg.families:
            groups.update(family_groups(spec, cfg.subjects, store / "worlds" / spec.replace(":", "_")))
        return groups, []
    return None, [resolve_scenario(name) for name in cfg.scenarios]


def _offset(steps: Progress, offset: int, sweep_total: int) -> Progress:
    """``steps`` for one point's run: its count after the points before it, out of the sweep's trials."""

    def counted(done: int, total: int, what: str = "") -> None:
        steps(offset + done, sweep_total, what)

    return counted


def sweep_cost(cfg: SweepConfig) -> dict[str, int]:
    """How many points and trials the sweep runs (each point: both conditions of every subject)."""
    per_point = 2 * cfg.subjects * (len(cfg.families) or len(cfg.scenarios))
    return {"points": len(cfg.points), "trials_per_point": per_point, "trials": per_point * len(cfg.points)}


def run_sweep(
    cfg: SweepConfig,
    store: Path,
    engine: Engine,
    steps: Progress = no_progress,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run every point of ``cfg`` on ``engine`` into the store at ``store``; the store's summary of the sweep's runs."""
    open_store(store)
    groups, paths = _worlds(cfg, store)
    design = {"points": cfg.points, "families": cfg.families, "scenarios": cfg.scenarios, "subjects": cfg.subjects}
    sweep_id = hashlib.sha256(json.dumps({**design, "seed": cfg.seed}).encode()).hexdigest()[:12]
    base = ExperimentConfig(subjects=cfg.subjects, seed=cfg.seed)
    cost = sweep_cost(cfg)
    resumed = ran = 0
    for k, point in enumerate(cfg.points):
        exp = apply_point(base, point)
        arguments = {
            "sweep": sweep_id,
            "point": point,
            "families": list(cfg.families),
            "scenarios": list(cfg.scenarios),
            "subjects": cfg.subjects,
            "seed": cfg.seed,
        }
        resume = Resume(store, COMMAND, arguments, store=store, config=point)
        if note is not None:
            params = ", ".join(f"{name}={value}" for name, value in point.items())
            note(f"point {k + 1} of {len(cfg.points)}: {params}")

        counted = _offset(steps, k * cost["trials_per_point"], cost["trials"])
        run = run_design(paths, exp, 1, None, None, groups, resume, counted, note, engine=engine)
        resumed += run.resumed
        ran += len(run.results) - run.resumed
    report = summarise_store(store)
    report["runs"] = [r for r in report["runs"] if r["command"] == COMMAND and r["arguments"].get("sweep") == sweep_id]
    report["sweep"] = {"file": str(cfg.path), "kind": cfg.kind, "parameters": list(cfg.parameters), **cost}
    report["resumed_trials"] = resumed
    report["trials_run"] = ran
    report["trials"] = sum(r["trials"] for r in report["runs"])
    return report
