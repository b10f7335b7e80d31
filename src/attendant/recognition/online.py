"""The online recogniser: a sliding window of subsampled frames scored by the HCRF.

The control loop runs at the laser rate (40 Hz); five frames at 40 Hz span 0.1 s, far
too short to see someone sit down. The recogniser therefore samples one frame every
``period_s`` (0.2 s, 5 Hz, chosen by measurement: ``docs/recognition.md``) and keeps the
last ``n_frames`` samples. Each new sample makes a window; a window with a missing
frame, a frame whose target has coasted longer than ``max_coast_s``, or a non-finite
feature is not scored (probability NaN), so it can never cause a transition. Consecutive windows with ``P(sit) >= sit_threshold`` near a
seat are counted; the state machine acts on the count (hysteresis).

Each sampled frame is a row of :data:`~attendant.recognition.features.ALL_FEATURES`: the
frame's own features, the body yaw's change since the previous sample (``yaw_change_rad``)
and how long the person has been slower than ``still_speed_mps`` (``stopped_s``, counted over
every update). The model scores the columns it was trained on (:func:`model_features`); any
window classifier with ``classes_`` and ``predict_proba`` will do (:class:`WindowModel`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from attendant.recognition.features import ALL_FEATURES, FEATURE_NAMES, StateFeatures
from attendant.types import FloatArray, wrap_angle

SIT_LABEL = "sit"
"""The HCRF class of a window that ends with the person sitting down."""

PASS_BY_LABEL = "pass_by"
"""The HCRF class of a window of someone walking past (or near) a seat."""


@dataclass(frozen=True)
class WindowConfig:
    """The recognition window.

    Attributes:
        n_frames: frames per window (the paper: 5).
        period_s: time between sampled frames (s); 0.2 s = 5 Hz.
    """

    n_frames: int = 5
    period_s: float = 0.2

    def __post_init__(self) -> None:
        if self.n_frames < 1:
            raise ValueError(f"n_frames must be >= 1, got {self.n_frames}")
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ValueError(f"period_s must be positive, got {self.period_s}")

    @property
    def span_s(self) -> float:
        """Time from the first to the last frame of a window (s)."""
        return (self.n_frames - 1) * self.period_s


@dataclass(frozen=True)
class RecognizerConfig:
    """Decision rule of the online recogniser.

    Attributes:
        window: the sampled window.
        sit_threshold: ``P(sit)`` at or above which a window counts as sitting.
        max_sit_distance_m: a window counts as sitting only if its last frame is
            within this distance of the nearest seat's front-centre (m).
        max_gap_s: a gap between updates longer than this empties the window (s).
        sample_tolerance_s: a frame this much before the next sampling time is still
            sampled (s); half a 40 Hz period absorbs jitter in the stamps.
        max_coast_s: a coasting frame (target predicted, not measured) still counts if
            the target was measured at most this long before (s); longer coasting makes
            the frame missing. Legs occlude each other for a few scans in every stride.
        still_speed_mps: slower than this, the person counts as stopped for ``stopped_s`` (m/s).
        max_stopped_s: ``stopped_s`` is clipped here (s).
    """

    window: WindowConfig = field(default_factory=WindowConfig)
    sit_threshold: float = 0.8
    max_sit_distance_m: float = 1.0
    max_gap_s: float = 0.5
    sample_tolerance_s: float = 0.0125
    max_coast_s: float = 0.25
    still_speed_mps: float = 0.2
    max_stopped_s: float = 5.0

    def __post_init__(self) -> None:
        if not 0.0 < self.sit_threshold < 1.0:
            raise ValueError(f"sit_threshold must be in (0, 1), got {self.sit_threshold}")
        if not (math.isfinite(self.max_sit_distance_m) and self.max_sit_distance_m > 0):
            raise ValueError(f"max_sit_distance_m must be positive, got {self.max_sit_distance_m}")
        if not (math.isfinite(self.max_gap_s) and self.max_gap_s > 0):
            raise ValueError(f"max_gap_s must be positive, got {self.max_gap_s}")
        if not (math.isfinite(self.max_coast_s) and self.max_coast_s >= 0):
            raise ValueError(f"max_coast_s must be >= 0, got {self.max_coast_s}")
        if not (math.isfinite(self.still_speed_mps) and self.still_speed_mps > 0 and self.max_stopped_s > 0):
            raise ValueError("still_speed_mps and max_stopped_s must be positive")
        if not 0.0 <= self.sample_tolerance_s < self.window.period_s:
            raise ValueError(f"sample_tolerance_s must be in [0, period_s), got {self.sample_tolerance_s}")


class WindowModel(Protocol):
    """A window classifier: ``classes_`` ``(Y,)`` and ``predict_proba(x (n, T, d)) -> (n, Y)``.

    ``feature_names_`` (optional): which of :data:`~attendant.recognition.features.ALL_FEATURES`
    its ``d`` columns are; without it, the paper's three (:func:`model_features`). ``n_frames_``
    (optional): the window length it was fitted on, which must be the recogniser's. The shipped
    HCRF (:class:`~attendant.recognition.hcrf.HCRF`) and the boosted trees
    (:class:`~attendant.recognition.trees.TreeWindowModel`) are window models; the attendant runs
    any of them by name (:mod:`attendant.recognition.recognisers`).
    """

    classes_: NDArray[Any]

    def predict_proba(self, x: FloatArray) -> FloatArray:
        """Class probabilities of windows ``(n, T, d)``, shape ``(n, Y)`` in the order of ``classes_``."""
        ...


def model_features(model: object) -> tuple[str, ...]:
    """The features a model's windows hold, in order: its ``feature_names_``, else the paper's three."""
    names = getattr(model, "feature_names_", None)
    return tuple(names) if names is not None else FEATURE_NAMES


@dataclass(frozen=True, eq=False)
class WindowScore:
    """One scored window.

    Attributes:
        stamp_s: time of the window's last frame (s).
        frames: the window's rows ``(n_frames, len(ALL_FEATURES))`` in ``ALL_FEATURES`` order
            (the first two columns are the speed, m/s, and the seat distance, m).
        p_sit: ``P(sit | window)``, NaN when the window was not scored.
        sit_streak: consecutive scored windows counting as sitting, this one included.
        seat_id: nearest seat at the last frame.
    """

    stamp_s: float
    frames: FloatArray
    p_sit: float
    sit_streak: int
    seat_id: str | None

    @property
    def valid(self) -> bool:
        """The window was complete and scored."""
        return math.isfinite(self.p_sit)


class WindowSampler:
    """Samples one frame every ``period_s`` into the last ``n_frames`` rows (see the module docstring)."""

    def __init__(self, config: RecognizerConfig) -> None:
        self.config = config
        self._rows: deque[FloatArray] = deque(maxlen=config.window.n_frames)
        self._usable: deque[bool] = deque(maxlen=config.window.n_frames)
        self._last_stamp_s = -math.inf
        self.reset()

    def reset(self) -> None:
        """Forget the window (a new target, or a long gap)."""
        self._rows.clear()
        self._usable.clear()
        self._last_measured_s = -math.inf
        self._next_sample_s = -math.inf
        self._moving_at_s = math.nan
        self._last_yaw = math.nan

    def _stopped_s(self, features: StateFeatures, measured: bool) -> float:
        """Time (s) since the person was last at least ``still_speed_mps`` fast (from their first frame)."""
        if measured and (math.isnan(self._moving_at_s) or features.speed_mps >= self.config.still_speed_mps):
            self._moving_at_s = features.stamp_s
        return min(features.stamp_s - self._moving_at_s, self.config.max_stopped_s)

    def sample(self, features: StateFeatures) -> tuple[FloatArray, bool] | None:
        """Feed one frame; when it is sampled: ``(rows (k, len(ALL_FEATURES)), complete)``, else None.

        ``rows`` are the window's frames so far, oldest first; ``complete``: ``n_frames`` usable
        frames (measured within ``max_coast_s``, the paper's three features finite). A gap longer
        than ``max_gap_s`` empties the window; a stamp that does not advance is ignored.
        """
        stamp = features.stamp_s
        if not math.isfinite(stamp) or stamp <= self._last_stamp_s:
            return None
        if stamp - self._last_stamp_s > self.config.max_gap_s:
            self.reset()
        self._last_stamp_s = stamp
        finite = bool(np.all(np.isfinite(features.as_array())))
        measured = finite and not features.coasting
        if measured:
            self._last_measured_s = stamp
        stopped = self._stopped_s(features, measured)
        period = self.config.window.period_s
        if stamp < self._next_sample_s - self.config.sample_tolerance_s:
            return None
        following = self._next_sample_s + period
        self._next_sample_s = following if following > stamp else stamp + period
        turn = abs(wrap_angle(features.yaw_rad - self._last_yaw)) if math.isfinite(self._last_yaw) else math.nan
        self._last_yaw = features.yaw_rad if math.isfinite(features.yaw_rad) else math.nan
        values = {
            "speed_mps": features.speed_mps,
            "seat_distance_m": features.seat_distance_m,
            "seat_angle_rad": features.seat_angle_rad,
            "seat_edge_m": features.seat_edge_m,
            "yaw_change_rad": turn,
            "stopped_s": stopped,
            "torso_offset_m": features.torso_offset_m,
            "torso_width_m": features.torso_width_m,
            "leg_spread_m": features.leg_spread_m,
        }
        self._rows.append(np.array([values[name] for name in ALL_FEATURES]))
        self._usable.append(finite and stamp - self._last_measured_s <= self.config.max_coast_s)
        complete = len(self._rows) == self.config.window.n_frames and all(self._usable)
        return np.array(self._rows), complete


class OnlineRecognizer:
    """Keeps the last window of subsampled frames (:class:`WindowSampler`) and scores it with a window classifier.

    ``model`` must know the classes ``"sit"`` and ``"pass_by"`` and score windows of
    ``n_frames`` frames of the features :func:`model_features` names.
    """

    def __init__(self, model: WindowModel, config: RecognizerConfig) -> None:
        classes = [str(c) for c in getattr(model, "classes_", [])]
        if SIT_LABEL not in classes:
            raise ValueError(f"the model must know the class {SIT_LABEL!r}, it knows {classes}")
        names = model_features(model)
        unknown = [n for n in names if n not in ALL_FEATURES]
        if unknown:
            raise ValueError(f"the model uses features recognition does not have: {unknown}")
        mean = getattr(model, "mean_", None)
        if mean is not None and int(np.asarray(mean).shape[0]) != len(names):
            raise ValueError(f"the model expects {np.asarray(mean).shape[0]} features per frame, it names {len(names)}")
        frames = getattr(model, "n_frames_", None)
        if frames is not None and int(frames) != config.window.n_frames:
            raise ValueError(
                f"the model scores windows of {frames} frames, the recogniser's hold {config.window.n_frames}"
            )
        self.model = model
        self.config = config
        self.columns = np.array([ALL_FEATURES.index(n) for n in names], dtype=np.int64)
        self.sampler = WindowSampler(config)
        self._sit_index = classes.index(SIT_LABEL)
        self._streak = 0

    def reset(self) -> None:
        """Forget the window (a new target, or a long gap)."""
        self.sampler.reset()
        self._streak = 0

    def update(self, features: StateFeatures) -> WindowScore | None:
        """Feed one frame; a :class:`WindowScore` when it was sampled into the window, else None."""
        sampled = self.sampler.sample(features)
        if sampled is None:
            return None
        rows, complete = sampled
        window = rows[:, self.columns]
        p_sit = math.nan
        if complete and bool(np.all(np.isfinite(window))):
            p_sit = float(self.model.predict_proba(window[None, :, :])[0, self._sit_index])
        near = math.isfinite(features.seat_distance_m) and features.seat_distance_m <= self.config.max_sit_distance_m
        if near and p_sit >= self.config.sit_threshold:
            self._streak += 1
        else:
            self._streak = 0
        return WindowScore(features.stamp_s, rows, p_sit, self._streak, features.seat_id)
