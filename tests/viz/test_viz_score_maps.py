"""Score maps: each colour bar says the range it shows, and that range is the data's."""

from __future__ import annotations

import numpy as np

from attendant.behaviour.waiting_position import ScoreMaps, WaitingPosition
from attendant.types import Pose2D
from attendant.viz.score_maps import WaitingScene, plot_score_maps, plot_waiting_overview, score_maps_figure


def _result() -> WaitingPosition:
    """Maps over a 4 m x 3 m window whose best candidate scores 0.24 (a bystander nearby lowers them all)."""
    h, w = 60, 80
    yy, xx = np.mgrid[0:h, 0:w]
    bump = np.exp(-(((xx - 55) / 8.0) ** 2 + ((yy - 30) / 8.0) ** 2))
    f_ob = np.full((h, w), 0.9)
    f_pos = bump
    f_sd = np.full((h, w), 0.25)
    candidates = bump > 0.05
    total = np.where(candidates, f_ob * f_pos * f_sd, 0.0)
    total[30, 55] = 0.24
    maps = ScoreMaps(f_ob, f_pos, f_sd, total, candidates, (8.5, 12.5, 0.5, 3.5))
    return WaitingPosition(Pose2D(11.25, 2.0, 0.0), 0.24, True, "front-right: best of 1 candidates", maps)


def _bar(fig, key):
    (ax,) = [a for a in fig.axes if a.get_gid() == f"colorbar-{key}"]
    return ax


def test_the_total_colour_bar_runs_to_the_best_candidate_and_says_so(scenario4):
    result = _result()
    fig = score_maps_figure(result, scenario4.grid, scenario4.seats, Pose2D(10.5, 1.4, 1.57), (), Pose2D(9, 2, 0))
    (panel,) = [a for a in fig.axes if a.get_gid() == "total"]
    (image,) = panel.get_images()
    assert image.norm.vmin == 0.0
    assert image.norm.vmax == float(result.maps.total[result.maps.candidates].max()) == 0.24
    bar = _bar(fig, "total")
    label = bar.get_ylabel()
    assert "0 to 0.24" in label and "1 = best" not in label
    ticks = [t.get_text() for t in bar.get_yticklabels()]
    assert ticks[0] == "0.00" and ticks[-1] == "0.24"
    for key in ("f_ob", "f_pos", "f_sd"):
        (panel,) = [a for a in fig.axes if a.get_gid() == key]
        (image,) = panel.get_images()
        assert (image.norm.vmin, image.norm.vmax) == (0.0, 1.0)  # the factors' own fixed range
        assert "0 to 1" in _bar(fig, key).get_ylabel()


def test_both_score_figures_are_written(scenario4, tmp_path):
    result = _result()
    target = Pose2D(10.5, 1.4, 1.57)
    assert plot_score_maps(tmp_path / "m.png", result, scenario4.grid, scenario4.seats, target, (), target).exists()
    scene = WaitingScene("s", scenario4.grid, tuple(scenario4.seats), target, (), Pose2D(9, 2, 0), result)
    assert plot_waiting_overview(tmp_path / "o.png", [scene]).exists()


def test_the_waiting_position_does_not_hide_the_robot_standing_on_it(scenario4):
    result = _result()
    robot = result.pose  # the robot already waits there
    fig = score_maps_figure(result, scenario4.grid, scenario4.seats, Pose2D(10.5, 1.4, 1.57), (), robot)
    for gid in ("scene", "total"):
        (ax,) = [a for a in fig.axes if a.get_gid() == gid]
        lines = {line.get_label(): line for line in ax.get_lines()}
        ring, mark = lines["waiting position"], lines["robot"]
        assert ring.get_markerfacecolor() == "none" and ring.get_markersize() > mark.get_markersize()
        assert mark.get_zorder() > ring.get_zorder()
