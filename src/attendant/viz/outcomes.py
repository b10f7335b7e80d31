"""Outcome counts per family and split, with and without adaptation, and the contacts by fault.

One pair of horizontal bars per group (``family:split``, as
:func:`~attendant.experiments.attending.group_summary` names them): the trials with
adaptation and those following only, each bar cut into the outcomes of
:data:`~attendant.experiments.trial.OUTCOMES` with their counts, and beside it the contacts
the robot caused and those where a person walked into it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from attendant.experiments.trial import OUTCOMES, TrialResult

OUTCOME_COLOURS = {
    "settled": "tab:green",
    "collision": "crimson",
    "target_never_sat": "lightgrey",
    "not_recognised": "tab:purple",
    "no_waiting_position": "tab:brown",
    "target_lost": "black",
    "not_settled": "gold",
}
"""One colour per outcome of :data:`~attendant.experiments.trial.OUTCOMES`."""


def contacts_by_fault(groups: dict[str, dict[str, Any]], results: Sequence[TrialResult]) -> dict[str, dict[str, int]]:
    """Per group and condition (``with`` / ``without``): contacts the robot caused and those a person did.

    Keys ``"{condition} robot"`` and ``"{condition} person"``; a group's trials are those of
    the scenarios it lists.
    """
    label_of = {name: label for label, g in groups.items() for name in g["scenarios"]}
    out = {label: {f"{c} {f}": 0 for c in ("with", "without") for f in ("robot", "person")} for label in groups}
    for r in results:
        label = label_of.get(r.scenario)
        if label is None:
            continue
        cond = "with" if r.adaptive else "without"
        for contact in r.contacts:
            out[label][f"{cond} {'robot' if contact.get('fault') == 'robot' else 'person'}"] += 1
    return out


def outcomes_figure(groups: dict[str, dict[str, Any]], results: Sequence[TrialResult] = ()) -> Figure:
    """The figure of :func:`plot_outcomes`: bars with gid ``GROUP|CONDITION|OUTCOME``, of width the count."""
    labels = list(groups)
    faults = contacts_by_fault(groups, results)
    fig = Figure(figsize=(10.0, 1.6 + 0.9 * len(labels)), layout="constrained")
    ax = fig.add_subplot()
    ticks, names = [], []
    seen: set[str] = set()
    widest = 1
    for row, label in enumerate(labels):
        g = groups[label]
        for k, cond in enumerate(("with", "without")):
            y = -(row * 2.6 + k)
            ticks.append(y)
            names.append(f"{label}  {'with adaptation' if cond == 'with' else 'following only'}")
            left = 0
            counts = g["outcomes"][cond]
            for outcome in [o for o in OUTCOMES if o in counts] + sorted(set(counts) - set(OUTCOMES)):
                n = int(counts[outcome])
                colour = OUTCOME_COLOURS.get(outcome, "tab:grey")
                ax.barh(y, n, left=left, color=colour, edgecolor="white", height=0.8, gid=f"{label}|{cond}|{outcome}")
                dark = colour in ("crimson", "black", "tab:purple", "tab:brown", "tab:green")
                ax.text(left + n / 2, y, str(n), ha="center", va="center", fontsize=9, color="white" if dark else "k")
                left += n
                seen.add(outcome)
            widest = max(widest, left)
            robot, person = faults[label][f"{cond} robot"], faults[label][f"{cond} person"]
            total = int(g.get(f"contacts_{cond}", robot + person))
            note = f"{total} contact{'s' * (total != 1)}: {robot} the robot's fault, {person} a person's"
            ax.text(left + 0.2, y, note if total else "no contact", va="center", fontsize=8.5)
    ax.set_yticks(ticks, names, fontsize=9)
    ax.set_xlim(0, widest * 1.6)
    ax.set_xlabel("trials")
    ax.spines[["top", "right"]].set_visible(False)
    handles = [Patch(color=OUTCOME_COLOURS.get(o, "tab:grey"), label=o) for o in OUTCOMES if o in seen]
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4), fontsize=9, frameon=False)
    fig.suptitle("Outcomes per family and split", fontsize=12)
    return fig


def plot_outcomes(path: str | Path, groups: dict[str, dict[str, Any]], results: Sequence[TrialResult] = ()) -> Path:
    """Save the outcome bars of every group of ``groups`` (a summary's ``groups``); returns the path."""
    out = Path(path)
    outcomes_figure(groups, results).savefig(out, dpi=110)
    return out
