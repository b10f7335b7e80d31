"""``attendant results summarise``: the tables and paired tests of every run in a results store.

A store (:mod:`attendant.experiments.trial_store`) holds runs: an attending experiment, a safety
benchmark's half, each point of a sweep. Per run, the trials are read back whole, in the run's
order, and summarised as the run itself summarises them
(:func:`~attendant.experiments.attending.summarise`: Table II per scenario or per ``family:split``
with the paired t-tests, outcomes, contacts ...), so the figures are the run's own. A run with
trials still missing (stopped, or still running) is summarised on those it has and marked
incomplete. :func:`text_lines` lays the summary out for a terminal.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

from attendant.experiments.attending import summarise
from attendant.experiments.trial_store import decode_row, open_store, part_name, read_rows

TIMING_KEYS = ("wall_s", "jobs")
"""Summary entries of a run's machine and engine, which a store does not know; left out."""

POINT_MEASURES = ("final_distance_error_m", "face_time_s", "social_time_s", "path_length_m")
"""The measures the text's comparison of a sweep's points shows (every one is in the JSON)."""


def _run_summary(rows: list[dict[str, Any]], trials: Path) -> dict[str, Any]:
    rows = sorted(rows, key=lambda r: int(r["trial_index"]))
    results = [decode_row(r, trials / part_name(str(r["run"]), int(r["trial_index"]))) for r in rows]
    group_of = {r["scenario"]: f"{r['family']}:{r['split']}" for r in rows if r["family"] != "shipped"}
    summary = summarise(results, sum(r.wall_s for r in results), 1, group_of or None)
    for key in TIMING_KEYS:
        summary.pop(key, None)
    first = rows[0]
    planned = int(first["run_trials"])
    return {
        "run": first["run"],
        "command": first["command"],
        "arguments": json.loads(first["arguments"]),
        "config": json.loads(first["config"]),
        "recogniser": first["recogniser"],
        "trials": len(rows),
        "planned_trials": planned,
        "complete": len(rows) == planned,
        "families": sorted({f"{r['family']}:{r['split']}" if r["split"] else r["family"] for r in rows}),
        "summary": summary,
    }


def summarise_store(store: Path) -> dict[str, Any]:
    """Every run of the store at ``store``, summarised (JSON-ready); a user error for a foreign or missing store."""
    trials = open_store(store, create=False)
    by_run: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in read_rows(trials):
        by_run[str(row["run"])].append(row)
    runs = [_run_summary(rows, trials) for rows in by_run.values()]
    runs.sort(key=lambda r: (r["command"], json.dumps(r["arguments"], sort_keys=True), r["run"]))
    meta = json.loads((store / "store.json").read_text())
    return {
        "store": str(store),
        "store_format": meta["store_format"],
        "attendant_version": meta["attendant_version"],
        "trials": sum(r["trials"] for r in runs),
        "runs": runs,
    }


def _number(value: Any) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def _table_lines(summary: dict[str, Any]) -> list[str]:
    lines = [f"  {'group':24s} {'measure':28s} {'with':>9s} {'without':>9s} {'p':>9s}"]
    for group, rows in summary["scenarios"].items():
        for measure, row in rows.items():
            lines.append(
                f"  {group:24s} {measure:28s} {_number(row.get('with')):>9s} "
                f"{_number(row.get('without')):>9s} {_number(row.get('p')):>9s}"
            )
    return lines


def _point_lines(runs: list[dict[str, Any]]) -> list[str]:
    """One line per sweep point and group: its parameters, settled trials and the with-condition means."""
    lines = ["sweep points (means with adaptation):"]
    header = f"  {'group':22s} {'settled':>9s} " + " ".join(f"{m[:22]:>22s}" for m in POINT_MEASURES) + "  parameters"
    lines.append(header)
    for run in runs:
        params = ", ".join(f"{k}={v}" for k, v in run["config"].items()) or "(defaults)"
        for group, rows in run["summary"]["scenarios"].items():
            outcomes = run["summary"].get("groups", {}).get(group, {}).get("outcomes", run["summary"]["outcomes"])
            with_o = outcomes.get("with", {})
            settled = f"{with_o.get('settled', 0)}/{sum(with_o.values())}"
            means = " ".join(f"{_number(rows.get(m, {}).get('with')):>22s}" for m in POINT_MEASURES)
            lines.append(f"  {group[:22]:22s} {settled:>9s} {means}  {params}")
    return lines


def text_lines(report: dict[str, Any]) -> list[str]:
    """The store's summary for a terminal: per run its trials, outcomes and Table II; a sweep's points compared."""
    lines = [
        f"{report['store']}: {report['trials']} trial(s) in {len(report['runs'])} run(s) "
        f"(attendant {report['attendant_version']}, store format {report['store_format']})"
    ]
    for run in report["runs"]:
        state = "complete" if run["complete"] else "INCOMPLETE"
        params = ", ".join(f"{k}={v}" for k, v in run["config"].items())
        lines.append("")
        lines.append(
            f"run {run['run']}: attendant {run['command']}, {run['trials']} of {run['planned_trials']} trials "
            f"({state}); {', '.join(run['families'])}" + (f"; {params}" if params else "")
        )
        summary = run["summary"]
        lines.append(f"  outcomes: {json.dumps(summary['outcomes'])}; collisions {summary['collisions']}")
        lines.extend(_table_lines(summary))
    sweeps = [r for r in report["runs"] if r["command"] == "sweep"]
    if sweeps:
        lines.append("")
        lines.extend(_point_lines(sweeps))
    return lines
