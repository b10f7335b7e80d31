"""Trajectory plots: the seat zoom, time marks, end markers that do not hide each other, every contact marked."""

from __future__ import annotations

import numpy as np
from conftest import BYSTANDER_XY, WAITING_XY, contact, paths
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import FancyArrowPatch
from PIL import Image

from attendant.viz.trajectories import plot_trials, trial_figure, zoom_window
from attendant.viz.trial_marks import contact_caption, contact_person_xy


def _axes(fig, gid):
    (ax,) = [a for a in fig.axes if a.get_gid() == gid]
    return ax


def _lines(ax, gid):
    return [line for line in ax.get_lines() if line.get_gid() == gid]


def test_the_zoom_covers_the_seat_and_every_end_position(scenario4, make_trial):
    trials = [make_trial(True), make_trial(False, waiting=False)]
    fig = trial_figure(scenario4, trials)
    bench = scenario4.seats[0].corners_xy()
    for k, trial in enumerate(trials):
        zoom = _axes(fig, f"zoom-{k}")
        (x0, x1), (y0, y1) = zoom.get_xlim(), zoom.get_ylim()
        assert x1 - x0 < 6.0 and y1 - y0 < 6.0  # a zoom, not the 16 m corridor
        for x, y in [*bench, WAITING_XY, trial.log.robot_xy_m[-1], trial.log.target_xy_m[-1]]:
            assert x0 <= x <= x1 and y0 <= y <= y1
        # both columns show the same window, so they compare
        assert zoom.get_xlim() == _axes(fig, "zoom-0").get_xlim()
        over = _axes(fig, f"overview-{k}")
        assert over.get_xlim()[1] - over.get_xlim()[0] > 14.0  # the overview keeps the whole corridor


def test_time_marks_lie_on_the_paths_at_whole_steps_inside_the_zoom(scenario4, make_trial):
    trial = make_trial()
    fig = trial_figure(scenario4, [trial])
    zoom = _axes(fig, "zoom-0")
    _, target, robot = paths()
    (x0, x1), (y0, y1) = zoom.get_xlim(), zoom.get_ylim()
    for name, xy in (("target", target), ("robot", robot)):
        marks = _lines(zoom, f"time-{name}")
        assert marks, name
        for mark in marks:
            p = np.array([mark.get_xdata()[0], mark.get_ydata()[0]])
            assert x0 <= p[0] <= x1 and y0 <= p[1] <= y1
            assert np.min(np.hypot(*(xy - p).T)) < 1e-9  # on the path
    labels = [text.get_text() for text in zoom.texts]
    assert "10" in labels  # the target's arrival at the bench (t = 10 s) is labelled


def test_end_markers_do_not_hide_each_other(scenario4, make_trial):
    fig = trial_figure(scenario4, [make_trial()])
    zoom = _axes(fig, "zoom-0")
    (waiting,) = _lines(zoom, "waiting")
    # the robot ends on its waiting position: the star is hollow and under the robot's marker
    assert waiting.get_markerfacecolor() == "none"
    robot_end = next(line for line in zoom.get_lines() if line.get_label() == "robot at the end")
    sat = next(line for line in zoom.get_lines() if line.get_label() == "robot when the target sat")
    assert robot_end.get_zorder() > waiting.get_zorder()
    assert sat.get_zorder() > robot_end.get_zorder()
    assert robot_end.get_markersize() < waiting.get_markersize()


def test_every_contact_is_marked_where_it_happened_by_fault(scenario4, make_trial):
    _, target, robot = paths()
    far = contact(5.0, robot[50], "robot")  # while following, far from the bench
    near = contact(15.0, robot[150], "person")  # at the bench
    trial = make_trial(contacts=(far, near))
    fig = trial_figure(scenario4, [trial])
    over, zoom, detail = (_axes(fig, g) for g in ("overview-0", "zoom-0", "contact-0"))
    for n, c in enumerate((far, near), start=1):
        (mark,) = _lines(over, f"contact-{n}")
        assert (mark.get_xdata()[0], mark.get_ydata()[0]) == (c["x_m"], c["y_m"])
    assert _lines(over, "contact-1")[0].get_marker() != _lines(over, "contact-2")[0].get_marker()  # by fault
    # the person's position comes from the log: the target's torso at that moment
    assert contact_person_xy(trial, far) == tuple(target[50] + np.array([0.0, -0.1]))
    (person,) = _lines(over, "contact-person-1")
    assert np.allclose((person.get_xdata()[0], person.get_ydata()[0]), target[50] + [0.0, -0.1])
    # the contact at the bench is in the seat zoom; the other gets a zoom of its own with who was moving
    (x0, x1), (y0, y1) = zoom.get_xlim(), zoom.get_ylim()
    assert x0 <= near["x_m"] <= x1 and y0 <= near["y_m"] <= y1
    assert not x0 <= far["x_m"] <= x1
    (x0, x1), (y0, y1) = detail.get_xlim(), detail.get_ylim()
    assert x0 <= far["x_m"] <= x1 and y0 <= far["y_m"] <= y1
    arrows = [p for p in detail.patches if isinstance(p, FancyArrowPatch) and p.get_gid() == "velocity-1"]
    assert len(arrows) == 2  # both were moving: the robot's arrow and the target's
    # each contact is listed under the seat zoom, with whose fault
    assert "the robot moved into them" in zoom.get_xlabel() and "they walked into the robot" in zoom.get_xlabel()
    assert contact_caption(2, near).startswith("2: t = 15.0 s, target")


def test_a_contact_with_another_person_joins_the_nearest_other(scenario4, make_trial):
    c = contact(13.0, np.array([9.4, 1.6]), "robot", **{"with": "bystander"})
    trial = make_trial(contacts=(c,))
    assert contact_person_xy(trial, c) == BYSTANDER_XY
    assert contact_person_xy(trial, {**c, "with": "obstacle"}) is None


def test_one_legend_below_the_panels_clear_of_titles_and_labels(scenario4, make_trial, tmp_path):
    robot = paths()[2]
    fig = trial_figure(scenario4, [make_trial(contacts=(contact(5.0, robot[50], "robot"),)), make_trial(False)])
    assert all(ax.get_legend() is None for ax in fig.axes)
    (legend,) = fig.legends
    labels = [text.get_text() for text in legend.get_texts()]
    for wanted in ("target's path", "robot's path", "waiting position (last chosen)", "robot at the end"):
        assert wanted in labels
    assert "contact: the robot moved into the person" in labels
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    for ax in fig.axes:
        for item in (ax, ax.title, ax.xaxis.label, ax.yaxis.label):
            assert not box.overlaps(item.get_window_extent(renderer)), item
    out = plot_trials(tmp_path / "t.png", scenario4, [make_trial()])
    with Image.open(out) as image:
        assert image.size[0] >= 600


def test_the_zoom_stays_a_zoom_when_the_robot_ends_far_away(scenario4, make_trial):
    trial = make_trial()
    log = trial.log
    robot = log.robot_xy_m.copy()
    robot[-1] = (3.0, 2.5)  # lost the target, far up the corridor
    far = type(trial)(**{**trial.__dict__, "log": type(log)(**{**log.__dict__, "robot_xy_m": robot})})
    window = zoom_window(scenario4, [far])
    assert window.x1 - window.x0 <= 5.0 and window.x0 > 3.0
