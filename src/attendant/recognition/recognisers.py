"""The window models the attendant can run, by name, each with the state-machine thresholds it was chosen with.

- ``hcrf-hard`` (the default, :data:`DEFAULT_RECOGNISER`): the hard benchmark's HCRF
  (``models/hcrf_sit_hard.json``, trained on the benchmark's train split by ``attendant experiment
  recognition --benchmark hard --save-model``: the paper's three, ``seat_edge_m``, ``stopped_s``) with
  the thresholds the benchmark chose for it on its validation split (the pass-by guard, the stop rule
  for jittering legs and the dwell rule off among them).
- ``trees``: the hard benchmark's gradient-boosted trees (``models/trees_sit_hard.npz``, the same
  five features, ``--save-trees``) with their validation-chosen thresholds.
- ``hcrf``: the Table I analogue's HCRF (``models/hcrf_sit.json``, the paper's three features) with
  the thresholds it was chosen with (:class:`~attendant.recognition.state_machine.StateMachineConfig`'s
  defaults, written out).

Both hard models use features of the target's track only (the online recogniser computes
``stopped_s`` from the frames it samples, as the benchmark's replay did), so the closed loop can run
them. The thresholds are those of ``attendant experiment recognition --benchmark hard``
(``docs/recognition.md``, "The shipped model"); the files do not hold them.
:meth:`RecogniserChoice.state_machine` puts them in place of a configuration's own.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

from attendant.recognition.online import WindowModel, model_features
from attendant.recognition.state_machine import StateMachineConfig

MODELS_DIR = Path(__file__).resolve().parent / "models"
"""Where the model files are."""

RECOGNIZER_FIELDS = ("sit_threshold", "max_sit_distance_m")
"""Thresholds that live in :class:`~attendant.recognition.online.RecognizerConfig`; the rest are the machine's own."""


@dataclass(frozen=True)
class RecogniserChoice:
    """One named window model and the state-machine thresholds it runs with.

    Attributes:
        name: what ``--recogniser`` calls it.
        file: the model file in :data:`MODELS_DIR`.
        kind: ``hcrf`` (:class:`~attendant.recognition.hcrf.HCRF`) or ``trees``
            (:class:`~attendant.recognition.trees.TreeWindowModel`).
        summary: one line for the user.
        thresholds: state-machine fields set for this model (``sit_threshold`` and
            ``max_sit_distance_m`` in its recogniser; ``inf`` switches a rule off); empty: the
            configuration's own.
    """

    name: str
    file: str
    kind: Literal["hcrf", "trees"]
    summary: str
    thresholds: Mapping[str, float] = field(default_factory=dict)

    @property
    def path(self) -> Path:
        """The model file."""
        return MODELS_DIR / self.file

    def load(self) -> WindowModel:
        """Read the model file (:class:`~attendant.errors.InputFileError` if it is missing or not a model)."""
        if self.kind == "trees":
            from attendant.recognition.trees import TreeWindowModel

            return TreeWindowModel.load(self.path)
        from attendant.recognition.hcrf import HCRF

        return HCRF.load(self.path)

    def state_machine(self, base: StateMachineConfig) -> StateMachineConfig:
        """``base`` with this model's thresholds in place (``base`` itself when it has none)."""
        top: dict[str, Any] = {}
        inner: dict[str, Any] = {}
        for name, value in self.thresholds.items():
            typed = int(value) if name in ("sit_windows", "start_frames") else float(value)
            (inner if name in RECOGNIZER_FIELDS else top)[name] = typed
        if not top and not inner:
            return base
        return replace(base, recognizer=replace(base.recognizer, **inner), **top)

    def describe(self, machine: StateMachineConfig, model: WindowModel | None = None) -> dict[str, Any]:
        """JSON-ready: name, file, features and the state machine's thresholds in ``machine`` (``"inf"``: off).

        ``model``: the loaded model (read from its file when None).
        """
        model = model if model is not None else self.load()
        values: dict[str, float | int | str] = {}
        for name in (
            *RECOGNIZER_FIELDS,
            "sit_windows",
            "dwell_sit_s",
            "dwell_max_distance_m",
            "max_sit_edge_m",
            *_MOTION,
        ):
            value = getattr(machine.recognizer if name in RECOGNIZER_FIELDS else machine, name)
            values[name] = value if isinstance(value, int) or math.isfinite(value) else "inf"
        return {
            "name": self.name,
            "model": self.file,
            "kind": self.kind,
            "features": list(model_features(model)),
            "state_machine": values,
        }


_MOTION = ("walk_speed_mps", "stop_speed_mps", "leave_distance_m", "stop_mean_speed_mps")

_HARD_MOTION = {"walk_speed_mps": 0.2, "stop_speed_mps": 0.15, "leave_distance_m": 0.3, "stop_mean_speed_mps": 0.08}
"""The walking, stopping and leaving thresholds the hard benchmark chose on validation (shared by its models)."""

_TABLE1 = {
    "sit_threshold": 0.8,
    "sit_windows": 2,
    "max_sit_distance_m": 1.0,
    "max_sit_edge_m": math.inf,
    "dwell_sit_s": 3.0,
    "dwell_max_distance_m": 0.8,
    "walk_speed_mps": 0.3,
    "stop_speed_mps": 0.15,
    "stop_mean_speed_mps": 0.0,
    "leave_distance_m": 0.3,
}
"""The Table I model's thresholds: :class:`~attendant.recognition.state_machine.StateMachineConfig`'s defaults,
written out so that the model keeps them should a configuration's defaults become another model's."""

DEFAULT_RECOGNISER = "hcrf-hard"
"""The recogniser the attendant runs unless told otherwise: the model the hard benchmark's command trains."""

RECOGNISERS: Mapping[str, RecogniserChoice] = MappingProxyType(
    {
        r.name: r
        for r in (
            RecogniserChoice(
                "hcrf",
                "hcrf_sit.json",
                "hcrf",
                "the Table I analogue's HCRF (the paper's three features) with the thresholds it was chosen with",
                _TABLE1,
            ),
            RecogniserChoice(
                "hcrf-hard",
                "hcrf_sit_hard.json",
                "hcrf",
                "the hard benchmark's HCRF (five track features) with its validation-chosen thresholds",
                {
                    "sit_threshold": 0.9,
                    "sit_windows": 2,
                    "max_sit_distance_m": 1.0,
                    "max_sit_edge_m": 0.55,
                    "dwell_sit_s": math.inf,
                    **_HARD_MOTION,
                },
            ),
            RecogniserChoice(
                "trees",
                "trees_sit_hard.npz",
                "trees",
                "the hard benchmark's gradient-boosted trees (five track features) with their validation-chosen "
                "thresholds",
                {
                    "sit_threshold": 0.95,
                    "sit_windows": 2,
                    "max_sit_distance_m": 1.0,
                    "max_sit_edge_m": 0.55,
                    "dwell_sit_s": math.inf,
                    **_HARD_MOTION,
                },
            ),
        )
    }
)
"""Every recogniser by name (:class:`RecogniserChoice`); the thresholds are ``docs/recognition.md``'s table."""


def recogniser_choice(name: str) -> RecogniserChoice:
    """The recogniser called ``name``; ``ValueError`` naming the known ones for any other."""
    found = RECOGNISERS.get(name)
    if found is None:
        raise ValueError(f"unknown recogniser {name!r}: choose one of {', '.join(RECOGNISERS)}")
    return found
