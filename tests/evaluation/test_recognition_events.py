"""Recognition events: found in true states, matched to recognised transitions, scored per kind and in total."""

from __future__ import annotations

import numpy as np
import pytest

from attendant.evaluation.recognition.events import (
    EventConfig,
    event_scores,
    match_events,
    recognised_events,
    truth_events,
)
from attendant.evaluation.recognition.records import STATE_CODES
from attendant.recognition.state_machine import Transition
from attendant.types import HumanState

DT = 0.1
W, S, T = (STATE_CODES.index(s) for s in (HumanState.WALKING, HumanState.STANDING, HumanState.SITTING))


def _states() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stand 1 s, walk 3 s, stop 2 s, walk 2 s, pause 0.5 s, walk 2 s, sit down (4 s), seated 5 s, rise 1.6 s, walk 3 s.

    Times (s), true states, true speeds (1 m/s walking, else 0).
    """
    parts = [(S, 1.0), (W, 3.0), (S, 2.0), (W, 2.0), (S, 0.5), (W, 2.0), (S, 4.0), (T, 5.0), (S, 1.6), (W, 3.0)]
    state = np.concatenate([np.full(round(d / DT), code) for code, d in parts]).astype(np.int64)
    return DT * np.arange(state.size), state, np.where(state == W, 1.0, 0.0)


def test_true_events_of_a_script() -> None:
    truth = truth_events(*_states(), EventConfig())
    got = [(e.kind, round(e.stamp_s, 1)) for e in truth.events]
    # stop at 4.0, start at 6.0; the 0.5 s pause is no stop; arrival at the seat 10.5, hips on it 14.5; up at 19.5
    assert got == [("stop", 4.0), ("start", 6.0), ("sit_down", 10.5), ("stand_up", 19.5)]
    sit = truth.events[2]
    assert sit.reference_s == pytest.approx(14.5) and sit.lo_s == pytest.approx(8.5) and sit.hi_s == pytest.approx(17.5)
    quiet = truth.ignore["stop"]
    assert any(lo <= 8.0 <= hi for lo, hi in quiet)  # the short pause
    assert any(lo <= 12.0 <= hi for lo, hi in quiet)  # turning and lowering at the seat
    assert any(lo <= 21.5 <= hi for lo, hi in quiet)  # rising, then setting off from the seat
    assert any(lo <= 0.5 <= hi for lo, hi in quiet)  # before the first set-off
    assert truth.ignore["sit_down"] == ()


def test_matching_counts_hits_false_positives_misses_and_latency() -> None:
    truth = truth_events(*_states(), EventConfig())
    found = [
        ("stop", 4.9),  # hit, 0.9 s late
        ("start", 9.5),  # after the short pause: ignored, neither hit nor false
        ("stop", 8.0),  # ignored too
        ("sit_down", 10.0),  # hit, 0.5 s before the arrival
        ("sit_down", 1.5),  # false: nobody sits there
        ("stand_up", 30.0),  # too late: false, and the stand-up is missed
    ]
    tallies = match_events(truth, found)
    assert (tallies["stop"].tp, tallies["stop"].fp, tallies["stop"].fn) == (1, 0, 0)
    assert tallies["stop"].latencies_s == [pytest.approx(0.9)]
    assert (tallies["start"].tp, tallies["start"].fp, tallies["start"].fn) == (0, 0, 1)
    assert (tallies["sit_down"].tp, tallies["sit_down"].fp) == (1, 1)
    assert tallies["sit_down"].latencies_s == [pytest.approx(-0.5)]
    assert tallies["sit_down"].reference_latencies_s == [pytest.approx(-4.5)]
    assert (tallies["stand_up"].tp, tallies["stand_up"].fp, tallies["stand_up"].fn) == (0, 1, 1)
    scores = event_scores(tallies)
    # total: 2 hits, 2 false, 2 misses
    assert scores["total_precision"] == pytest.approx(0.5) and scores["total_recall"] == pytest.approx(0.5)
    assert scores["events"]["stop"]["latency_median_s"] == pytest.approx(0.9)
    assert scores["events"]["start"]["latency_median_s"] is None and scores["events"]["start"]["f1"] == 0.0


def test_left_out_events_are_neither_hits_nor_misses() -> None:
    truth = truth_events(*_states(), EventConfig())
    found = [("stop", 4.5), ("sit_down", 11.0)]
    only_sits = match_events(truth, found, keep=lambda ev: ev.kind == "sit_down")
    assert (only_sits["stop"].tp, only_sits["stop"].fp, only_sits["stop"].fn) == (0, 0, 0)
    assert (only_sits["start"].fn, only_sits["stand_up"].fn, only_sits["sit_down"].tp) == (0, 0, 1)


def test_one_recognition_matches_one_event_the_nearest() -> None:
    truth = truth_events(*_states(), EventConfig())
    tallies = match_events(truth, [("sit_down", 10.4), ("sit_down", 10.6)])
    assert (tallies["sit_down"].tp, tallies["sit_down"].fp) == (1, 1)


def test_transitions_become_events() -> None:
    log = [
        Transition(0.1, HumanState.INITIAL, HumanState.WALKING, "started"),
        Transition(2.0, HumanState.WALKING, HumanState.STANDING, "stopped"),
        Transition(3.0, HumanState.STANDING, HumanState.WALKING, "moving"),
        Transition(5.0, HumanState.WALKING, HumanState.SITTING, "hcrf_sit"),
        Transition(9.0, HumanState.SITTING, HumanState.STANDING, "rising"),
        Transition(10.0, HumanState.STANDING, HumanState.WALKING, "moving"),
    ]
    assert recognised_events(log) == [
        ("stop", 2.0),
        ("start", 3.0),
        ("sit_down", 5.0),
        ("stand_up", 9.0),
        ("start", 10.0),
    ]


def test_an_episode_that_ends_in_a_stop_has_no_start() -> None:
    state = np.concatenate([np.full(30, W), np.full(25, S)]).astype(np.int64)
    truth = truth_events(DT * np.arange(state.size), state, np.where(state == W, 1.0, 0.0), EventConfig())
    assert [e.kind for e in truth.events] == ["stop"]
    state = np.concatenate([np.full(35, W), np.full(5, S)]).astype(np.int64)
    short = truth_events(DT * np.arange(40), state, np.where(state == W, 1.0, 0.0), EventConfig())
    assert short.events == ()  # stopped 0.4 s when the episode ends: not (yet) a stop


def test_standing_still_mid_walk_is_a_stop() -> None:
    """A person who notices the robot waits for it in the middle of a walk: walking to the simulator, a stop here."""
    state = np.full(80, W, dtype=np.int64)
    speed = np.concatenate([np.full(30, 1.0), np.full(20, 0.02), np.full(30, 1.0)])
    truth = truth_events(DT * np.arange(80), state, speed, EventConfig())
    assert [(e.kind, round(e.stamp_s, 1)) for e in truth.events] == [("stop", 3.0), ("start", 5.0)]
