"""The hard benchmark's online figures: a window model in the state machine, replayed over a split, scored by event.

:func:`evaluate` replays every episode of a split
(:func:`~attendant.evaluation.recognition.replay.replay`) and matches the recognised events to
the true ones: the headline counts every true event, the tracker's losses included (a target
lost or swapped around an event makes it a miss, as on the robot); the recogniser-only figure
keeps the events around which the target's own track was measured in at least
``tracked_share`` of the frames. A false sitting is a sit-down recognised during a pass-by
encounter (any seat). :func:`tune` chooses the state machine's thresholds on validation by
coordinate search (one parameter at a time, its values in :data:`SIT_GRID` and
:data:`MOTION_GRID`, keeping a change only when it raises the total F1; a value that makes no
valid machine with the others is skipped; up to two sweeps), starting from the shipped defaults.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

from attendant.evaluation.recognition.events import EVENT_KINDS, Tally, TrueEvent, event_scores, match_events
from attendant.evaluation.recognition.events import recognised_events as events_of
from attendant.evaluation.recognition.records import EncounterKind
from attendant.evaluation.recognition.replay import MemoModel, replay, tracked_share
from attendant.experiments.recognition_hard_config import HardBenchmarkConfig
from attendant.experiments.recognition_hard_data import Split
from attendant.recognition.online import WindowModel
from attendant.recognition.state_machine import StateMachineConfig
from attendant.system.config import AttendantConfig

SIT_GRID: dict[str, tuple[float, ...]] = {
    "sit_threshold": (0.5, 0.7, 0.8, 0.9, 0.95, 0.98),
    "sit_windows": (1, 2, 3),
    "max_sit_edge_m": (0.45, 0.5, 0.55, 0.6, 0.8, math.inf),
    "max_sit_distance_m": (0.7, 1.0, 1.3, 1.6),
    "dwell_sit_s": (2.0, 3.0, 5.0, math.inf),
    "dwell_max_distance_m": (0.5, 0.8),
}
"""The sit decision's thresholds tried per model, in this order (``sit_threshold`` only for graded models;
``max_sit_edge_m`` is the pass-by guard, tried before the distance to the front-centre so that a bench's
ends can be let in once the guard holds the pass-bys back)."""

MOTION_GRID: dict[str, tuple[float, ...]] = {
    "walk_speed_mps": (0.2, 0.25, 0.3, 0.4),
    "stop_speed_mps": (0.1, 0.15, 0.2, 0.25),
    "leave_distance_m": (0.2, 0.3, 0.4),
    "stop_mean_speed_mps": (0.0, 0.08, 0.1, 0.12),
}
"""The walking, stopping and leaving thresholds, tried once (with the HCRF) and shared by every model."""

_RECOGNIZER_FIELDS = ("sit_threshold", "max_sit_distance_m")


def with_value(machine: StateMachineConfig, name: str, value: float) -> StateMachineConfig:
    """``machine`` with one threshold changed (``sit_threshold`` and ``max_sit_distance_m`` live in its recogniser)."""
    fields: dict[str, Any] = {name: int(value) if name == "sit_windows" else float(value)}
    if name in _RECOGNIZER_FIELDS:
        return replace(machine, recognizer=replace(machine.recognizer, **fields))
    return replace(machine, **fields)


def machine_values(machine: StateMachineConfig) -> dict[str, float | str]:
    """The thresholds :func:`tune` chooses, as set in ``machine`` (``"inf"`` for a rule switched off)."""
    out: dict[str, float | str] = {}
    for name in (*SIT_GRID, *MOTION_GRID):
        value = float(getattr(machine.recognizer if name in _RECOGNIZER_FIELDS else machine, name))
        out[name] = value if math.isfinite(value) else "inf"
    return out


@dataclass
class Outcome:
    """A model's events over a split: headline and recogniser-only tallies, false sittings among the pass-bys."""

    headline: dict[str, Tally]
    tracked: dict[str, Tally]
    false_sits: int
    pass_bys: int
    families: dict[str, dict[str, Tally]]

    def total_f1(self) -> float:
        """The headline's total F1 (0-1)."""
        return float(event_scores(self.headline)["total_f1"])

    def as_dict(self) -> dict[str, Any]:
        """The headline's events and totals, the recogniser-only total, the false-sitting rate."""
        head = event_scores(self.headline)
        only = event_scores(self.tracked)
        return {
            **head,
            "recogniser_only_total_f1": only["total_f1"],
            "recogniser_only_events": only["events"],
            "false_sit_rate": round(self.false_sits / self.pass_bys, 4) if self.pass_bys else None,
            "false_sittings": self.false_sits,
            "pass_bys": self.pass_bys,
            "per_family_total_f1": {f: event_scores(t)["total_f1"] for f, t in self.families.items()},
        }


