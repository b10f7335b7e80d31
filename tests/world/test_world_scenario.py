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
        (GOOD_ROBOT + "target: {start: {x_m: 2, y_m: 2}, aware: 'yes'}\n", "target.aware"),
    ],
)
def test_bad_scenario_names_the_field(tmp_path: Path, body: str, field: str) -> None:
    path = _write(tmp_path, body)
    with pytest.raises(InputFileError) as info:
        load_scenario(path)
    assert info.value.field == field
    assert str(path) in str(info.value)


def test_aware_is_read_and_defaults_to_robot_blind(tmp_path: Path) -> None:
    aware = load_scenario(_write(tmp_path, GOOD_ROBOT + "target: {start: {x_m: 2, y_m: 2}, aware: true}\n"))
    assert aware.target.aware
    assert not load_scenario(_write(tmp_path, GOOD_ROBOT + GOOD_TARGET)).target.aware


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


CHAIR = "seats: [{id: c, kind: chair, pose: {x_m: 9.0, y_m: 4.05, yaw_deg: -90}}]\n"


@pytest.mark.parametrize(
    ("body", "field", "message"),
    [
        (
            "robot: {start: {x_m: 1.0, y_m: 2.0, yaw_deg: .inf}}\n" + GOOD_TARGET,
            "robot.start.yaw_deg",
            "expected a number in [-360, 360] deg, got inf",
        ),
        (
            GOOD_ROBOT + GOOD_TARGET + CHAIR.replace("-90", ".inf"),
            "seats[0].pose.yaw_deg",
            "expected a number in [-360, 360] deg, got inf",
        ),
        (GOOD_ROBOT + GOOD_TARGET + "duration_s: .inf\n", "duration_s", "expected a number in (0, 3600] s, got inf"),
        (GOOD_ROBOT + GOOD_TARGET + "duration_s: 1e300\n", "duration_s", "must be in (0, 3600] s, got 1e+300"),
        (GOOD_ROBOT + GOOD_TARGET + "duration_s: 1.0e+300\n", "duration_s", "must be in (0, 3600] s, got 1e+300"),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2.0, y_m: 2.0}, body_scale: .inf}\n",
            "target.body_scale",
            "expected a number in [0.5, 1.5], got inf",
        ),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2.0, y_m: 2.0}, speed_mps: 1e300}\n",
            "target.speed_mps",
            "must be in (0, 3] m/s, got 1e+300",
        ),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2.0, y_m: 2.0}, script: [{stand: {duration_s: -1}}]}\n",
            "target.script[0].stand.duration_s",
            "must be in (0, 3600] s, got -1",
        ),
        (
            GOOD_ROBOT + "target: {start: {x_m: 2.0, y_m: 2.0}, script: [{walk: {to: [[5, .nan]]}}]}\n",
            "target.script[0].walk.to[0]",
            "expected [x_m, y_m]: expected a number in [-1e+06, 1e+06] m, got nan",
        ),
        (
            GOOD_ROBOT + GOOD_TARGET + CHAIR.replace("yaw_deg", "yaw"),
            "seats[0].pose.yaw",
            "unknown field (allowed: x_m, y_m, yaw_deg)",
        ),
        (
            "robot: {start: {x_m: 1.0, y_m: 2.0, yaw: 180}}\n" + GOOD_TARGET,
            "robot.start.yaw",
            "unknown field (allowed: x_m, y_m, yaw_deg)",
        ),
        (
            GOOD_ROBOT + GOOD_TARGET + "seats: [{id: c, kind: chair, pose: {x_m: 5.2, y_m: 0.9, yaw_deg: 90}}]\n",
            "seats[0].pose",
            "the seat at (5.20, 0.90) m stands on an obstacle or unknown cells",
        ),
        (GOOD_ROBOT + GOOD_TARGET + "1: x\n", "1", "a key must be a field name (a string), got 1"),
    ],
)
def test_a_value_out_of_range_is_one_line_naming_field_and_range(
    tmp_path: Path, body: str, field: str, message: str
) -> None:
    path = _write(tmp_path, body)
    with pytest.raises(InputFileError) as info:
        load_scenario(path)
    assert info.value.field == field
    assert str(info.value) == f"{path}: field '{field}': {message}"


def test_numbers_at_the_edge_of_their_ranges_load(tmp_path: Path) -> None:
    body = (
        "robot: {start: {x_m: 1.0, y_m: 2.0, yaw_deg: -360}}\n"
        "target: {start: {x_m: 2.0, y_m: 2.0, yaw_deg: 360}, body_scale: 1.5, speed_mps: 3,"
        " script: [{walk: {to: [[5, 2]]}}, {sit: {seat: c, duration_s: forever}}, {stand_up: {}},"
        " {stand: {duration_s: .inf}}]}\n" + CHAIR + "duration_s: 36e2\n"
    )
    scenario = load_scenario(_write(tmp_path, body))
    assert scenario.duration_s == 3600.0
    assert scenario.target.body_scale == 1.5 and scenario.target.speed_mps == 3.0
    assert [getattr(a, "duration_s", None) for a in scenario.target.script[1:]] == [math.inf, None, math.inf]


def test_a_long_offending_value_is_quoted_to_80_characters(tmp_path: Path) -> None:
    path = _write(tmp_path, GOOD_ROBOT + GOOD_TARGET + f"description: {list(range(5000))}\n")
    with pytest.raises(InputFileError) as info:
        load_scenario(path)
    shown = str(info.value).split("got ", 1)[1]
    assert shown.startswith("[0, 1, 2, 3") and shown.endswith("...") and len(shown) == 80


def test_a_seat_against_a_wall_beside_the_pillar_loads(tmp_path: Path) -> None:
    seat = "seats: [{id: c, kind: chair, pose: {x_m: 6.0, y_m: 0.9, yaw_deg: 90}}]\n"
    assert load_scenario(_write(tmp_path, GOOD_ROBOT + GOOD_TARGET + seat)).seats[0].seat_id == "c"


def test_a_list_longer_than_its_limit_is_refused(tmp_path: Path) -> None:
    walk = "{walk: {to: [[5, 2]]}}"
    path = _write(
        tmp_path, GOOD_ROBOT + f"target: {{start: {{x_m: 2.0, y_m: 2.0}}, script: [{', '.join([walk] * 1001)}]}}\n"
    )
    with pytest.raises(InputFileError) as info:
        load_scenario(path)
    assert info.value.field == "target.script"
    assert str(info.value).endswith("at most 1000 entries, got 1001")
