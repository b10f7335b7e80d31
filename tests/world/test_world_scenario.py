"""Scenario files: the shipped ones load, and bad ones name file and field."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from attendant.errors import InputFileError
from attendant.world.furniture import SeatKind
from attendant.world.scenario import SHIPPED_DIR, Sit, Walk, load_scenario, shipped_scenarios


def test_four_paper_scenarios_ship() -> None:
    scenarios = [load_scenario(p) for p in shipped_scenarios()]
    assert [s.name for s in scenarios] == ["scenario1", "scenario2", "scenario3", "scenario4"]
    kinds = [s.seats[0].kind for s in scenarios]
    assert kinds == [SeatKind.CHAIR, SeatKind.CHAIR, SeatKind.BENCH, SeatKind.BENCH]
    assert [len(s.others) for s in scenarios] == [0, 1, 0, 1]
    for s in scenarios:
        assert isinstance(s.target.script[0], Walk)
        assert isinstance(s.target.script[-1], Sit)
        seated = s.final_target_pose()
        assert seated is not None
        # the seated person faces away from the seat's back, into free space
        ahead = np.array([[seated.x_m + math.cos(seated.yaw_rad), seated.y_m + math.sin(seated.yaw_rad)]])
        assert s.grid.is_free(ahead)[0]


def _write(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(f"map: {SHIPPED_DIR / 'corridor.yaml'}\n" + body)
    return p


GOOD_ROBOT = "robot: {start: {x_m: 1.0, y_m: 2.0}}\n"
GOOD_TARGET = "target: {start: {x_m: 2.0, y_m: 2.0}, script: [{walk: {to: [[5, 2]]}}]}\n"


@pytest.mark.parametrize(
    ("body", "field"),
    [
        (GOOD_TARGET, "robot"),
        (GOOD_ROBOT, "target"),
        (GOOD_ROBOT + "target: {start: {x_m: 0.2, y_m: 2.0}}\n", "target.start"),
        (GOOD_ROBOT + "target: {start: {x_m: 'a', y_m: 2.0}}\n", "target.start.x_m"),
        (GOOD_ROBOT + "target: {start: {x_m: 2, y_m: 2}, script: [{fly: {}}]}\n", "target.script[0]"),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2, y_m: 2}, script: [{sit: {seat: nope}}]}\n",
            "target.script[0].sit.seat",
        ),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2, y_m: 2}, script: [{walk: {to: [[99, 2]]}}]}\n",
            "target.script[0].walk.to[0]",
        ),
        (GOOD_ROBOT + GOOD_TARGET + "seats: [{id: c, kind: sofa, pose: {x_m: 3, y_m: 3}}]\n", "seats[0].kind"),
        (GOOD_ROBOT + GOOD_TARGET + "seats: [{id: c, kind: chair, pose: {x_m: 30, y_m: 3}}]\n", "seats[0].pose"),
        (GOOD_ROBOT + GOOD_TARGET + "duration_s: -3\n", "duration_s"),
        (GOOD_ROBOT + GOOD_TARGET + "colour: red\n", "colour"),
        ("robot: {start: {x_m: 0.1, y_m: 0.1}}\n" + GOOD_TARGET, "robot.start"),
    ],
)
def test_bad_scenario_names_the_field(tmp_path: Path, body: str, field: str) -> None:
    path = _write(tmp_path, body)
    with pytest.raises(InputFileError) as info:
        load_scenario(path)
    assert info.value.field == field
    assert str(path) in str(info.value)


def test_missing_map_and_file(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match=r"does not exist \(shipped scenarios by name: scenario1, "):
        load_scenario(tmp_path / "none.yaml")
    p = tmp_path / "s.yaml"
    p.write_text("map: nowhere.yaml\n" + GOOD_ROBOT + GOOD_TARGET)
    with pytest.raises(InputFileError) as info:
        load_scenario(p)
    assert info.value.field == "map"


def test_a_yaml_syntax_error_is_one_line_with_its_place(tmp_path: Path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text("name: x\nseats: [\n  - {id: a\n")
    with pytest.raises(InputFileError) as info:
        load_scenario(p)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{p}: cannot read scenario YAML: line 3, column 3: ")


def test_a_copied_shipped_scenario_finds_the_shipped_map(tmp_path: Path) -> None:
    copy = tmp_path / "mine.yaml"
    copy.write_text((SHIPPED_DIR / "scenario2.yaml").read_text())  # says map: corridor.yaml
    assert load_scenario(copy).grid.data.shape == load_scenario(SHIPPED_DIR / "scenario2.yaml").grid.data.shape
    (tmp_path / "corridor.yaml").write_text("image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(InputFileError):  # a map of that name beside the file wins, even a broken one
        load_scenario(copy)


def test_pgm_that_does_not_match_yaml(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    (tmp_path / "m.pgm").write_text("not an image")
    p = tmp_path / "s.yaml"
    p.write_text("map: m.yaml\n" + GOOD_ROBOT + GOOD_TARGET)
    with pytest.raises(InputFileError) as info:
        load_scenario(p)
    assert info.value.field == "image"
