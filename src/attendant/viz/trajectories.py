"""Fig. 9-style pictures of attending trials: robot, target and other people, the waiting position, contacts.

One column per trial (e.g. with and without adaptation). On top, the whole map; below it a
zoom on the seat the target sat on (the same window in every column, so that the columns
compare) with time marks along the paths; and, when a trial has a contact away from the
seat, a third row zoomed on it. Every contact of the robot is marked where it happened
(the robot's position, joined to the person's), by whose fault
(:func:`~attendant.experiments.trial.contact_event`), with arrows for who was moving, and
listed under the zoom. One legend for the whole figure sits below the panels, clear of the
titles and the axis labels. The drawing of each panel is in :mod:`attendant.viz.trial_marks`.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from attendant.experiments.attending_metrics import MetricsConfig
from attendant.experiments.trial import TrialResult
from attendant.types import FloatArray
from attendant.viz.topdown import ROBOT_COLOUR, draw_map
from attendant.viz.trial_marks import (
    Window,
    contact_caption,
    contact_person_xy,
    draw_contacts,
    draw_ends,
    draw_paths,
    index_at,
    time_marks,
)
from attendant.world.scenario import Scenario

ZOOM_HALF_M = 1.5
"""Half the side of the zoom on the seat (m), before it grows to take in the end positions."""

ZOOM_MAX_HALF_M = 2.5
"""The seat zoom never grows past this half side (m): it stays a zoom."""

CONTACT_HALF_M = 1.25
"""Half the side of the zoom on a contact away from the seat (m)."""

MAP_MARGIN_M = 0.3
"""The overview leaves out this much of the map's border (m): the outer wall's far side."""


def _focus(scenario: Scenario, trial: TrialResult) -> tuple[FloatArray, bool]:
    """What the seat zoom frames, ``(N, 2)`` points, and whether it is a seat.

    The footprint of the seat of the target's last sitting; for a target that never sat,
    where they ended.
    """
    seats = {s.seat_id: s for s in scenario.seats}
    for entry in reversed(trial.sittings):
        seat = seats.get(entry.get("seat_id") or "")
        if seat is not None:
            return seat.corners_xy(), True
    return trial.log.target_xy_m[-1:], False


def _fit(view: Window, cx: float, cy: float, half_w: float, half_h: float) -> Window:
    """The box ``2 half_w`` by ``2 half_h`` centred on ``(cx, cy)``, slid (and cut) to stay inside ``view``."""
    w, h = min(2 * half_w, view.x1 - view.x0), min(2 * half_h, view.y1 - view.y0)
    x0 = float(np.clip(cx - w / 2, view.x0, view.x1 - w))
    y0 = float(np.clip(cy - h / 2, view.y0, view.y1 - h))
    return Window(x0, x0 + w, y0, y0 + h)


def map_view(scenario: Scenario) -> Window:
    """The overview: the map without its outer :data:`MAP_MARGIN_M`."""
    gx0, gx1, gy0, gy1 = scenario.grid.extent_m
    return Window(gx0 + MAP_MARGIN_M, gx1 - MAP_MARGIN_M, gy0 + MAP_MARGIN_M, gy1 - MAP_MARGIN_M)


def zoom_window(scenario: Scenario, trials: Sequence[TrialResult]) -> Window:
    """The seat window every column shares, around the seat of the first trial's last sitting.

    It frames the seat and each trial's final robot and target positions and waiting
    position (those within :data:`ZOOM_MAX_HALF_M` of the seat) with 0.5 m to spare, is at
    least ``2 ZOOM_HALF_M`` on each side, and stays inside :func:`map_view`.
    """
    focus, _ = _focus(scenario, trials[0])
    centre = focus.mean(axis=0)
    pts = [focus]
    for trial in trials:
        ends = [trial.log.robot_xy_m[-1], trial.log.target_xy_m[-1]]
        if trial.waiting_xy_m is not None:
            ends.append(np.asarray(trial.waiting_xy_m))
        pts += [p[None, :] for p in ends if float(np.abs(p - centre).max()) <= ZOOM_MAX_HALF_M]
    box = np.concatenate(pts)
    lo, hi = box.min(axis=0) - 0.5, box.max(axis=0) + 0.5
    mid, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, ZOOM_HALF_M)
    return _fit(map_view(scenario), float(mid[0]), float(mid[1]), float(half[0]), float(half[1]))


def contact_window(scenario: Scenario, trial: TrialResult, seat: Window) -> tuple[Window, int] | None:
    """A zoom on the trial's first contact outside ``seat`` and that contact's number (from 1); None if none."""
    for n, contact in enumerate(trial.contacts, start=1):
        x, y = float(contact["x_m"]), float(contact["y_m"])
        if seat.contains(x, y):
            continue
        person = contact_person_xy(trial, contact)
        cx, cy = ((x + person[0]) / 2, (y + person[1]) / 2) if person is not None else (x, y)
        return _fit(map_view(scenario), cx, cy, CONTACT_HALF_M, CONTACT_HALF_M), n
    return None


def _timing(trial: TrialResult) -> str:
    parts = []
    if trial.arrived_at_s is not None and trial.sat_at_s is not None:
        parts.append(f"target at the seat {trial.arrived_at_s:.1f} s, seated {trial.sat_at_s:.1f} s")
    if trial.recognised_at_s is not None:
        parts.append(f"Sitting recognised {trial.recognised_at_s:.1f} s")
    return "; ".join(parts)


def _detail(ax: Axes, scenario: Scenario, trial: TrialResult, window: Window, robot_radius_m: float) -> float:
    """A zoomed panel: paths, time marks, end markers, contacts with arrows; returns the marks' spacing (s)."""
    draw_map(ax, scenario, seat_labels="inside")
    draw_paths(ax, trial)
    draw_ends(ax, trial)
    draw_contacts(ax, trial, window, arrows=True)
    step = time_marks(ax, trial, window)
    ax.set_xlim(window.x0, window.x1)
    ax.set_ylim(window.y0, window.y1)
    ax.add_patch(
        Circle(
            (float(trial.log.robot_xy_m[-1, 0]), float(trial.log.robot_xy_m[-1, 1])),
            robot_radius_m,
            fill=False,
            ec=ROBOT_COLOUR,
            ls="--",
            lw=1.0,
            label="robot's footprint at the end",
        )
    )
    return step


