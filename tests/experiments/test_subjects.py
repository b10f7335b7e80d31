"""Simulated subjects vary the scenario but stay valid and reproducible."""

from __future__ import annotations

import numpy as np

from attendant.experiments.subjects import SubjectConfig, make_subjects, passing_distance_m
from attendant.world.scenario import Sit, Walk, load_scenario, resolve_scenario


def test_subjects_are_reproducible_and_differ() -> None:
    base = load_scenario(resolve_scenario("scenario4"))
    a = make_subjects(base, 5, seed=7)
    b = make_subjects(base, 3, seed=7)
    assert [s.seed for s in a[:3]] == [s.seed for s in b]
    assert a[0].scenario.target == b[0].scenario.target
    speeds = [s.scenario.target.speed_mps for s in a]
    assert all(sp is not None and 0.8 <= sp <= 1.4 for sp in speeds)
    assert len(set(speeds)) == 5
    stands = np.array([[s.scenario.others[0].start.x_m, s.scenario.others[0].start.y_m] for s in a])
    assert np.all(np.hypot(*(stands - [9.0, 1.45]).T) <= 0.25 + 1e-9)
    offsets = {next(x for x in s.scenario.target.script if isinstance(x, Sit)).offset_across_m for s in a}
    assert len(offsets) == 5
    for s in a:
        walk = next(x for x in s.scenario.target.script if isinstance(x, Walk))
        assert base.grid.is_free(np.array(walk.waypoints_xy_m)).all()


def test_the_target_never_brushes_past_a_standing_bystander() -> None:
    for name in ("scenario2", "scenario4"):
        base = load_scenario(resolve_scenario(name))
        for s in make_subjects(base, 15, seed=1):
            path = [(s.scenario.target.start.x_m, s.scenario.target.start.y_m)]
            for action in s.scenario.target.script:
                if isinstance(action, Walk):
                    path.extend(action.waypoints_xy_m)
            by = s.scenario.others[0].start
            assert passing_distance_m(np.array(path), (by.x_m, by.y_m)) >= SubjectConfig().min_passing_m


def test_passing_distance_is_the_distance_to_the_polyline() -> None:
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]])
    assert passing_distance_m(path, (2.0, 1.0)) == 1.0
    assert passing_distance_m(path, (5.0, 2.0)) == 1.0
    assert passing_distance_m(path, (-3.0, 4.0)) == 5.0
    assert passing_distance_m(path[:1], (3.0, 4.0)) == 5.0
