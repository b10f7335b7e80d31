"""The re-lock benchmark: its cases, its measures on synthetic logs, and ``attendant bench relock`` on one case."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from attendant.cli import main
from attendant.evaluation.tracking.relock import (
    KINDS,
    LEG_RADIUS_M,
    CaseResult,
    RelockConfig,
    _Log,
    _longest_spell,
    case_seeds,
    draw_case,
    leg_visibility,
    measure_case,
    relock_figures,
)
from attendant.types import LaserScan, LockState, Pose2D


def test_cases_are_drawn_the_same_from_a_seed_and_everyone_starts_on_the_floor() -> None:
    cases = [draw_case(s) for s in range(20)]
    again = draw_case(7)
    assert again.scenario.description == cases[7].scenario.description
    assert [p.start for p in again.scenario.others] == [p.start for p in cases[7].scenario.others]
    assert {c.kind for c in cases} == set(KINDS)
    assert {c.bystanders for c in cases} == {1, 2, 3}
    for c in cases:
        sc = c.scenario
        starts = np.array([[p.start.x_m, p.start.y_m] for p in (sc.target, *sc.others)] + [[0.0, 0.0]])
        starts[-1] = (sc.robot_start.x_m, sc.robot_start.y_m)
        assert sc.grid.is_free(starts).all(), c.scenario.description
        gap = math.hypot(sc.target.start.x_m - sc.robot_start.x_m, sc.target.start.y_m - sc.robot_start.y_m)
        assert 2.39 <= gap <= 3.01
        assert (c.stop_s > 0.0) == (c.kind == "stand_between")


def _scan(circles: list[tuple[float, float]], num_beams: int = 1081) -> LaserScan:
    """A scan from the origin (facing +x, 270 deg) of discs of radius LEG_RADIUS_M at ``circles`` (m)."""
    angles = -0.75 * math.pi + np.arange(num_beams) * (1.5 * math.pi / (num_beams - 1))
    r = np.full(num_beams, np.inf)
    for cx, cy in circles:
        b = cx * np.cos(angles) + cy * np.sin(angles)
        disc = b * b - (cx * cx + cy * cy - LEG_RADIUS_M**2)
        hit = (disc >= 0) & (b > 0)
        r = np.where(hit, np.minimum(r, b - np.sqrt(np.where(hit, disc, 0.0))), r)
    return LaserScan(
        0.0, "laser", float(angles[0]), float(angles[1] - angles[0]), 0.05, 30.0, r, Pose2D(0.0, 0.0, 0.0), 0.3
    )


def test_leg_visibility_sees_a_person_in_the_open_and_not_one_behind_another() -> None:
    target = np.array([[3.0, -0.1], [3.0, 0.1]])
    aside = np.array([[1.5, 1.0], [1.5, 1.2]])
    ahead = np.array([[1.5, -0.05], [1.5, 0.05]])  # legs together, on the line of sight
    robot = Pose2D(0.0, 0.0, 0.0)
    seen = leg_visibility([_scan([*target, *aside])], robot, [target, aside], 0.15)
    assert seen.shape == (2, 2) and (seen > 0.8).all()
    hidden = leg_visibility([_scan([*target, *ahead])], robot, [target, ahead], 0.15)
    assert hidden[0].max() < 0.5 and (hidden[1] > 0.8).all()
    waist = _scan([*target])
    waist = LaserScan(0.0, "w", waist.angle_min_rad, waist.angle_increment_rad, 0.05, 30.0, waist.ranges_m, None, 0.95)
    assert (leg_visibility([waist], robot, [target], 0.15) == 0.0).all()  # a waist-height scan sees no legs


def test_the_longest_hidden_spell_bridges_short_glimpses() -> None:
    t = [0.1 * k for k in range(30)]
    hidden = [False] * 5 + [True] * 10 + [False] * 3 + [True] * 5 + [False] * 7  # a 0.3 s glimpse
    assert _longest_spell(hidden, t, 0.5) == (5, 23)
    assert _longest_spell(hidden, t, 0.2) == (5, 15)
    assert _longest_spell([False] * 5, t[:5], 0.5) is None


def _log(rows: list[tuple[LockState, int, int | None, bool, float]]) -> _Log:
    """A log at 10 Hz from ``(state, on whom, track id, target hidden, robot speed)`` per update."""
    log = _Log()
    for k, (state, on, track_id, hidden, speed) in enumerate(rows):
        log.stamps_s.append(0.1 * k)
        log.states.append(state)
        log.on.append(on)
        log.ids.append(track_id)
        log.hidden.append(hidden)
        log.speed_mps.append(speed)
        log.robot_xy_m.append((speed * 0.1 * k, 0.0))  # moving at ``speed`` (roughly)
    return log


L, C, X = LockState.LOCKED, LockState.COASTING, LockState.LOST


def test_a_case_is_measured_from_its_log() -> None:
    case = draw_case(0)
    rows = [(L, 0, 1, False, 1.0)] * 10  # locked, the robot following at 1 m/s
    rows += [(C, 0, 1, True, 1.0)] * 5 + [(C, 0, 1, True, 0.5)] * 5 + [(X, -1, 1, True, 0.0)] * 20  # 3 s hidden
    rows += [(X, -1, 1, False, 0.0)] * 4 + [(L, 0, 7, False, 0.8)] * 6  # re-locked 0.4 s after it ended
    r = measure_case(case, RelockConfig(), _log(rows), 1)
    assert r.first_on_target and r.first_lock_s == 0.0
    assert r.occlusion == pytest.approx((1.0, 3.9)) and r.hidden_share == 1.0
    assert r.relock_after_s == pytest.approx(0.5)
    assert r.loss_s == pytest.approx(1.0) and r.lost_s == pytest.approx(2.0) and r.rest_after_s == pytest.approx(1.0)
    assert r.loss_speed_mps == 1.0 and r.after_speed_mps == 0.5
    assert r.wrong_lock_updates == 0 and r.wrong_by is None and r.reacquisitions == 1


def test_a_wrong_lock_is_told_apart_by_whose_track_moved() -> None:
    case = draw_case(0)
    start = [(L, 0, 1, False, 1.0)] * 5 + [(C, 0, 1, True, 1.0)] * 25
    swapped = measure_case(case, RelockConfig(), _log(start + [(L, 2, 1, False, 1.0)] * 5), 0)
    handed = measure_case(case, RelockConfig(), _log(start + [(L, 1, 4, False, 1.0)] * 5), 1)
    assert swapped.wrong_by == "tracker" and swapped.wrong_lock_updates == 5
    assert handed.wrong_by == "lock" and handed.wrong_lock_s == pytest.approx(3.0)
    assert swapped.relocked_s is None and swapped.rest_after_s is None  # it never stopped before the wrong lock


def test_the_figures_pool_two_to_five_second_occlusions_of_cases_locked_on_the_target() -> None:
    def result(seed: int, occ: float, relock: float | None, wrong: int = 0, first_on: bool = True) -> CaseResult:
        return CaseResult(
            seed,
            KINDS[seed % 2],
            1,
            first_lock_s=0.2,
            first_on_target=first_on,
            occlusion=(2.0, 2.0 + occ),
            relocked_s=None if relock is None else 2.0 + occ + relock,
            wrong_lock_updates=wrong,
            wrong_by="tracker" if wrong else None,
            loss_s=2.1,
            rest_s=2.4 if seed < 2 else None,
        )

    results = [
        result(0, 3.0, 0.2),
        result(1, 2.5, 0.6),
        result(2, 4.0, None, wrong=10),
        result(3, 1.0, 0.0),  # too short
        result(4, 6.0, 0.1),  # too long
        result(5, 3.0, 0.1, first_on=False),  # locked on someone else first
        result(6, 3.0, 2.5),  # re-locked too late
    ]
    fig = relock_figures(results, RelockConfig())
    scored = fig["scored"]
    assert fig["occlusions"] == {"under_2_s": 1, "2_to_5_s": 4, "over_5_s": 1}
    assert fig["cases_first_lock_not_on_target"] == 1
    assert scored["cases"] == 4 and scored["relocked"] == 2 and scored["relocked_fraction"] == 0.5
    assert scored["relock_s_median"] == pytest.approx(0.6) and scored["wrong_target_cases"] == 1
    assert fig["wrong_target_all_cases"] == {"cases": 1, "by_lock": 0, "by_tracker": 1, "seeds": [2]}
    loss = fig["after_the_loss"]
    assert loss["losses"] == 4 and loss["at_rest_within"] == 2 and loss["not_at_rest_before_relock"] == 2
    assert [f["seed"] for f in fig["failures"]] == [2, 6]


def test_seeds_stay_inside_their_split() -> None:
    assert case_seeds("validation", 3) == range(10000, 10003)
    assert case_seeds("test", 2, 20005) == range(20005, 20007)
    with pytest.raises(ValueError, match="not all in the train split"):
        case_seeds("train", 5, 9998)
    with pytest.raises(ValueError, match="unknown split"):
        case_seeds("dev", 1)


def test_bench_relock_runs_the_whole_stack_on_one_case(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "relock", "--split", "train", "--cases", "1", "--jobs", "1", "--json", "--quiet"]) == 0
    fig = json.loads(capsys.readouterr().out)
    assert fig["split"] == "train" and fig["seeds"] == [0, 0] and fig["cases"] == 1
    assert fig["cases_never_locked"] == 0 and fig["cases_first_lock_not_on_target"] == 0
    assert sum(fig["occlusions"].values()) == 1
    assert set(fig["after_the_loss"]) >= {"losses", "at_rest_within", "rest_after_loss_s_median"}