def _aspect(window: Window) -> float:
    return (window.y1 - window.y0) / (window.x1 - window.x0)


def _captions(trial: TrialResult, width: int) -> list[str]:
    """The contacts' lines under the seat zoom, wrapped at ``width`` characters (at most four contacts)."""
    captions = [contact_caption(n, c) for n, c in enumerate(trial.contacts, start=1)]
    if len(captions) > 4:
        captions = [*captions[:3], f"and {len(captions) - 3} more (trials.json)"]
    return [line for c in captions for line in textwrap.wrap(c, width, subsequent_indent="   ")]


def trial_figure(
    scenario: Scenario,
    trials: Sequence[TrialResult],
    title: str = "",
    robot_radius_m: float = MetricsConfig().robot_radius_m,
) -> Figure:
    """The figure of :func:`plot_trials`; per trial ``K`` its axes' gids are ``overview-K``, ``zoom-K``, ``contact-K``."""
    if not trials:
        raise ValueError("plot_trials needs at least one trial")
    view = map_view(scenario)
    aspect = (view.y1 - view.y0) / (view.x1 - view.x0)
    seat = zoom_window(scenario, trials)
    away = [contact_window(scenario, t, seat) for t in trials]
    rows = 3 if any(a is not None for a in away) else 2
    col_w = 6.0 if aspect < 0.6 else 5.0
    heights = [max(aspect, 0.12), _aspect(seat)]
    if rows == 3:
        heights.append(max(_aspect(a[0]) for a in away if a is not None))
    width = round(col_w * 14)
    lines = max(len(_captions(t, width)) for t in trials)
    size = (col_w * len(trials), col_w * sum(heights) + 0.6 * rows + 1.4 + 0.18 * lines)
    fig = Figure(figsize=size, layout="constrained")
    grid = fig.add_gridspec(rows, len(trials), height_ratios=heights)
    for k, trial in enumerate(trials):
        over = fig.add_subplot(grid[0, k], gid=f"overview-{k}")
        draw_map(over, scenario, seat_labels="none")
        draw_paths(over, trial)
        draw_ends(over, trial)
        draw_contacts(over, trial, None, arrows=False)
        over.add_patch(Rectangle((seat.x0, seat.y0), seat.x1 - seat.x0, seat.y1 - seat.y0, fill=False, ls=":"))
        over.set_xlim(view.x0, view.x1)
        over.set_ylim(view.y0, view.y1)
        cond = "with adaptation" if trial.adaptive else "without (follow only)"
        n = len(trial.contacts)
        over.set_title(f"{cond}: {trial.outcome}" + (f", {n} contact{'s' * (n > 1)}" if n else ""), fontsize=11)
        near = fig.add_subplot(grid[1, k], gid=f"zoom-{k}")
        step = _detail(near, scenario, trial, seat, robot_radius_m)
        timing = _timing(trial)
        where = "the seat" if _focus(scenario, trials[0])[1] else "where the target ended"
        near.set_title(
            f"{where} (dotted box above), time marks every {step:g} s" + (f"\n{timing}" if timing else ""), fontsize=9
        )
        near.set_xlabel("\n".join(["x (m)", *_captions(trial, width)]), fontsize=9)
        if rows == 3:
            _contact_row(fig.add_subplot(grid[2, k], gid=f"contact-{k}"), scenario, trial, away[k], robot_radius_m)
    _legend(fig, arrows=any(t.contacts for t in trials))
    subject = f"subject {trials[0].subject}" if len({t.subject for t in trials}) == 1 else "subjects"
    fig.suptitle(title or f"{scenario.name}, {subject}", fontsize=12)
    return fig


