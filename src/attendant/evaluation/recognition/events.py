"""Recognition events: the ground truth's sit-downs, stand-ups, stops and starts, and scoring recognised ones against them.

From the simulator's true states of the target (``STATE_CODES`` per frame):

- ``sit_down``: a SITTING run; the moment is the *arrival* at the seat (the end of the walk to
  it, where the person starts to turn, step back and lower themselves); the hips reach the seat
  about 4-5 s later (``reference_s``). A recognition from :data:`EventConfig.sit_window_s`
  before the arrival to after the hips reach the seat counts.
- ``stand_up``: the end of a SITTING run, the moment the hips leave the seat.
- ``stop``: a standstill (true speed below ``still_speed_mps``, not seated) of at least
  ``min_stop_s`` that is not part of sitting down or standing up; its moment is its first
  frame. ``start``: the first frame after such a stop at ``still_speed_mps`` or faster. The
  simulator's own state is not used here: a person who notices the robot may stand still in
  the middle of a walk (WALKING in the simulator) until the way is clear, and that is a stop.

The target's first set-off is not an event (the recogniser starts in INITIAL), and a
recognised stop or start while someone sits down, stands up, pauses for less than
``min_stop_s`` or has not set off yet is neither matched nor false (the ``ignore`` spans).
A recognised event matches the unmatched true event of its kind whose window holds it, the
nearest in time; unmatched recognitions are false positives, unmatched true events misses.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.encounters import runs
from attendant.evaluation.recognition.records import STATE_CODES
from attendant.recognition.state_machine import Transition
from attendant.types import FloatArray, HumanState

EVENT_KINDS = ("sit_down", "stand_up", "stop", "start")
"""The events scored, in report order."""

_WALKING = STATE_CODES.index(HumanState.WALKING)
_STANDING = STATE_CODES.index(HumanState.STANDING)
_SITTING = STATE_CODES.index(HumanState.SITTING)


@dataclass(frozen=True)
class EventConfig:
    """What counts as an event and how close a recognition must come (durations s, windows relative to the moment).

    Attributes:
        still_speed_mps: slower than this (true speed, m/s) a person stands still.
        min_stop_s: a standstill this long or longer is a stop.
        sit_window_s: a sit-down is matched from ``[0]`` before the arrival to ``[1]`` after the hips reach the seat.
        stand_window_s, stop_window_s, start_window_s: the windows around the other moments.
        tracked_span_s: the span around an event in which the recogniser-only figure asks for a track.
        tracked_share: the share of that span's frames whose track must be measured and on the target.
    """

    still_speed_mps: float = 0.1
    min_stop_s: float = 1.0
    sit_window_s: tuple[float, float] = (-2.0, 3.0)
    stand_window_s: tuple[float, float] = (-0.5, 5.0)
    stop_window_s: tuple[float, float] = (-1.0, 3.0)
    start_window_s: tuple[float, float] = (-0.5, 3.0)
    tracked_span_s: tuple[float, float] = (-1.0, 1.5)
    tracked_share: float = 0.5


@dataclass(frozen=True)
class TrueEvent:
    """One ground-truth event: its kind, moment (s), the window a recognition must fall in (s), a second reference (s)."""

    kind: str
    stamp_s: float
    lo_s: float
    hi_s: float
    reference_s: float


@dataclass(frozen=True)
class EventTruth:
    """An episode's true events, and per kind the spans (s) where recognitions of that kind are ignored."""

    events: tuple[TrueEvent, ...]
    ignore: dict[str, tuple[tuple[float, float], ...]]


def truth_events(t: FloatArray, state: NDArray[np.int64], speed: FloatArray, cfg: EventConfig) -> EventTruth:
    """The events of one target's true states ``(N,)`` and speeds ``(N,)`` (m/s) at times ``t`` ``(N,)`` (s).

    See the module docstring.
    """
    n = t.shape[0]
    events: list[TrueEvent] = []
    quiet: list[tuple[float, float]] = []  # no stop or start is scored here
    walking = np.flatnonzero(state == _WALKING)
    moving = np.flatnonzero(speed >= cfg.still_speed_mps)
    quiet.append((-math.inf, (float(t[moving[0]]) if moving.size else math.inf) + 1.5))
    busy = np.zeros(n, dtype=bool)  # sitting down, seated, standing up
    for a, b in runs(state == _SITTING):
        before = walking[walking < a]
        first = before[-1] + 1 if before.size else a
        arrive, seated = float(t[first]), float(t[a])
        lo, hi = cfg.sit_window_s
        events.append(TrueEvent("sit_down", arrive, arrive + lo, seated + hi, seated))
        quiet.append((arrive - 1.0, seated + 2.0))
        last = b
        if b < n:
            up = float(t[b])
            lo, hi = cfg.stand_window_s
            events.append(TrueEvent("stand_up", up, up + lo, up + hi, up))
            after = walking[walking >= b]
            last = int(after[0]) if after.size else n
            quiet.append((up - 0.5, (float(t[last]) if last < n else up + 5.0) + 2.5))
        busy[first:last] = True
    for a, b in runs((speed < cfg.still_speed_mps) & ~busy):
        if a == 0 or (b < n and busy[b]) or busy[a - 1]:
            continue  # the first standstill, or next to sitting down or standing up
        end = float(t[b]) if b < n else float(t[-1])
        if end - float(t[a]) < cfg.min_stop_s:
            quiet.append((float(t[a]) - 0.5, end + 2.0))
            continue
        lo, hi = cfg.stop_window_s
        events.append(TrueEvent("stop", float(t[a]), float(t[a]) + lo, float(t[a]) + hi, float(t[a])))
        if b < n:
            lo, hi = cfg.start_window_s
            events.append(TrueEvent("start", end, end + lo, end + hi, end))
    quiet_spans = tuple(quiet)
    return EventTruth(
        tuple(sorted(events, key=lambda e: e.stamp_s)),
        {"sit_down": (), "stand_up": (), "stop": quiet_spans, "start": quiet_spans},
    )


