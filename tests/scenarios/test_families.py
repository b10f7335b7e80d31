"""Scenario families: every family's files load, generation is deterministic, splits are disjoint, checks bite."""

from __future__ import annotations

import itertools
import math

import pytest

from attendant.scenarios.checks import Draft, Invalid, Scene, check_draft, densify, seat_distance_m
from attendant.scenarios.families import FAMILIES, SPLITS, ScenarioGenerationError, family, seeds
from attendant.scenarios.generate import GENERATOR_VERSION, generate, provenance, scenario_files, write_scenario
from attendant.scenarios.rooms import hall_canvas
from attendant.scenarios.scripts import chair, person, pose, sit, walk
from attendant.world.scenario import Sit, StandUp, Walk, load_scenario


def test_splits_are_disjoint_and_ordered():
    ranges = sorted(SPLITS.values(), key=lambda r: r.first)
    for a, b in itertools.pairwise(ranges):
        assert a.last < b.first
    assert set(SPLITS) == {"train", "validation", "test"}


@pytest.mark.parametrize("name", list(FAMILIES))
def test_generated_files_load_and_record_their_provenance(tmp_path, name):
    for seed in (0, 1, 2):
        path = write_scenario(generate(name, "train", seed), tmp_path)
        scenario = load_scenario(path)
        assert provenance(scenario.description) == (name, "train", seed)
        assert f"family: {name}, split: train, seed: {seed}" in path.read_text()
        assert f"(generator version {GENERATOR_VERSION}; " in path.read_text().splitlines()[0]
        assert scenario.grid.resolution_m == 0.05
        assert scenario.target.script
    assert len(scenario_files(tmp_path)) == 3


@pytest.mark.parametrize("name", list(FAMILIES))
def test_validation_and_test_seeds_load_too(tmp_path, name):
    for split in ("validation", "test"):
        first = SPLITS[split].first
        for seed in (first, first + 1):
            assert load_scenario(write_scenario(generate(name, split, seed), tmp_path)).target.script


@pytest.mark.parametrize("name", list(FAMILIES))
def test_generation_is_deterministic_to_the_byte(tmp_path, name):
    a, b = tmp_path / "a", tmp_path / "b"
    write_scenario(generate(name, "validation", 10_007), a)
    write_scenario(generate(name, "validation", 10_007), b)
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert len(files) == 3  # the scenario, its map YAML and PGM
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes()
    other = tmp_path / "c"
    write_scenario(generate(name, "validation", 10_008), other)
    assert next(other.glob("*.yaml")).read_text() != next(a.glob("*.yaml")).read_text()


def test_families_differ_for_the_same_seed():
    texts = {generate(name, "test", 20_000).draft.summary for name in FAMILIES}
    assert len(texts) == len(FAMILIES)


def test_family_behaviours_are_in_the_scripts():
    up = generate("stand_up", "train", 3).draft.target.script
    kinds = [type(a) for a in up]
    assert kinds == [Walk, Sit, StandUp, Walk, Sit]
    first = up[1]
    assert isinstance(first, Sit) and 5.0 <= first.duration_s <= 60.0 and math.isinf(up[4].duration_s)
    for seed in range(20):
        d = generate("pass_by", "train", seed).draft
        assert not any(isinstance(a, Sit) for a in d.target.script)
        if "(close," in d.summary:
            path = densify([p for a in d.target.script if isinstance(a, Walk) for p in a.waypoints_xy_m])
            assert min(float(seat_distance_m(s, path).min()) for s in d.seats) <= 0.5
    crowd = [len(generate("crowd", "train", s).draft.others) for s in range(20)]
    assert min(crowd) >= 3 and max(crowd) <= 8
    for seed in range(10):
        d = generate("cramped", "train", seed).draft
        x0, x1, y0, y1 = d.canvas.grid().extent_m
        assert d.canvas.size_m == (pytest.approx(x1 - x0), pytest.approx(y1 - y0))
        assert 1.8 <= float(d.summary.split(" m ")[0]) <= 2.5


def test_unknown_family_lists_the_known_ones():
    with pytest.raises(ScenarioGenerationError, match="known: open_room, turn_back"):
        family("nope")


def test_seeds_outside_the_split_are_refused():
    assert seeds("test", None, 3) == range(20_000, 20_003)
    with pytest.raises(ScenarioGenerationError, match="test split"):
        seeds("test", 5, 1)
    with pytest.raises(ScenarioGenerationError, match="train split"):
        seeds("train", 9_999, 2)
    with pytest.raises(ScenarioGenerationError, match="not in the validation split"):
        generate("bench", "validation", 0)


def _draft(target_walk: list[tuple[float, float]], seat_xy: tuple[float, float] = (4.0, 4.0)) -> Draft:
    canvas, _ = hall_canvas(8.0, 8.0)
    seat = chair("chair1", *seat_xy, 0.0)
    robot, start = pose(1.0, 1.0, 0.0), pose(2.0, 1.0, 0.0)
    target = person("target", start, [walk(target_walk), sit("chair1")])
    return Draft(canvas, (seat,), robot, target, (), 30.0, "test")


def test_checks_accept_a_clear_draw_and_name_what_is_wrong():
    check_draft(_draft([(5.5, 2.0)]))  # approached from in front-right: clear
    with pytest.raises(Invalid, match="walk passes"):
        check_draft(_draft([(3.0, 4.0)]))  # from behind, straight through the chair
    canvas, _ = hall_canvas(8.0, 8.0)
    canvas.block_box(4.0, 4.0, 1.0, 1.0, 0.0)  # a table where the chair is
    with pytest.raises(Invalid, match="stands on an obstacle"):
        Scene(canvas, (chair("chair1", 4.0, 4.0, 0.0),))
    canvas, _ = hall_canvas(8.0, 8.0)
    canvas.block_box(6.0, 4.0, 0.2, 8.2, 0.0)  # a wall cutting the room in two: the seat behind it
    draft = _draft([(7.2, 1.0)], seat_xy=(7.0, 4.0))
    blocked = Draft(canvas, draft.seats, draft.robot_start, draft.target, (), 30.0, "test")
    with pytest.raises(Invalid):
        check_draft(blocked)