def _contact_row(
    ax: Axes, scenario: Scenario, trial: TrialResult, away: tuple[Window, int] | None, robot_radius_m: float
) -> None:
    """The third row: a zoom on the first contact away from the seat, or a note that there is none."""
    if away is None:
        ax.axis("off")
        note = "no contact away from the seat" if not trial.contacts else "every contact is in the seat's zoom"
        ax.text(0.5, 0.5, note, ha="center", va="center", fontsize=9, transform=ax.transAxes)
        return
    window, n = away
    step = _detail(ax, scenario, trial, window, robot_radius_m)
    contact = trial.contacts[n - 1]
    i = index_at(trial.log.stamps_s, float(contact["t_s"]))
    x, y = trial.log.robot_xy_m[i]
    footprint = Circle((float(x), float(y)), robot_radius_m, fill=False, ec="crimson", ls=":", lw=1.0)
    footprint.set_label("robot's footprint at the contact")
    ax.add_patch(footprint)
    ax.set_title(
        f"contact {n} at {float(contact['t_s']):.1f} s, time marks every {step:g} s\n"
        f"arrows: who was moving, and where to ({contact.get('fault')}'s fault)",
        fontsize=9,
    )


def _legend(fig: Figure, arrows: bool) -> None:
    """One legend for every panel, below them (``arrows``: with the contacts' velocity arrows)."""
    handles: dict[str, Any] = {}
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    handles["time mark (numbers: s from the start)"] = Line2D(
        [], [], marker="o", ls="none", mfc="white", mec="grey", mew=1.2, ms=4.5
    )
    if arrows:
        handles["arrow: velocity at a contact (0.5 s of travel)"] = Line2D([], [], color="grey", marker=">", lw=1.8)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncols=4, fontsize=8.5, frameon=False)


def plot_trials(path: str | Path, scenario: Scenario, trials: Sequence[TrialResult], title: str = "") -> Path:
    """One column per trial (e.g. with and without adaptation): the map, the seat, contacts; returns the path."""
    out = Path(path)
    trial_figure(scenario, trials, title).savefig(out, dpi=110)
    return out
