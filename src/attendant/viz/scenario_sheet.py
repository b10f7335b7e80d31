"""A picture of one scenario file: the map, the seats with their facing, the robot's start and every scripted path."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from attendant.scenarios.checks import walking_legs
from attendant.viz.topdown import OTHER_COLOUR, ROBOT_COLOUR, TARGET_COLOUR, draw_map
from attendant.world.scenario import PersonSpec, Scenario, Sit

ARROW_M = 0.5
"""Length of the arrows marking the facing of seats and starts (m)."""


def _draw_person(ax: Axes, scenario: Scenario, spec: PersonSpec, colour: str, label: str | None) -> None:
    """A person's start (dot and heading), walking path (solid: the target) and sittings (numbered)."""
    seats = {s.seat_id: s for s in scenario.seats}
    s = spec.start
    ax.plot(s.x_m, s.y_m, "o", color=colour, ms=6, label=label)
    ax.arrow(s.x_m, s.y_m, 0.3 * math.cos(s.yaw_rad), 0.3 * math.sin(s.yaw_rad), color=colour, width=0.02)
    for leg in walking_legs(spec, seats):
        xs, ys = zip(*leg.points_xy_m, strict=True)
        ax.plot(xs, ys, color=colour, lw=1.3, ls="-" if spec is scenario.target else "--")
        ax.plot(xs[-1], ys[-1], ".", color=colour, ms=5)
    order = 0
    for action in spec.script:
        if isinstance(action, Sit):
            order += 1
            hips = seats[action.seat_id].sitting_pose(action.offset_across_m)
            stay = "" if math.isinf(action.duration_s) else f" ({action.duration_s:g} s)"
            ax.annotate(f"sit {order}{stay}", (hips.x_m, hips.y_m), color=colour, fontsize=7, ha="center")


def plot_scenario(scenario: Scenario, path: Path) -> Path:
    """Save a PNG of ``scenario``: map, seats (arrow: the facing of a seated person), robot, people's paths."""
    x0, x1, y0, y1 = scenario.grid.extent_m
    fig = Figure(figsize=(max(5.0, min(14.0, (x1 - x0) * 0.6)), max(3.5, min(12.0, (y1 - y0) * 0.6)) + 0.8))
    ax = fig.subplots()
    draw_map(ax, scenario)
    for seat in scenario.seats:
        p = seat.pose
        ax.arrow(
            p.x_m, p.y_m, ARROW_M * math.cos(p.yaw_rad), ARROW_M * math.sin(p.yaw_rad), color="saddlebrown", width=0.03
        )
    r = scenario.robot_start
    ax.plot(r.x_m, r.y_m, "s", color=ROBOT_COLOUR, ms=8, label="robot start")
    ax.arrow(r.x_m, r.y_m, ARROW_M * math.cos(r.yaw_rad), ARROW_M * math.sin(r.yaw_rad), color=ROBOT_COLOUR, width=0.03)
    _draw_person(ax, scenario, scenario.target, TARGET_COLOUR, "target")
    for k, other in enumerate(scenario.others):
        _draw_person(ax, scenario, other, OTHER_COLOUR, "others" if k == 0 else None)
    ax.set_title(f"{scenario.name}\n{scenario.description}", fontsize=8, wrap=True)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=3, fontsize=7, frameon=False)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path
