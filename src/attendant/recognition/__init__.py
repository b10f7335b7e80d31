"""Human state recognition: per-frame features, an HCRF over 5-frame windows, the state machine.

The attendant's recogniser is :data:`DEFAULT_RECOGNISER` (the hard benchmark's HCRF and its
thresholds)::

    choice = recogniser_choice(DEFAULT_RECOGNISER)
    StateMachine(choice.load(), choice.state_machine(StateMachineConfig())).update(stamp_s, track, seats)

gives the target's :class:`~attendant.types.HumanState` each control cycle; see
``docs/recognition.md``.
"""

from pathlib import Path

from attendant.recognition.features import (
    ALL_FEATURES,
    EXTRA_FEATURES,
    FEATURE_NAMES,
    FeatureConfig,
    OrientationKind,
    StateFeatures,
    state_features,
)
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import (
    OnlineRecognizer,
    RecognizerConfig,
    WindowConfig,
    WindowModel,
    WindowSampler,
    WindowScore,
    model_features,
)
from attendant.recognition.recognisers import (
    DEFAULT_RECOGNISER,
    RECOGNISERS,
    RecogniserChoice,
    recogniser_choice,
)
from attendant.recognition.state_machine import StateMachine, StateMachineConfig, Transition


def default_model_path() -> Path:
    """The Table I analogue's sit / pass-by HCRF, trained by ``attendant experiment recognition --save-model``.

    Not the default recogniser any more: that is :data:`DEFAULT_RECOGNISER`, the hard benchmark's
    HCRF (``--benchmark hard --save-model``), with its own thresholds. This file is what
    ``system.build.build_attendant`` loads when given no model (``docs/recognition.md``, "In the
    closed loop", names the change that makes it load the default recogniser instead); the
    attendant runs any model by name (:data:`RECOGNISERS`, ``attendant experiment attending
    --recogniser``).
    """
    return Path(__file__).resolve().parent / "models" / "hcrf_sit.json"


def load_default_model() -> HCRF:
    """Load :func:`default_model_path` (InputFileError if it is missing or of another version)."""
    return HCRF.load(default_model_path())


__all__ = [
    "ALL_FEATURES",
    "DEFAULT_RECOGNISER",
    "EXTRA_FEATURES",
    "FEATURE_NAMES",
    "HCRF",
    "RECOGNISERS",
    "FeatureConfig",
    "OnlineRecognizer",
    "OrientationKind",
    "RecogniserChoice",
    "RecognizerConfig",
    "StateFeatures",
    "StateMachine",
    "StateMachineConfig",
    "Transition",
    "WindowConfig",
    "WindowModel",
    "WindowSampler",
    "WindowScore",
    "default_model_path",
    "load_default_model",
    "model_features",
    "recogniser_choice",
    "state_features",
]
