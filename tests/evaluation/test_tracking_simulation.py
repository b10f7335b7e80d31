"""The simulation harness of the tracking evaluation: test scenarios with crossing bystanders, the follower."""

from __future__ import annotations

import math

import numpy as np

from attendant.evaluation.tracking.simulation import FollowConfig, _follow_command, with_crossing_bystanders
from attendant.types import Pose2D, Track
from attendant.world.scenario import Walk, load_scenario, resolve_scenario


def _track(x: float, y: float) -> Track:
    return Track(1, 0.0, "map", x, y, 0.0, 0.0, 0.0, np.eye(5))


def test_crossing_bystanders_cross_the_targets_path() -> None:
    base = load_scenario(resolve_scenario("scenario1"))
    sc = with_crossing_bystanders(base)
    assert sc.name == "scenario1+crossing"
    assert len(sc.others) == len(base.others) + 2
    start = base.target.start
    oncoming, crosser = sc.others[-2:]
    assert oncoming.start.x_m > start.x_m + 5 and isinstance(oncoming.script[0], Walk)
    (end,) = crosser.script[0].waypoints_xy_m  # type: ignore[union-attr]
    # The crosser goes from one side of the target's line to the other.
    assert (crosser.start.y_m - start.y_m) * (end[1] - start.y_m) < 0
    assert sc.grid.is_free(
        np.array([[oncoming.start.x_m, oncoming.start.y_m], [crosser.start.x_m, crosser.start.y_m]])
    ).all()


def test_follower_approaches_to_the_distance_and_holds_inside_it() -> None:
    cfg = FollowConfig()
    robot = Pose2D(1.0, 1.0, math.pi / 2)
    far = _follow_command(_track(1.0, 4.0), robot, cfg)  # 3 m straight ahead (+y in the map)
    assert far.vx_mps == cfg.max_speed_mps and abs(far.vy_mps) < 1e-9 and abs(far.wz_radps) < 1e-9
    near = _follow_command(_track(1.5, 1.5), robot, cfg)  # 0.7 m away, to the right
    assert near.vx_mps == 0.0 and near.vy_mps == 0.0 and near.wz_radps < 0.0
    stop = _follow_command(None, robot, cfg)
    assert (stop.vx_mps, stop.vy_mps, stop.wz_radps) == (0.0, 0.0, 0.0)