def evaluate(split: Split, model: WindowModel, machine: StateMachineConfig, cfg: HardBenchmarkConfig) -> Outcome:
    """Replay ``split`` with ``model`` in a state machine of ``machine`` and score its events (module docstring)."""
    att = AttendantConfig()
    headline = {k: Tally() for k in EVENT_KINDS}
    tracked = {k: Tally() for k in EVENT_KINDS}
    families: dict[str, dict[str, Tally]] = {}
    false_sits = pass_bys = 0
    lo, hi = cfg.events.tracked_span_s
    for episode, frames, truth, encounters in zip(
        split.episodes, split.frames, split.truths, split.encounters, strict=True
    ):
        found = events_of(replay(episode, frames, model, machine, cfg.rise, att.separation))

        def kept(ev: TrueEvent, e: Any = episode) -> bool:
            return tracked_share(e, ev.stamp_s + lo, ev.stamp_s + hi) >= cfg.events.tracked_share

        mine = families.setdefault(episode.family, {k: Tally() for k in EVENT_KINDS})
        for k, t in match_events(truth, found).items():
            headline[k].add(t)
            mine[k].add(t)
        for k, t in match_events(truth, found, kept).items():
            tracked[k].add(t)
        sits = [s for kind, s in found if kind == "sit_down"]
        for enc in encounters:
            if enc.kind is EncounterKind.PASS_BY:
                pass_bys += 1
                false_sits += any(enc.start_s <= s <= enc.end_s for s in sits)
    return Outcome(headline, tracked, false_sits, pass_bys, families)


def tune(
    split: Split,
    model: WindowModel,
    start: StateMachineConfig,
    grids: Sequence[dict[str, tuple[float, ...]]],
    cfg: HardBenchmarkConfig,
    skip: Sequence[str] = (),
    progress: Callable[[str], None] | None = None,
    passes: int = 2,
) -> tuple[StateMachineConfig, float]:
    """The thresholds of ``grids`` chosen on ``split`` by coordinate search from ``start``; and its total F1.

    ``skip``: parameters left as they are (a 0 / 1 model has no ``sit_threshold`` to tune). ``passes``:
    sweeps over every parameter at most (a threshold can pay off only once another changed: the pass-by
    guard once the dwell rule is off); the search stops after a sweep that changed nothing.
    """
    memo = MemoModel(model)
    best = start
    best_f1 = evaluate(split, memo, best, cfg).total_f1()
    for _ in range(passes):
        before = best
        for grid in grids:
            for name, values in grid.items():
                if name in skip:
                    continue
                for value in values:
                    try:
                        candidate = with_value(best, name, value)
                    except ValueError:
                        continue  # not a valid machine with the other thresholds (stopping at walking speed)
                    if candidate == best:
                        continue
                    f1 = evaluate(split, memo, candidate, cfg).total_f1()
                    if f1 > best_f1:
                        best, best_f1 = candidate, f1
                if progress is not None:
                    progress(f"  {name} -> {machine_values(best)[name]} (validation total F1 {best_f1:.3f})")
        if best == before:
            break
    return best, best_f1
