"""The ``hesitate`` family: every beat and ending is drawn, the draws are valid and repeatable, the hard cases are there."""

from __future__ import annotations

import math

import numpy as np

from attendant.scenarios.checks import PASSING_M, path_points, polyline_distance_m, seat_distance_m
from attendant.scenarios.generate import generate
from attendant.world.scenario import Sit, Stand, StandUp, Walk


def test_hesitate_draws_every_beat_and_ending() -> None:
    summaries = [generate("hesitate", "train", s).draft.summary for s in range(60)]
    for beat in ("stop at seat", "turn at", "slow", "stop"):
        assert any(beat in s for s in summaries), beat
    assert any("after a stop" in s for s in summaries)
    assert any("stands up and walks off" in s for s in summaries)
    assert any("walks off" in s and "sits" not in s for s in summaries)
    assert generate("hesitate", "test", 20003).draft.summary == generate("hesitate", "test", 20003).draft.summary


def test_hesitate_scripts_hold_the_hard_cases() -> None:
    slow, stops, rises, turns = [], 0, 0, 0
    for seed in range(40):
        d = generate("hesitate", "validation", 10000 + seed).draft
        script = d.target.script
        seats = {s.seat_id: s for s in d.seats}
        assert isinstance(script[0], Walk)
        slow += [a.speed_mps for a in script if isinstance(a, Walk) and a.speed_mps is not None]
        stops += sum(isinstance(a, Stand) and not math.isinf(a.duration_s) for a in script)
        rises += sum(isinstance(a, StandUp) for a in script)
        path = path_points(d.target, seats)
        if "turn at" in d.summary:
            turns += 1
            assert min(float(seat_distance_m(s, path).min()) for s in d.seats) < 1.3  # the turn is in front of a seat
        for other in d.others:  # bystanders stand off the target's path
            assert polyline_distance_m(path, (other.start.x_m, other.start.y_m)) >= PASSING_M
        sits = [a for a in script if isinstance(a, Sit)]
        assert len(sits) <= 1 and all(a.seat_id in seats for a in sits)
    assert slow and min(slow) >= 0.3 and max(slow) <= 0.6
    assert stops >= 10 and rises >= 3 and turns >= 5
    assert np.isfinite(generate("hesitate", "test", 20000).draft.duration_s)
