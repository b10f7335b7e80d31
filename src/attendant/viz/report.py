"""The report folder of an attending run: Markdown tables, trajectory plots, score maps, JSON."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from attendant.experiments.attending_metrics import BY_CONSTRUCTION, MEASURES, measure_definitions
from attendant.experiments.trial import OUTCOMES, TrialResult
from attendant.viz.outcomes import contacts_by_fault, plot_outcomes
from attendant.viz.score_maps import plot_score_maps
from attendant.viz.trajectories import plot_trials
from attendant.viz.trial_marks import contact_caption
from attendant.world.scenario import Scenario


def _signed_s(value: Any) -> str:
    """``"1.2 s after"`` / ``"0.3 s before"`` for a latency in s (``–`` when undefined)."""
    if not isinstance(value, float) or not math.isfinite(value):
        return "– s relative to when"
    if value == 0.0:
        return "0 s after"
    return f"{_fmt(abs(value))} s {'after' if value > 0 else 'before'}"


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "–"
        if value != 0 and (abs(value) < 1e-3 or abs(value) >= 1e4):
            return f"{value:.2e}"
        return f"{value:.{digits}g}"
    return str(value)


def table_markdown(table: dict[str, dict[str, dict[str, Any]]]) -> str:
    """Table II per scenario: measure, question, better, with, without, diff mean/var, t, p."""
    lines: list[str] = []
    for name, rows in table.items():
        any_row = next(iter(rows.values()))
        lines += [
            f"### {name}",
            "",
            f"| question | measure | better | with | without | diff mean | diff var | t({int(any_row['n']) - 1}) | p |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for measure, row in rows.items():
            lines.append(
                f"| {row['question']} | `{measure}` | {row['better']} | {_fmt(row['with'])} | {_fmt(row['without'])} "
                f"| {_fmt(row['diff_mean'])} | {_fmt(row['diff_var'])} | {_fmt(row['t'])} | {_fmt(row['p'])} |"
            )
        lines.append("")
    return "\n".join(lines)


TRIAL_COLUMNS = (
    "intimate_time_s",
    "face_time_s",
    "final_distance_error_m",
    "final_bearing_error_deg",
    "screen_in_reach",
    "min_distance_to_others_m",
    "social_time_s",
    "min_clearance_m",
    "collisions",
    "path_length_m",
    "settle_time_s",
)


def trials_markdown(results: Sequence[TrialResult]) -> str:
    """One row per trial: scenario, subject, condition, outcome and the main measures."""
    head = "| scenario | subject | condition | outcome | " + " | ".join(f"`{c}`" for c in TRIAL_COLUMNS) + " |"
    lines = [head, "|" + " --- |" * (4 + len(TRIAL_COLUMNS))]
    for r in results:
        cells = [r.scenario, str(r.subject), "with" if r.adaptive else "without", r.outcome]
        cells += [_fmt(r.measures[c]) for c in TRIAL_COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


PLOTS_PER_GROUP = 3
"""Scenarios of each family and split whose trajectories a report draws (all are in the tables), those with a contact first."""


def groups_markdown(groups: dict[str, dict[str, Any]], results: Sequence[TrialResult] = ()) -> str:
    """Per family and split: scenarios, outcome counts with / without adaptation, contacts (and by fault)."""
    faults = contacts_by_fault(groups, results)
    lines = [
        "| family | split | scenarios | outcomes with | outcomes without | contacts with / without "
        "| robot's fault with / without | a person's with / without |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, g in groups.items():
        with_, without = (
            ", ".join(f"{k} {v}" for k, v in sorted(g["outcomes"][c].items())) or "–" for c in ("with", "without")
        )
        f = faults[label]
        lines.append(
            f"| {g['family']} | {g['split'] or '–'} | {len(g['scenarios'])} | {with_} | {without} "
            f"| {g['contacts_with']} / {g['contacts_without']} | {f['with robot']} / {f['without robot']} "
            f"| {f['with person']} / {f['without person']} |"
        )
    lines.append("")
    for label, g in groups.items():
        lines.append(f"- `{label}`: " + ", ".join(f"`{n}`" for n in g["scenarios"]))
    return "\n".join(lines)


def _plotted(
    summary: dict[str, Any], scenarios: dict[str, Scenario], results: Sequence[TrialResult] = ()
) -> dict[str, Scenario]:
    """The scenarios whose trajectories are drawn: all, or the first few of each group, those with contacts first."""
    if not summary.get("groups"):
        return scenarios
    touched = {r.scenario for r in results if r.contacts}
    keep = {
        n
        for g in summary["groups"].values()
        for n in sorted(g["scenarios"], key=lambda n: n not in touched)[:PLOTS_PER_GROUP]
    }
    return {n: sc for n, sc in scenarios.items() if n in keep}


def write_report(
    folder: Path,
    title: str,
    summary: dict[str, Any],
    results: Sequence[TrialResult],
    scenarios: dict[str, Scenario],
    intro: str = "",
) -> Path:
    """Write ``folder/report.md``, ``summary.json``, ``trials.json`` and the pictures; return the report path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False))
    (folder / "trials.json").write_text(json.dumps([r.summary() for r in results], indent=2, allow_nan=False))
    lines = [f"# {title}", ""]
    if intro:
        lines += [intro, ""]
    lines += [
        f"- trials: {summary['trials']}; collisions: {summary['collisions']}",
        f"- outcomes: {json.dumps(summary['outcomes'])}",
        f"- median follow distance while the target walked: {_fmt(summary['follow_distance_m_median'])} m "
        f"({_fmt(summary['follow_distance_steady_m_median'])} m from 3 s after they set off)",
        f"- median recognition latency: {_signed_s(summary['recognition_latency_s_median'])} the target arrived at "
        "the seat (the end of their walk, before they turn and lower themselves), "
        f"{_signed_s(summary['recognition_latency_from_seated_s_median'])} the hips reached it (seated)",
        f"- time to settle with adaptation (the robot at rest at its waiting position): median "
        f"{_fmt(summary['settle_time_s_median_with'])} s, longest {_fmt(summary['settle_time_s_max_with'])} s "
        f"after the target was seated; median {_fmt(summary['settle_after_switch_s_median_with'])} s, longest "
        f"{_fmt(summary['settle_after_switch_s_max_with'])} s after the attendant's switch to Sitting (which "
        "comes before the seating: the approach to the seat is recognised)",
        f"- attendant cycle: median {_fmt(summary['pipeline_cycle_ms_median'])} ms, 99th percentile "
        f"{_fmt(summary['pipeline_cycle_ms_p99'])} ms, longest {_fmt(summary['pipeline_cycle_ms_max'])} ms; "
        f"share of cycles over one 40 Hz frame (25 ms): {_fmt(summary['pipeline_cycles_over_25ms'])} (each "
        "trial's first cycle left out: in a fresh process it loads the compiled kernels; the first run after "
        "installing also compiles them, a few seconds that are cached on disk: its times are not representative)",
        f"- closed-loop real-time factor {_fmt(summary['realtime_factor'])}: simulated time over the trials' own wall "
        f"time, with {summary.get('jobs', 1)} trial(s) running at a time (each shares the machine with the others); "
        f"the trials took {_fmt(summary['wall_s'])} s",
        "",
        "Outcomes: " + "; ".join(f"`{k}`: {v}" for k, v in OUTCOMES.items()) + ".",
        "",
        "Measures, from the simulator's ground truth, centre to centre. The target's position is where the "
        "scanners see them, between the legs, as the attendant tracks them: for a seated person about 0.45 m "
        "in front of the hips (0.5 m from it at 45 deg is about 0.9 m from the hips), the reference the "
        "paper's leg tracker gives too.",
        "",
    ]
    definitions = measure_definitions()
    lines += [
        f"- `{k}` ({q}, {better} is better): {definitions[k]}"
        + (f" (**by construction**: {BY_CONSTRUCTION[k]})" if k in BY_CONSTRUCTION else "")
        for k, (q, better) in MEASURES.items()
    ]
    lines += [""]
    if summary.get("groups"):
        bars = plot_outcomes(folder / "outcomes.png", summary["groups"], results)
        lines += [
            "## Groups: outcomes per family and split",
            "",
            groups_markdown(summary["groups"], results),
            "",
            f"![outcomes per family and split]({bars.name})",
            "",
        ]
    if summary.get("scenarios"):
        lines += [
            "## Table II analogue (paired t-tests, with vs without adaptation)",
            "",
            table_markdown(summary["scenarios"]),
        ]
    lines += ["## Trials", "", trials_markdown(results), "", "## Trajectories and waiting positions", ""]
    for name, scenario in _plotted(summary, scenarios, results).items():
        mine = [r for r in results if r.scenario == name]
        if not mine:
            continue
        chosen = sorted((r for r in mine if r.subject == min(x.subject for x in mine)), key=lambda r: not r.adaptive)
        pic = plot_trials(folder / f"trajectories_{name}.png", scenario, chosen)
        lines += [f"### {name}", "", scenario.description, "", f"![{name} trajectories]({pic.name})", ""]
        contacts = [
            f"- {'with adaptation' if r.adaptive else 'following only'}, contact {contact_caption(n, c)}"
            for r in chosen
            for n, c in enumerate(r.contacts, start=1)
        ]
        if contacts:
            lines += [*contacts, ""]
        for r in chosen:
            if r.waiting is not None and r.waiting_scene is not None:
                target, others, robot = r.waiting_scene
                maps = plot_score_maps(
                    folder / f"score_maps_{name}.png",
                    r.waiting,
                    scenario.grid,
                    scenario.seats,
                    target,
                    others,
                    robot,
                    title=f"{name}: waiting position score maps (Fig. 6)",
                )
                lines += [f"![{name} score maps]({maps.name})", "", f"Waiting position: {r.waiting.reason}", ""]
    path = folder / "report.md"
    path.write_text("\n".join(lines))
    return path
