"""The episode pictures: a GIF big enough to read, with a legend for the scan points."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from PIL import Image

from attendant.sim.config import SimConfig
from attendant.sim.episode import EpisodeRecord, run_episode
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.viz.topdown import GIF_DPI, animate_topdown, gif_figure, plot_topdown
from attendant.world.scenario import load_scenario, resolve_scenario


@pytest.fixture(scope="module")
def record(tmp_path_factory) -> EpisodeRecord:
    """Two seconds of scenario 1 with the ground-truth follower, every eighth step kept as a frame."""
    src = Path(resolve_scenario("scenario1"))
    text = src.read_text().replace("map: corridor.yaml", f"map: {src.parent / 'corridor.yaml'}")
    path = tmp_path_factory.mktemp("scenario") / "short.yaml"
    path.write_text(text.replace("duration_s: 30", "duration_s: 2"))
    scenario = load_scenario(path)
    config = SimConfig()
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
    return run_episode(scenario, 0, lambda _obs, truth: follower.command(truth), config, 8)


def test_the_gif_frame_is_readable_and_has_a_legend_for_the_scan_points(record):
    fig, frame = gif_figure(record, 0.3)
    frame(len(record.truths) - 1)
    width, height = fig.get_size_inches() * GIF_DPI
    assert width >= 1200 and height >= 400  # was 768 x 288
    (ax,) = fig.axes
    assert ax.title.get_fontsize() >= 12 and ax.xaxis.label.get_fontsize() >= 11
    assert all(t.get_fontsize() >= 10 for t in ax.texts if t.get_text().startswith("target"))
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    heights = {s.height_m for s in record.frame_scans[-1] if s.mount is not None}
    assert heights == {0.3, 0.95}
    assert "scan points at 0.30 m (shin scanners)" in labels
    assert "scan points at 0.95 m (waist scanners)" in labels
    assert any(label.startswith("robot: footprint") for label in labels)
    scans = [line for line in ax.get_lines() if str(line.get_gid()).startswith("scan-")]
    assert {line.get_color() for line in scans} == {"tab:red", "purple"}
    # the next frame replaces this one's marks instead of piling them up
    before = len(ax.get_lines())
    frame(0)
    frame(len(record.truths) - 1)
    assert len(ax.get_lines()) == before


def test_the_gif_and_the_picture_are_written_at_that_size(record, tmp_path):
    short = dataclasses.replace(record, truths=record.truths[:2], frame_scans=record.frame_scans[:2])
    done: list[tuple[int, int]] = []
    gif = animate_topdown(short, tmp_path / "e.gif", 0.3, 5.0, lambda i, n: done.append((i, n)))
    with Image.open(gif) as image:
        assert image.n_frames == 2 and image.size[0] >= 1200 and image.size[1] >= 400
    assert done[-1] == (2, 2)
    png = plot_topdown(record, tmp_path / "t.png", 0.3)
    with Image.open(png) as image:
        assert image.size[0] >= 1200
