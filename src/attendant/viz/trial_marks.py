"""What the trajectory plots draw on one panel: paths, end markers, contacts and time marks.

Colours follow the paper: orange the robot, green the target, blue the other people, red
the chosen waiting position. Contacts are crimson when the robot moved into the person and
violet when the person walked into the robot (the ``fault`` of
:func:`~attendant.experiments.trial.contact_event`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.patches import FancyArrowPatch

from attendant.experiments.trial import TrialResult
from attendant.types import FloatArray, HumanState
from attendant.viz.topdown import OTHER_COLOUR, ROBOT_COLOUR, TARGET_COLOUR

CONTACT_STYLE = {
    "robot": ("X", "crimson", "contact: the robot moved into the person"),
    "person": ("P", "darkviolet", "contact: the person walked into the robot"),
}
"""Marker, colour and legend label of a contact, by its ``fault``."""

MARK_STEPS_S = (0.5, 1.0, 2.0, 5.0, 10.0)
"""Candidate spacings of the time marks (s); the smallest that gives at most :data:`MAX_MARKS` is used."""

MAX_MARKS = 14
"""At most this many time marks along one path in a panel."""

ARROW_COLOURS = {"robot": "#a04000", "target": "darkgreen", "other": "navy"}
"""Velocity arrows at a contact, darker than the paths they lie on."""

ARROW_S = 0.5
"""A velocity arrow at a contact reaches where its mover would be this long after (s)."""

VELOCITY_SPAN_S = 0.1
"""Velocities at a contact are the displacement over this long before it (s), from the log."""


@dataclass(frozen=True)
class Window:
    """An axis-aligned view (m): ``x0 < x1``, ``y0 < y1``."""

    x0: float
    x1: float
    y0: float
    y1: float

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether ``(x, y)`` lies inside the window shrunk by ``margin`` (m) on every side."""
        return self.x0 + margin <= x <= self.x1 - margin and self.y0 + margin <= y <= self.y1 - margin

    def inside(self, xy: FloatArray) -> np.ndarray:
        """Per row of ``xy`` ``(T, 2)``: whether it lies inside the window."""
        return (xy[:, 0] >= self.x0) & (xy[:, 0] <= self.x1) & (xy[:, 1] >= self.y0) & (xy[:, 1] <= self.y1)

    @property
    def span_m(self) -> float:
        """The longer side (m)."""
        return max(self.x1 - self.x0, self.y1 - self.y0)


def index_at(stamps_s: FloatArray, t_s: float) -> int:
    """The log row at (or just before) ``t_s``."""
    return int(np.clip(np.searchsorted(stamps_s, t_s, side="right") - 1, 0, len(stamps_s) - 1))


def _person_track(trial: TrialResult, contact: dict[str, Any]) -> FloatArray | None:
    """The ``(T, 2)`` positions of the person the robot touched (see :func:`contact_person_xy`)."""
    who = contact.get("with")
    log = trial.log
    if who is None or who == "obstacle":
        return None
    if who == "target":
        return log.target_body_xy_m if log.target_body_xy_m is not None else log.target_xy_m
    if log.others_xy_m.shape[1] == 0:
        return None
    others = log.others_xy_m[index_at(log.stamps_s, float(contact["t_s"]))]
    k = int(np.argmin(np.hypot(others[:, 0] - contact["x_m"], others[:, 1] - contact["y_m"])))
    return log.others_xy_m[:, k]


def contact_person_xy(trial: TrialResult, contact: dict[str, Any]) -> tuple[float, float] | None:
    """Where the person the robot touched stood at the contact (m), from the trial's log; None for an obstacle.

    A contact entry holds the robot's position only: this is the target's torso centre (its
    legs' midpoint when the torso was not logged) for the target, else the other person
    nearest the robot at that moment.
    """
    track = _person_track(trial, contact)
    if track is None:
        return None
    i = index_at(trial.log.stamps_s, float(contact["t_s"]))
    return float(track[i, 0]), float(track[i, 1])


def _velocity(stamps_s: FloatArray, xy: FloatArray, i: int) -> FloatArray:
    j = index_at(stamps_s, float(stamps_s[i]) - VELOCITY_SPAN_S)
    dt = float(stamps_s[i] - stamps_s[j])
    return (xy[i] - xy[j]) / dt if dt > 0 else np.zeros(2)


def _scaled(v: FloatArray, speed: Any) -> FloatArray:
    norm = float(np.hypot(*v))
    if not isinstance(speed, float) or not math.isfinite(speed) or norm < 1e-9:
        return v
    return v * (speed / norm)


