"""The behaviour commands: waiting-position, follow-demo, bench behaviour."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from PIL import Image

from attendant.behaviour.waiting_position import WaitingPositionPlanner
from attendant.cli import main
from attendant.system.config import AttendantConfig
from attendant.types import Pose2D
from attendant.world.grid import OCCUPIED, OccupancyGrid, load_map, save_map
from attendant.world.scenario import SHIPPED_DIR, load_scenario, shipped_scenarios


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, Any]:
    assert main(argv) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    doc = json.loads(out[0])
    assert isinstance(doc, dict)
    return doc


@pytest.mark.parametrize("path", shipped_scenarios(), ids=lambda p: p.stem)
def test_waiting_position_on_the_shipped_scenarios(capsys: pytest.CaptureFixture[str], path: Path) -> None:
    doc = run_json(capsys, ["waiting-position", str(path), "--json"])
    for key in (
        "x_m",
        "y_m",
        "score",
        "distance_to_target_m",
        "bearing_from_target_front_deg",
        "min_distance_to_others_m",
        "compute_ms",
    ):
        assert key in doc
    assert doc["found"] is True
    scenario = load_scenario(path)
    hips = scenario.final_target_pose()
    assert hips is not None
    # searched around the seated target as the attendant tracks it: between the feet, 0.45 m in front of the hips
    target = hips.compose(Pose2D(0.45, 0.0, 0.0))
    assert (doc["target_x_m"], doc["target_y_m"]) == pytest.approx((target.x_m, target.y_m), abs=1e-3)
    assert (doc["hips_x_m"], doc["hips_y_m"]) == pytest.approx((hips.x_m, hips.y_m), abs=1e-3)
    assert (
        doc["target_reference"].startswith("tracked legs") and "0.45 m in front of the hips" in doc["target_reference"]
    )
    assert doc["robot_radius_m"] == AttendantConfig().waiting.robot_radius_m == 0.45
    assert doc["config"] == "the attendant's defaults (AttendantConfig)"
    x, y = float(doc["x_m"]), float(doc["y_m"])
    assert math.hypot(x - target.x_m, y - target.y_m) == pytest.approx(doc["distance_to_target_m"], abs=1e-3)
    assert 0.45 <= float(doc["distance_to_target_m"]) <= 0.8
    assert 20.0 <= abs(float(doc["bearing_from_target_front_deg"])) <= 70.0
    if scenario.others:
        assert float(doc["min_distance_to_others_m"]) >= 1.2
    else:
        assert doc["min_distance_to_others_m"] is None


def test_the_command_finds_what_the_attendant_finds_in_the_loop(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, ["waiting-position", "scenario2", "--json"])
    scenario = load_scenario(SHIPPED_DIR / "scenario2.yaml")
    hips = scenario.final_target_pose()
    assert hips is not None
    legs = hips.compose(Pose2D(0.45, 0.0, 0.0))
    others = [p.start for p in scenario.others]
    loop = WaitingPositionPlanner(AttendantConfig().waiting).solve(  # the planner the loop is built with
        scenario.grid, scenario.seats, Pose2D(legs.x_m, legs.y_m, hips.yaw_rad), others, scenario.robot_start
    )
    assert (doc["x_m"], doc["y_m"]) == pytest.approx((loop.pose.x_m, loop.pose.y_m), abs=1e-3)
    assert doc["distance_to_target_m"] == pytest.approx(0.5, abs=0.1)  # the paper's 0.5 m, from the tracked legs
    assert doc["distance_to_hips_m"] > doc["distance_to_target_m"] + 0.3


def test_a_configuration_file_sets_the_search(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    config = tmp_path / "attendant.yaml"
    config.write_text("waiting:\n  robot_radius_m: 0.3\n  goal_distance_m: 0.7\n")
    doc = run_json(capsys, ["waiting-position", "scenario2", "--config", str(config), "--json"])
    assert doc["config"] == str(config) and doc["robot_radius_m"] == 0.3
    assert doc["distance_to_target_m"] == pytest.approx(0.7, abs=0.1)
    config.write_text("waiting:\n  robot_radius: 0.3\n")
    assert main(["waiting-position", "scenario2", "--config", str(config)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(config) in err[0] and "waiting.robot_radius" in err[0]


def test_plot_writes_a_png(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "fig6.png"
    doc = run_json(capsys, ["waiting-position", "scenario2", "--plot", str(png), "--json"])
    assert doc["plot"] == str(png)
    with Image.open(png) as img:
        assert img.size[0] > 800 and img.size[1] > 500


def test_scenario_without_a_seated_target_is_a_user_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    doc = yaml.safe_load((SHIPPED_DIR / "scenario1.yaml").read_text())
    doc["map"] = str(SHIPPED_DIR / "corridor.yaml")
    doc["target"]["script"] = [{"walk": {"to": [[6.5, 2.1]]}}]
    path = tmp_path / "walk_only.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["waiting-position", str(path), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "does not end seated" in lines[0] and "walk_only.yaml" in lines[0]


def test_missing_scenario_file_is_a_user_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["waiting-position", str(tmp_path / "nope.yaml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_seat_with_no_free_candidate_holds(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    # The chair walled in (a closed booth against the corridor's wall): nowhere to wait in sight.
    grid = load_map(SHIPPED_DIR / "corridor.yaml")
    data = grid.data.copy()
    res = grid.resolution_m
    x0, x1, y0 = round(8.5 / res), round(9.5 / res), round(3.4 / res)
    data[y0 : y0 + 2, x0:x1] = OCCUPIED
    data[y0:, x0 : x0 + 2] = OCCUPIED
    data[y0:, x1 - 2 : x1] = OCCUPIED
    map_yaml = save_map(OccupancyGrid(data, res, grid.origin), tmp_path / "booth.yaml")
    doc = yaml.safe_load((SHIPPED_DIR / "scenario1.yaml").read_text())
    doc["map"] = str(map_yaml)
    doc["target"]["script"] = [{"walk": {"to": [[6.5, 2.1]]}}, {"sit": {"seat": "chair1"}}]
    path = tmp_path / "booth_scenario.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["waiting-position", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["found"] is False
    robot = doc["robot"]["start"]
    assert (out["x_m"], out["y_m"]) == (robot["x_m"], robot["y_m"])  # hold position
    assert "no free candidate" in captured.err and "holding position" in captured.err


def test_follow_demo(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "fig5.png"
    doc = run_json(capsys, ["follow-demo", "scenario1", "--plot", str(png), "--json"])
    assert float(doc["median_distance_walking_m"]) == pytest.approx(1.0, abs=0.1)
    assert float(doc["min_distance_m"]) >= 0.45  # the final dead stop: the robot brakes short of the body
    assert doc["holding_at_end"] is True
    assert png.stat().st_size > 10_000


def test_bench_reports_the_figures(capsys: pytest.CaptureFixture[str]) -> None:
    doc = run_json(capsys, ["bench", "behaviour", "--json", "--repeats", "2"])
    assert doc["area_m"] == 8.0 and doc["resolution_m"] == 0.05
    for key in ("waiting_position_ms_median", "waiting_position_ms_p95", "follower_step_us_median"):
        assert float(doc[key]) > 0.0
    assert set(doc["shipped_scenarios_ms_median"]) == {p.stem for p in shipped_scenarios()}
