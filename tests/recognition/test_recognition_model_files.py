"""The models in ``recognition/models``: the shipped HCRF and the hard benchmark's HCRF and trees load and score windows."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import attendant.recognition as rec
from attendant.recognition.features import FEATURE_NAMES, TRACK_EXTRAS, StateFeatures
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import model_features
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.recognition.trees import TreeWindowModel
from attendant.types import HumanState

MODELS = Path(rec.__file__).resolve().parent / "models"


def test_the_hard_benchmark_models_use_track_features_only_and_run() -> None:
    models = [HCRF.load(MODELS / "hcrf_sit_hard.json"), TreeWindowModel.load(MODELS / "trees_sit_hard.npz")]
    for model in models:
        names = model_features(model)
        assert set(names) <= set(FEATURE_NAMES + TRACK_EXTRAS) and names[:3] == FEATURE_NAMES
        machine = StateMachine(model, StateMachineConfig())
        scores = []
        for i in range(60):  # walking past a seat at 1.2 m/s, 2 m off its front
            f = StateFeatures(0.1 * i, 1.2, 2.0, 1.5, "chair1", False, 2.0, 0.0)
            machine.update_features(f)
            scores.append(machine.last_score)
        p = [s.p_sit for s in scores if s is not None and s.valid]
        assert p and all(0.0 <= v <= 1.0 for v in p)
        assert machine.state is HumanState.WALKING


def test_the_shipped_model_is_the_paper_features_hcrf() -> None:
    model = rec.load_default_model()
    assert model_features(model) == FEATURE_NAMES
    assert np.all(np.isfinite(model.predict_proba(np.ones((1, 5, 3)))))