def contact_velocities(trial: TrialResult, contact: dict[str, Any]) -> tuple[FloatArray, FloatArray | None]:
    """The robot's and the touched person's velocity (m/s, map frame) at the contact.

    The direction is the log's displacement over the :data:`VELOCITY_SPAN_S` before it, the
    speed the contact entry's own (``robot_speed_mps``, ``person_speed_mps``) when it has one.
    """
    log = trial.log
    i = index_at(log.stamps_s, float(contact["t_s"]))
    track = _person_track(trial, contact)
    robot = _scaled(_velocity(log.stamps_s, log.robot_xy_m, i), contact.get("robot_speed_mps"))
    if track is None:
        return robot, None
    return robot, _scaled(_velocity(log.stamps_s, track, i), contact.get("person_speed_mps"))


def contact_caption(n: int, contact: dict[str, Any]) -> str:
    """One line per contact: its number, when, with whom, who was moving, whose fault."""
    when = f"{n}: t = {float(contact['t_s']):.1f} s, {contact.get('with', '?')}"
    robot = f"robot {float(contact.get('robot_speed_mps', 0.0)):.2f} m/s"
    towards = contact.get("robot_towards_mps")
    if isinstance(towards, float) and math.isfinite(towards) and towards > 0.0:
        robot += f" (towards them up to {towards:.2f} m/s in the 0.5 s before)"
    if contact.get("with") == "obstacle":
        return f"{when}: {robot} (the robot's fault)"
    person = f"person {float(contact.get('person_speed_mps', 0.0)):.2f} m/s"
    fault = "the robot moved into them" if contact.get("fault") == "robot" else "they walked into the robot"
    return f"{when}: {robot}, {person}: {fault}"


def draw_paths(ax: Axes, trial: TrialResult) -> None:
    """The target's, the robot's and the other people's paths."""
    log = trial.log
    ax.plot(*log.target_xy_m.T, color=TARGET_COLOUR, lw=1.6, label="target's path", zorder=3)
    ax.plot(*log.robot_xy_m.T, color=ROBOT_COLOUR, lw=1.6, label="robot's path", zorder=3)
    labelled = False
    for k in range(log.others_xy_m.shape[1]):
        path = log.others_xy_m[:, k]
        moved = path.size > 0 and float(np.ptp(path, axis=0).max()) > 0.2
        label = "other people's paths" if moved and not labelled else None
        labelled = labelled or moved
        ax.plot(*path.T, color=OTHER_COLOUR, lw=1.0, ls="--", label=label, zorder=3)


def draw_ends(ax: Axes, trial: TrialResult) -> None:
    """End markers drawn so that none hides another: the big one hollow, the small ones above it."""
    log = trial.log
    if trial.waiting_xy_m is not None:
        chosen = "waiting position (last chosen)"
        ax.plot(*trial.waiting_xy_m, "*", mfc="none", mec="red", mew=1.6, ms=17, zorder=6, label=chosen, gid="waiting")
    for k in range(log.others_xy_m.shape[1]):
        label = "other person at the end" if k == 0 else None
        ax.plot(*log.others_xy_m[-1, k], "o", color=OTHER_COLOUR, mec="black", mew=0.6, ms=7, zorder=7, label=label)
    end: dict[str, Any] = {"color": TARGET_COLOUR, "mec": "black", "mew": 0.6, "ms": 7, "zorder": 7}
    ax.plot(*log.target_xy_m[-1], "o", **end, label="target at the end (legs, as tracked)")
    ax.plot(*log.robot_xy_m[-1], "s", **{**end, "color": ROBOT_COLOUR}, label="robot at the end")
    seated = [i for i, s in enumerate(log.target_state) if s is HumanState.SITTING]
    if seated:
        sat = "robot when the target sat"
        ax.plot(*log.robot_xy_m[seated[0]], "x", color="black", ms=7, mew=1.6, zorder=8, label=sat)


