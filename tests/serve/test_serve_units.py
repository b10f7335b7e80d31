"""The pieces on their own: the controls' record, the "go away" command, the snapshot's JSON."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.serve.controls import Controls, Event
from attendant.serve.retreat import RetreatConfig, retreat_command
from attendant.serve.snapshot import clean
from attendant.types import Pose2D, Track
from attendant.world.grid import OccupancyGrid


def _track(track_id: int, x: float, y: float) -> Track:
    return Track(track_id, 0.0, "map", x, y, 0.0, 0.0, 0.0, np.eye(5))


def _room(width_m: float = 8.0, height_m: float = 4.0) -> OccupancyGrid:
    data = np.zeros((int(height_m / 0.05), int(width_m / 0.05)), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return OccupancyGrid(data, 0.05)


def test_a_stop_is_obeyed_once_and_timed() -> None:
    now = [10.0]
    controls = Controls(clock=lambda: now[0])
    controls.stop("operator")
    assert controls.view().software_stop and controls.view().stop_requested_wall_s == 10.0
    now[0] = 10.012
    obeyed = controls.stop_obeyed(3.5)
    assert obeyed is not None and obeyed.detail["stamp_s"] == 3.5
    assert obeyed.detail["after_ms"] == pytest.approx(12.0)
    assert controls.stop_obeyed(3.525) is None  # once per stop
    assert controls.view().software_stop  # still stopped until resume
    controls.resume("operator")
    assert not controls.view().software_stop
    assert [e["kind"] for e in controls.events()] == ["stop", "stop_obeyed", "resume"]


def test_a_failing_event_file_does_not_stop_anything() -> None:
    def full_disk(_: Event) -> None:
        raise OSError(28, "No space left on device")

    controls = Controls(sink=full_disk)
    controls.stop("api")
    assert controls.view().software_stop and controls.events()[0]["kind"] == "stop"


def test_screen_requests_and_unknown_ones() -> None:
    controls = Controls()
    controls.screen("go_away", "screen")
    assert controls.view().go_away
    controls.end_go_away("the person walks on")
    assert not controls.view().go_away
    assert controls.events()[-1]["kind"] == "come_back" and controls.events()[-1]["reason"] == "the person walks on"
    with pytest.raises(ValueError, match="unknown screen request"):
        controls.screen("dance", "screen")


def test_go_away_backs_straight_off_and_stops_at_the_distance() -> None:
    grid, cfg = _room(), RetreatConfig()
    target = _track(1, 4.0, 2.0)
    cmd, why = retreat_command(grid, Pose2D(3.3, 2.0, 0.0), target, [], cfg)
    assert cmd.vx_mps == pytest.approx(-cfg.speed_mps) and abs(cmd.vy_mps) < 1e-9 and "backing off" in why
    # the robot turned: the same direction in the map is sideways in its own frame
    cmd, _ = retreat_command(grid, Pose2D(3.3, 2.0, math.pi / 2), target, [], cfg)
    assert cmd.vy_mps == pytest.approx(cfg.speed_mps) and abs(cmd.vx_mps) < 1e-9
    cmd, why = retreat_command(grid, Pose2D(1.9, 2.0, 0.0), target, [], cfg)
    assert (cmd.vx_mps, cmd.vy_mps) == (0.0, 0.0) and "at 2.1 m" in why


def test_go_away_turns_from_walls_and_people_and_stops_when_boxed_in() -> None:
    grid, cfg = _room(), RetreatConfig()
    target = _track(1, 1.2, 2.0)
    # straight away from the target is the wall at x = 0: it goes up to 90 deg aside
    cmd, _ = retreat_command(grid, Pose2D(0.6, 2.0, 0.0), target, [], cfg)
    assert math.hypot(cmd.vx_mps, cmd.vy_mps) == pytest.approx(cfg.speed_mps) and abs(cmd.vy_mps) > 0.1
    # people on both sides as well: nowhere to go
    others = [_track(2, 0.6, 2.6), _track(3, 0.6, 1.4)]
    cmd, why = retreat_command(grid, Pose2D(0.6, 2.0, 0.0), target, others, cfg)
    assert (cmd.vx_mps, cmd.vy_mps) == (0.0, 0.0) and "blocked" in why
    cmd, why = retreat_command(grid, None, target, [], cfg)
    assert (cmd.vx_mps, cmd.vy_mps) == (0.0, 0.0) and "unknown" in why


def test_the_snapshot_json_has_no_nan() -> None:
    assert clean({"a": [math.nan, 1.0, {"b": math.inf}], "c": (2.0,)}) == {"a": [None, 1.0, {"b": None}], "c": [2.0]}
