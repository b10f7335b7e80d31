"""The existence test: signal and kinematic evidence, misses, bounds, and what the tracker reports."""

from __future__ import annotations

import math

import numpy as np
import pytest

from attendant.tracking.existence import (
    ExistenceConfig,
    kinematic_log_odds,
    probability,
    score_log_odds,
    update_log_odds,
)
from attendant.tracking.tracker import PeopleTracker, TrackerConfig
from attendant.types import Detection, DetectionKind


def test_a_score_at_the_prior_is_no_evidence_and_others_are_its_log_odds_ratio() -> None:
    cfg = ExistenceConfig(prior=0.2)
    ev = score_log_odds(np.array([0.2, 0.5, 0.9]), cfg)
    assert ev[0] == pytest.approx(0.0, abs=1e-12)
    assert ev[1] == pytest.approx(math.log(4.0))
    assert ev[2] == pytest.approx(math.log(9.0) + math.log(4.0))


def test_kinematic_term_is_the_gaussian_density_over_the_clutter_density() -> None:
    cfg = ExistenceConfig(clutter_density_per_m2=0.5)
    sigma2 = 0.04
    s = np.array([np.eye(2) * sigma2, np.eye(2) * sigma2])
    nu = np.array([[0.0, 0.0], [0.2, 0.0]])
    ev = kinematic_log_odds(nu, s, cfg)
    peak = -math.log(2.0 * math.pi * sigma2) - math.log(0.5)
    assert ev[0] == pytest.approx(peak)
    assert ev[1] == pytest.approx(peak - 0.5 * 0.2**2 / sigma2)
    assert np.all(kinematic_log_odds(nu, s, ExistenceConfig(clutter_density_per_m2=math.inf)) == 0.0)


def test_misses_lower_the_log_odds_by_the_miss_probability_within_the_bounds() -> None:
    cfg = ExistenceConfig(detection_probability=0.75, max_log_odds=3.0)
    log_odds = np.array([0.0, 2.9, -2.9])
    visible = np.array([True, True, True])
    out = update_log_odds(log_odds, np.array([False, True, False]), np.array([9.0, 9.0, 9.0]), visible, cfg)
    assert out[0] == pytest.approx(math.log(0.25))
    assert out[1] == 3.0 and out[2] == -3.0
    hidden = update_log_odds(log_odds, np.zeros(3, dtype=bool), np.zeros(3), np.zeros(3, dtype=bool), cfg)
    assert np.array_equal(hidden, log_odds)
    assert probability(np.array([0.0]))[0] == pytest.approx(0.5)


@pytest.mark.parametrize(
    "name, kwargs",
    [("prior", {"prior": 1.0}), ("p_D", {"detection_probability": 0.0}), ("clutter", {"clutter_density_per_m2": 0.0})],
)
def test_invalid_parameters_are_rejected(name: str, kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        ExistenceConfig(**kwargs)


def _legs(t: float, x: float, score: float) -> list[Detection]:
    return [Detection(t, "laser", x, y, score, DetectionKind.LEG) for y in (-0.12, 0.12)]


def test_a_track_is_reported_while_its_evidence_holds_and_not_when_fed_by_clutter() -> None:
    cfg = TrackerConfig(confirm_hits=1)
    person = PeopleTracker(cfg)
    for k in range(10):
        person.update(_legs(0.1 * k, 2.0, 0.9), 0.1 * k)
    assert len(person.reported(math.inf, 0.5)) == 1
    assert person.reported(math.inf, 0.5)[0].confidence > 0.95
    # With p_D = 0.5 and |L| <= 4, six misses in a row bring a certain track below 0.5.
    for k in range(10, 15):
        person.update([], 0.1 * k)
    assert len(person.reported(math.inf, 0.5)) == 1
    person.update([], 1.5)
    assert person.reported(math.inf, 0.5) == [] and len(person.all_tracks()) == 1

    # A wall fragment: one good-looking scan, then the classifier's low scores at the same place.
    clutter = PeopleTracker(cfg)
    clutter.update(_legs(0.0, 3.0, 0.6), 0.0)
    assert len(clutter.reported(math.inf, 0.5)) == 1
    for k in range(1, 10):
        clutter.update(_legs(0.1 * k, 3.0, 0.12), 0.1 * k)
    assert clutter.reported(math.inf, 0.5) == [] and len(clutter.all_tracks()) == 1