def recognised_events(transitions: Iterable[Transition]) -> list[tuple[str, float]]:
    """The events in a state machine's log: ``(kind, stamp_s)`` (transitions out of INITIAL are none)."""
    out: list[tuple[str, float]] = []
    for tr in transitions:
        if tr.to_state is HumanState.SITTING:
            out.append(("sit_down", tr.stamp_s))
        elif tr.from_state is HumanState.SITTING:
            out.append(("stand_up", tr.stamp_s))
        elif tr.from_state is HumanState.WALKING and tr.to_state is HumanState.STANDING:
            out.append(("stop", tr.stamp_s))
        elif tr.from_state is HumanState.STANDING and tr.to_state is HumanState.WALKING:
            out.append(("start", tr.stamp_s))
    return out


@dataclass
class Tally:
    """Counts of one event kind: true positives, false positives, misses, and latencies (s) of the matches."""

    tp: int = 0
    fp: int = 0
    fn: int = 0
    latencies_s: list[float] = field(default_factory=list)
    reference_latencies_s: list[float] = field(default_factory=list)

    def add(self, other: Tally) -> None:
        """Add ``other``'s counts and latencies to these."""
        self.tp, self.fp, self.fn = self.tp + other.tp, self.fp + other.fp, self.fn + other.fn
        self.latencies_s += other.latencies_s
        self.reference_latencies_s += other.reference_latencies_s


def match_events(
    truth: EventTruth, recognised: Sequence[tuple[str, float]], keep: Callable[[TrueEvent], bool] | None = None
) -> dict[str, Tally]:
    """Per kind: recognitions matched to true events (see the module docstring).

    ``keep``: true events it rejects are left out (the recogniser-only figure): a recognition
    matching one is neither a hit nor a false positive, and it is no miss.
    """
    tallies = {k: Tally() for k in EVENT_KINDS}
    used: set[int] = set()
    for kind, stamp in sorted(recognised, key=lambda r: r[1]):
        tally = tallies[kind]
        open_ = [
            j for j, ev in enumerate(truth.events) if ev.kind == kind and j not in used and ev.lo_s <= stamp <= ev.hi_s
        ]
        best = min(open_, key=lambda j: abs(stamp - truth.events[j].stamp_s)) if open_ else None
        if best is not None:
            used.add(best)
            ev = truth.events[best]
            if keep is None or keep(ev):
                tally.tp += 1
                tally.latencies_s.append(stamp - ev.stamp_s)
                tally.reference_latencies_s.append(stamp - ev.reference_s)
        elif not any(lo <= stamp <= hi for lo, hi in truth.ignore[kind]):
            tally.fp += 1
    for j, ev in enumerate(truth.events):
        if j not in used and (keep is None or keep(ev)):
            tallies[ev.kind].fn += 1
    return tallies


def _prf(tp: int, fp: int, fn: int) -> tuple[float, float, float]:
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0
    return precision, recall, f1


def _quantile(values: Sequence[float], q: float) -> float | None:
    return round(float(np.quantile(np.asarray(values), q)), 3) if values else None


def event_scores(tallies: dict[str, Tally]) -> dict[str, Any]:
    """Per kind ``precision``, ``recall``, ``f1`` (0-1), ``latency_median_s``, ``latency_p90_s``, counts; and the total.

    The total F1 counts every event of every kind (micro-average: summed hits, false positives
    and misses). A sit-down's ``reference_latency_median_s`` is from the hips reaching the seat.
    """
    kinds: dict[str, Any] = {}
    total = Tally()
    for kind in EVENT_KINDS:
        t = tallies[kind]
        total.add(t)
        p, r, f = _prf(t.tp, t.fp, t.fn)
        kinds[kind] = {
            "events": t.tp + t.fn,
            "recognised": t.tp + t.fp,
            "hits": t.tp,
            "precision": round(p, 4),
            "recall": round(r, 4),
            "f1": round(f, 4),
            "latency_median_s": _quantile(t.latencies_s, 0.5),
            "latency_p90_s": _quantile(t.latencies_s, 0.9),
        }
        if kind == "sit_down":
            kinds[kind]["reference_latency_median_s"] = _quantile(t.reference_latencies_s, 0.5)
    p, r, f = _prf(total.tp, total.fp, total.fn)
    return {"events": kinds, "total_precision": round(p, 4), "total_recall": round(r, 4), "total_f1": round(f, 4)}