def draw_contacts(ax: Axes, trial: TrialResult, window: Window | None, arrows: bool) -> None:
    """Each contact at the robot's position, a line to the person's; numbered inside ``window`` (None: always).

    With ``arrows``, each mover's velocity just before the contact is drawn from where it was
    (to where it would be :data:`ARROW_S` later): who was moving, and where to.
    """
    for n, contact in enumerate(trial.contacts, start=1):
        marker, colour, label = CONTACT_STYLE["robot" if contact.get("fault") == "robot" else "person"]
        x, y = float(contact["x_m"]), float(contact["y_m"])
        person = contact_person_xy(trial, contact)
        if person is not None:
            ax.plot([x, person[0]], [y, person[1]], color=colour, lw=1.2, zorder=9)
            ax.plot(*person, "o", mfc="none", mec=colour, mew=1.4, ms=9, zorder=9, gid=f"contact-person-{n}")
        ax.plot(x, y, marker, color=colour, mec="white", mew=0.8, ms=11, zorder=10, label=label, gid=f"contact-{n}")
        if arrows:
            robot_v, person_v = contact_velocities(trial, contact)
            starts = [((x, y), robot_v, ARROW_COLOURS["robot"])]
            if person is not None and person_v is not None:
                starts.append(
                    (person, person_v, ARROW_COLOURS["target" if contact.get("with") == "target" else "other"])
                )
            for (sx, sy), v, c in starts:
                speed = float(np.hypot(*v))
                if speed <= 0.05:
                    continue
                tip = (sx + ARROW_S * v[0], sy + ARROW_S * v[1])
                halo = [patheffects.withStroke(linewidth=4.5, foreground="white")]
                ax.add_patch(
                    FancyArrowPatch(
                        (sx, sy),
                        tip,
                        arrowstyle="-|>",
                        color=c,
                        lw=2.2,
                        mutation_scale=16,
                        zorder=10,
                        path_effects=halo,
                        gid=f"velocity-{n}",
                    )
                )
                if window is None or window.contains(*tip):
                    ax.annotate(
                        f"{speed:.2f} m/s",
                        tip,
                        textcoords="offset points",
                        xytext=(0, -11 if v[1] < 0 else 5),
                        ha="center",
                        fontsize=7.5,
                        color=c,
                        zorder=11,
                        path_effects=halo,
                    )
        if window is None or window.contains(x, y):
            ax.annotate(
                str(n), (x, y), textcoords="offset points", xytext=(7, 7), fontsize=9, fontweight="bold", color=colour
            )


def _mark_step(stamps_s: FloatArray, xy: FloatArray, inside: np.ndarray) -> float:
    """The spacing of the marks along ``xy``: from how long it moved inside the window (at rest gets none)."""
    if stamps_s.size < 2:
        return MARK_STEPS_S[-1]
    dt = np.diff(stamps_s)
    speed = np.hypot(*np.diff(xy, axis=0).T) / np.maximum(dt, 1e-9)
    moving_s = float(dt[(speed > 0.05) & inside[1:]].sum())
    for step in MARK_STEPS_S:
        if moving_s / step <= MAX_MARKS:
            return step
    return MARK_STEPS_S[-1]


def time_marks(ax: Axes, trial: TrialResult, window: Window) -> float:
    """Marks every few seconds along the robot's and the target's paths in ``window``; returns the spacing (s).

    A mark is left out where the path has not moved 0.1 m since the last one (a person at
    rest would pile them up); a label is left out where it would sit on another or leave the
    window, and each is set off on the side away from the other path.
    """
    log = trial.log
    stamps = log.stamps_s
    if stamps.size == 0:
        return MARK_STEPS_S[-1]
    step = max(
        _mark_step(stamps, log.robot_xy_m, window.inside(log.robot_xy_m)),
        _mark_step(stamps, log.target_xy_m, window.inside(log.target_xy_m)),
    )
    times = np.arange(math.ceil(float(stamps[0]) / step) * step, float(stamps[-1]) + 1e-9, step)
    labelled: list[FloatArray] = []
    span = window.span_m
    for xy, other, colour, name in (
        (log.target_xy_m, log.robot_xy_m, TARGET_COLOUR, "target"),
        (log.robot_xy_m, log.target_xy_m, ROBOT_COLOUR, "robot"),
    ):
        last: FloatArray | None = None
        for t in times:
            i = index_at(stamps, float(t))
            p = xy[i]
            if not window.contains(float(p[0]), float(p[1])):
                continue
            if last is not None and float(np.hypot(*(p - last))) < 0.1:
                continue
            last = p
            ax.plot(*p, "o", mfc="white", mec=colour, mew=1.2, ms=4.5, zorder=5, gid=f"time-{name}")
            away = p - other[i]
            norm = float(np.hypot(*away))
            direction = away / norm if norm > 1e-6 else np.array([0.0, 1.0])
            spots = [p + direction * 0.05 * span, p - direction * 0.05 * span]
            fits = [q for q in spots if window.contains(float(q[0]), float(q[1]), 0.03 * span)]
            free = [q for q in fits if all(float(np.hypot(*(q - a))) >= 0.06 * span for a in labelled)]
            if not free:
                continue
            labelled.append(free[0])
            ax.annotate(
                f"{t:g}",
                tuple(p),
                xytext=(float(free[0][0]), float(free[0][1])),
                textcoords="data",
                fontsize=7.5,
                color=colour,
                ha="center",
                va="center",
                zorder=6,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75},
            )
    return step
