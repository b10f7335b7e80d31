"""Trials that cannot go to plan still end in a defined outcome, with the robot safe."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from attendant.experiments.attending import summarise
from attendant.experiments.trial import TrialConfig, run_trial
from attendant.recognition import load_default_model
from attendant.types import Pose2D
from attendant.world.grid import FREE, OCCUPIED, OccupancyGrid, save_map
from attendant.world.scenario import SHIPPED_DIR, load_scenario


def _corridor(tmp_path: Path, width_m: float) -> Path:
    res = 0.05
    data = np.full((int((width_m + 1.0) / res), int(12.0 / res)), OCCUPIED, dtype=np.int8)
    data[10 : 10 + int(width_m / res), 10:-10] = FREE
    return save_map(OccupancyGrid(data, res, Pose2D(0.0, 0.0, 0.0)), tmp_path / "narrow.yaml")


def test_a_target_who_never_sits_ends_as_such(tmp_path: Path) -> None:
    text = (
        (SHIPPED_DIR / "scenario1.yaml")
        .read_text()
        .replace("map: corridor.yaml", f"map: {SHIPPED_DIR / 'corridor.yaml'}")
    )
    text = text.replace("    - sit: {seat: chair1}\n", "").replace("duration_s: 30", "duration_s: 12")
    path = tmp_path / "walk.yaml"
    path.write_text(text)
    result = run_trial(load_scenario(path), 2, True, load_default_model())
    assert result.outcome == "target_never_sat"
    assert result.measures["collisions"] == 0
    assert result.recognised_at_s is None  # walking past the chair is not sitting on it
    # the summary's real-time figures come from every cycle's wall time
    summary = summarise([result], 1.0)
    cycle = result.cycle_ms[1:]  # the first cycle (loading the compiled kernels) is left out
    assert summary["pipeline_cycle_ms_max"] == cycle.max() >= summary["pipeline_cycle_ms_p99"]
    assert summary["pipeline_cycle_ms_p99"] >= summary["pipeline_cycle_ms_median"] > 0.0
    assert summary["pipeline_cycles_over_25ms"] == np.mean(cycle > 25.0)
    assert summary["outcomes"] == {"with": {"target_never_sat": 1}, "without": {}}


def test_a_bystander_blocking_the_only_way_stops_the_robot_safely(tmp_path: Path) -> None:
    map_path = _corridor(tmp_path, 1.3)
    scenario = tmp_path / "blocked.yaml"
    scenario.write_text(
        f"map: {map_path}\nduration_s: 10\n"
        "robot: {start: {x_m: 1.2, y_m: 1.15}}\n"
        "target: {start: {x_m: 2.2, y_m: 1.15}, script: [{walk: {to: [[10.5, 1.15]]}}]}\n"
        # steps into the corridor behind the target, between it and the robot, and stays
        "others: [{id: blocker, start: {x_m: 4.5, y_m: 1.15}, script: [{stand: {}}]}]\n"
    )
    result = run_trial(load_scenario(scenario), 4, False, None, TrialConfig())
    assert result.outcome == "target_never_sat"
    assert result.measures["collisions"] == 0
    assert result.measures["min_distance_to_others_m"] > 0.6
    # it never got past the blocker
    assert float(result.log.robot_xy_m[:, 0].max()) < 4.5


def _alcove(tmp_path: Path) -> Path:
    """A corridor with an alcove behind a 0.55 m doorway: a person passes, the 0.6 m robot cannot."""
    res = 0.05
    data = np.full((int(6.0 / res), int(12.0 / res)), OCCUPIED, dtype=np.int8)

    def free(x0: float, x1: float, y0: float, y1: float) -> None:
        data[round(y0 / res) : round(y1 / res), round(x0 / res) : round(x1 / res)] = FREE

    free(0.5, 11.5, 0.5, 3.5)  # corridor
    free(6.0, 10.0, 3.7, 5.5)  # alcove
    free(7.75, 8.3, 3.5, 3.7)  # doorway
    return save_map(OccupancyGrid(data, res, Pose2D(0.0, 0.0, 0.0)), tmp_path / "alcove.yaml")


@pytest.mark.slow
def test_a_seat_the_robot_cannot_reach_gives_a_defined_outcome(tmp_path: Path) -> None:
    scenario = tmp_path / "alcove_seat.yaml"
    scenario.write_text(
        f"map: {_alcove(tmp_path)}\nduration_s: 25\n"
        "seats: [{id: chair1, kind: chair, pose: {x_m: 8.0, y_m: 5.2, yaw_deg: -90}}]\n"
        "robot: {start: {x_m: 1.2, y_m: 2.0}}\n"
        "target: {start: {x_m: 2.2, y_m: 2.0}, script: [{walk: {to: [[7.5, 2.5], [8.02, 3.2], [8.02, 4.2]]}}, "
        "{sit: {seat: chair1}}]}\n"
    )
    result = run_trial(load_scenario(scenario), 3, True, load_default_model())
    # it recognises the sitting, picks a waiting position it can reach, in the corridor by the
    # doorway (x 7.75-8.3 m), goes there and stays
    assert result.outcome == "settled"
    assert result.recognised_at_s is not None and result.sat_at_s is not None
    assert result.measures["collisions"] == 0
    assert float(result.log.robot_xy_m[:, 1].max()) < 3.5  # it stayed in the corridor
    assert result.waiting_xy_m is not None
    wx, wy = result.waiting_xy_m
    assert 7.75 <= wx <= 8.3 and 2.9 <= wy < 3.5
    assert np.hypot(*(result.log.robot_xy_m[-1] - result.waiting_xy_m)) < 0.15


def test_steady_follow_distance_leaves_out_the_start() -> None:
    import math

    from attendant.experiments.trial import _steady_median

    stamps = [10.0, 11.0, 12.0, 13.0, 14.0, 15.0]
    distances = [1.0, 2.5, 2.0, 1.1, 1.0, 0.9]  # the robot falls behind as the person sets off
    assert _steady_median(stamps, distances, 3.0) == 1.0  # from t = 13 s on
    assert math.isnan(_steady_median(stamps, distances, 9.0)) and math.isnan(_steady_median([], [], 3.0))
