"""Track existence: the probability that a track is a person, from its detections and misses.

A sequential log-likelihood-ratio test (Blackman's track score). Each track carries the
log-odds ``L`` that it is a person. A scan adds

- on a measurement of detector scores ``s_i`` (one or two legs, or a person detection):
  the signal term ``sum_i logit(s_i) - logit(prior)``, the classifier's evidence relative
  to its base rate ``prior`` (two legs of one person are two independent pieces of
  evidence), plus the kinematic term ``ln N(nu; 0, S) - ln(clutter_density)`` per leg
  (once for a person detection): how much better the track's prediction (innovation
  ``nu``, covariance ``S``; for a leg, the track's position covariance plus a leg's
  spread about the person) explains the position than clutter of that density would;
- on a miss: ``ln(1 - p_D)``, a person in view being detected with probability ``p_D``;
  a person the scanner could not see (occluded, out of its field of view or range; see
  :mod:`attendant.tracking.visibility`) is no evidence either way.

A new track starts at the signal term of the detections that start it.

``L`` is kept within ``[-max_log_odds, max_log_odds]`` so that a long-established track
still loses its existence after a few seconds without evidence, and a weakly started one
can still recover. The existence probability is ``1 / (1 + e^-L)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray

_EPS = 1e-3


@dataclass(frozen=True)
class ExistenceConfig:
    """Parameters of the existence test.

    Attributes:
        prior: the detector's base rate: a score equal to it is no evidence either way.
        detection_probability: probability ``p_D`` that a tracked person is detected in a scan.
        max_log_odds: bound on ``|L|``.
        clutter_density_per_m2: density of false detections; a measurement then also adds
            ``ln(N(nu; 0, S) / clutter_density)``, how much better the track's prediction
            explains it than clutter does (``inf``: the term is left out).
    """

    prior: float = 0.5
    detection_probability: float = 0.5
    max_log_odds: float = 4.0
    clutter_density_per_m2: float = 1.0

    def __post_init__(self) -> None:
        if not (0.0 < self.prior < 1.0):
            raise ValueError(f"prior must lie in (0, 1), got {self.prior}")
        if not (0.0 < self.detection_probability < 1.0):
            raise ValueError(f"detection_probability must lie in (0, 1), got {self.detection_probability}")
        if not (self.max_log_odds > 0.0 and math.isfinite(self.max_log_odds)):
            raise ValueError(f"max_log_odds must be positive and finite, got {self.max_log_odds}")
        if not self.clutter_density_per_m2 > 0.0:
            raise ValueError(
                f"clutter_density_per_m2 must be positive (inf allowed), got {self.clutter_density_per_m2}"
            )


def score_log_odds(scores: FloatArray, config: ExistenceConfig) -> FloatArray:
    """Evidence ``logit(s) - logit(prior)`` of detector scores ``s`` (any shape), clipped away from 0 and 1."""
    s = np.clip(scores, _EPS, 1.0 - _EPS)
    return np.asarray(np.log(s / (1.0 - s)) - math.log(config.prior / (1.0 - config.prior)))


def kinematic_log_odds(nu_m: FloatArray, s_m2: FloatArray, config: ExistenceConfig) -> FloatArray:
    """Evidence ``ln N(nu; 0, S) - ln(clutter_density)`` of innovations ``(T, 2)`` with covariances ``(T, 2, 2)``.

    Zero when ``clutter_density_per_m2`` is infinite.
    """
    if not math.isfinite(config.clutter_density_per_m2):
        return np.zeros(nu_m.shape[0])
    a, b, c = s_m2[:, 0, 0], s_m2[:, 0, 1], s_m2[:, 1, 1]
    det = np.maximum(a * c - b * b, 1e-12)
    d2 = (c * nu_m[:, 0] ** 2 - 2.0 * b * nu_m[:, 0] * nu_m[:, 1] + a * nu_m[:, 1] ** 2) / det
    return np.asarray(-0.5 * d2 - math.log(2.0 * math.pi) - 0.5 * np.log(det) - math.log(config.clutter_density_per_m2))


def update_log_odds(
    log_odds: FloatArray, measured: np.ndarray, evidence: FloatArray, visible: np.ndarray, config: ExistenceConfig
) -> FloatArray:
    """One scan's update of the tracks' log-odds ``(T,)``.

    Args:
        log_odds: ``(T,)`` before the scan.
        measured: ``(T,)`` bool, the track got a measurement.
        evidence: ``(T,)`` summed evidence of the measurement (read where measured).
        visible: ``(T,)`` bool, the scanner could have seen the person (a miss counts only there).
        config: the test's parameters.
    """
    miss = np.where(visible, math.log(1.0 - config.detection_probability), 0.0)
    out = log_odds + np.where(measured, evidence, miss)
    return np.asarray(np.clip(out, -config.max_log_odds, config.max_log_odds))


def probability(log_odds: FloatArray) -> FloatArray:
    """Existence probability ``(T,)`` of log-odds ``(T,)``."""
    return np.asarray(1.0 / (1.0 + np.exp(-log_odds)))
