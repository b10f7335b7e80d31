"""The stand-up measures of a sitting episode, their summary, and the safety benchmark's target check."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from attendant.experiments.attending_metrics import MetricsConfig, TrialLog
from attendant.experiments.safety_bench import TARGETS, SafetyBenchConfig, _check
from attendant.experiments.standing import stand_up_summary
from attendant.experiments.trial import TrialResult, sitting_episodes
from attendant.types import HumanState

W, S, U = HumanState.WALKING, HumanState.SITTING, HumanState.STANDING
DT = 0.05


def _log() -> tuple[TrialLog, tuple[HumanState, ...]]:
    """Sits at rows 50-99, rises 100-119, walks on from 120; the robot waits 0.6 m away, makes room at 110-115."""
    n = 200
    t = np.arange(n) * DT
    target = np.tile([0.0, 0.0], (n, 1))
    target[120:, 0] = (np.arange(n - 120) + 1) * 0.06  # walks along +x from row 120
    robot = np.tile([0.6, 0.0], (n, 1))
    robot[110:116, 1] = -np.linspace(0.0, 0.9, 6)  # steps off to (0.6, -0.9): 1.08 m from the legs at row 115
    robot[116:, 1] = -0.9
    robot[130:, 0] = 0.6 + (np.arange(n - 130) + 1) * 0.03  # follows from row 130
    truth = (W,) * 50 + (S,) * 50 + (U,) * 20 + (W,) * 80
    states = (W,) * 60 + (S,) * 45 + (U,) * 20 + (W,) * 75  # recognised: sitting 60-104, walking from 125
    log = TrialLog(
        stamps_s=t,
        robot_xy_m=robot,
        target_xy_m=target,
        target_yaw_rad=np.zeros(n),
        target_state=truth,
        others_xy_m=np.zeros((n, 0, 2)),
        clearance_m=np.ones(n),
        collided=np.zeros(n, dtype=bool),
    )
    return log, states


def test_a_stand_up_is_timed_from_the_hips_leaving_the_seat() -> None:
    log, states = _log()
    (episode,) = sitting_episodes(log, states, (None,) * len(states), MetricsConfig())
    assert episode["stood_at_s"] == pytest.approx(100 * DT)
    assert episode["standing_recognised_after_s"] == pytest.approx(5 * DT)  # recognised at row 105
    assert episode["at_hold_after_s"] == pytest.approx(15 * DT)  # 1.0 m apart first at row 115
    assert episode["walked_at_s"] == pytest.approx(120 * DT)
    # moved over 0.2 m from where it stood at row 120 (recognising them as walking) at row 136
    assert episode["following_after_s"] == pytest.approx(16 * DT)


def test_a_robot_that_never_moves_is_at_the_hold_distance_only_once_the_person_walked_off() -> None:
    log, states = _log()
    still = replace(log, robot_xy_m=np.tile([0.6, 0.0], (len(states), 1)))
    (episode,) = sitting_episodes(still, states, (None,) * len(states), MetricsConfig())
    assert episode["at_hold_after_s"] == pytest.approx(46 * DT)  # their legs 1.6 m along at row 146
    assert episode["following_after_s"] is None
    assert stand_up_summary([_result(False, (episode,))])["never_following_again"] == 1


def _result(adaptive: bool, sittings: tuple[dict[str, object], ...]) -> TrialResult:
    log, states = _log()
    return TrialResult(
        "s", 0, adaptive, "settled", {}, log, np.zeros((0, 2)), states, None, None, None, 1.0, 0.5, 2.0, math.nan,
        1.0, 1.0, np.zeros(0), 10.0, 1.0, sittings,
    )  # fmt: skip


def test_the_summary_counts_recall_only_over_recognised_sittings_of_the_adaptive_robot() -> None:
    seen = {"stood_at_s": 5.0, "recognised_at_s": 3.0, "standing_recognised_after_s": 0.3, "at_hold_after_s": 0.8,
            "walked_at_s": 6.0, "following_after_s": 1.0}  # fmt: skip
    missed = {**seen, "standing_recognised_after_s": None, "at_hold_after_s": None}
    unseen = {**seen, "recognised_at_s": None, "standing_recognised_after_s": None}
    still_seated = {**seen, "stood_at_s": None}
    results = [_result(True, (seen, still_seated)), _result(True, (missed,)), _result(True, (unseen,)),
               _result(False, (seen,))]  # fmt: skip
    summary = stand_up_summary(results)
    assert summary["stand_ups"] == 4  # the still-seated episode is no stand-up
    assert summary["recognised"] == 1 and summary["recall"] == pytest.approx(0.5)  # of the two it had seen sit
    assert summary["recognition_latency"]["median_s"] == pytest.approx(0.3)
    assert summary["at_hold_distance"]["count"] == 3 and summary["never_at_hold_distance"] == 1
    assert summary["at_hold_distance_adaptive"]["count"] == 2
    assert summary["following_again"]["count"] == 4


def test_targets_are_checked_in_their_direction_and_missing_figures_say_nothing() -> None:
    checked = _check({"contacts_robot_at_fault": 1.0, "stand_up_recall": 0.99, "shipped_realtime_factor": 9.0})
    assert checked["contacts_robot_at_fault"]["met"] is False
    assert checked["stand_up_recall"]["met"] is True
    assert checked["shipped_realtime_factor"]["met"] is False
    assert checked["shipped_collisions"]["met"] is None
    assert set(checked) == set(TARGETS)


def test_a_bad_benchmark_configuration_names_what_is_wrong() -> None:
    with pytest.raises(Exception, match="nowhere"):
        SafetyBenchConfig(families=("nowhere",))
    with pytest.raises(Exception, match="split"):
        SafetyBenchConfig(split="holdout")
    with pytest.raises(ValueError, match="per_family"):
        SafetyBenchConfig(per_family=0)
