"""Fig. 9-style pictures of attending trials: robot, target and other person, and the waiting position.

Colours follow the paper: orange the robot, green the target, blue the other person, red
the chosen waiting position.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure

from attendant.experiments.trial import TrialResult
from attendant.types import HumanState
from attendant.viz.topdown import OTHER_COLOUR, ROBOT_COLOUR, TARGET_COLOUR, draw_map
from attendant.world.scenario import Scenario


def plot_trials(path: str | Path, scenario: Scenario, trials: Sequence[TrialResult], title: str = "") -> Path:
    """One panel per trial (e.g. with and without adaptation) of ``scenario``; returns the path."""
    out = Path(path)
    fig = Figure(figsize=(6.5 * len(trials), 3.6), constrained_layout=True)
    axes = fig.subplots(1, len(trials), squeeze=False)[0]
    x0, x1, y0, y1 = scenario.grid.extent_m
    for ax, trial in zip(axes, trials, strict=True):
        draw_map(ax, scenario)
        log = trial.log
        ax.plot(log.target_xy_m[:, 0], log.target_xy_m[:, 1], color=TARGET_COLOUR, lw=1.5, label="target")
        ax.plot(log.robot_xy_m[:, 0], log.robot_xy_m[:, 1], color=ROBOT_COLOUR, lw=1.5, label="robot")
        for k in range(log.others_xy_m.shape[1]):
            ax.plot(*log.others_xy_m[:, k].T, color=OTHER_COLOUR, lw=1.0)
            ax.plot(*log.others_xy_m[-1, k], "o", color=OTHER_COLOUR, ms=7, label="other person" if k == 0 else None)
        ax.plot(*log.target_xy_m[-1], "o", color=TARGET_COLOUR, ms=8, label="target at the end (as tracked)")
        ax.plot(*log.robot_xy_m[-1], "o", color=ROBOT_COLOUR, ms=9, label="robot at the end")
        seated = [i for i, s in enumerate(log.target_state) if s is HumanState.SITTING]
        if seated:
            i = seated[0]
            ax.plot(*log.robot_xy_m[i], "x", color="black", ms=7, zorder=5, label="robot when the target sat")
        if trial.waiting_xy_m is not None:
            ax.plot(*trial.waiting_xy_m, "*", color="tab:red", ms=14, label="waiting position")
        cond = "with adaptation" if trial.adaptive else "without (follow only)"
        ax.set_title(f"{scenario.name}, subject {trial.subject}: {cond}\noutcome: {trial.outcome}", fontsize=9)
        ax.set_xlim(x0 + 0.3, x1 - 0.3)
        ax.set_ylim(y0 + 0.3, y1 - 0.3)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        # below the map, not on it: the corridor fills the axes
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=3, frameon=False)
    if title:
        fig.suptitle(title)
    fig.savefig(out, dpi=110)
    return out
