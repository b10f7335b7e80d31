"""The stand-ups of a set of trials: how soon the attendant saw each, made room and followed again.

Every sitting episode the target ended by standing up (``sittings`` of
:class:`~attendant.experiments.trial.TrialResult`, from
:func:`~attendant.experiments.trial.sitting_episodes`) counts once. Recognition counts only
in the adaptive condition and only for sittings the attendant had recognised (a sitting it
never saw cannot end); making room and following again count in both conditions.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from attendant.experiments.trial import TrialResult


def _stats(values: Sequence[float]) -> dict[str, float | int | None]:
    """Count, median and 95th percentile (s) of ``values``."""
    if not values:
        return {"count": 0, "median_s": None, "p95_s": None}
    arr = np.asarray(values, dtype=np.float64)
    return {"count": int(arr.size), "median_s": float(np.median(arr)), "p95_s": float(np.percentile(arr, 95))}


def stand_up_summary(results: Sequence[TrialResult]) -> dict[str, Any]:
    """The stand-ups' figures, JSON-ready.

    Keys: ``stand_ups`` (every episode that ended standing, both conditions);
    ``recognised`` and ``recall`` (adaptive, of the sittings it had recognised: the share it
    saw end); ``recognition_latency`` (from the hips leaving the seat to the attendant leaving
    Sitting); ``at_hold_distance`` (from the hips leaving the seat until the robot was at the
    hold distance from the legs; both conditions, and the adaptive ones alone); and
    ``following_again`` (from the target setting off until the robot followed).
    """
    ups = [(r, e) for r in results for e in r.sittings if e.get("stood_at_s") is not None]
    seen = [e for r, e in ups if r.adaptive and e.get("recognised_at_s") is not None]
    latencies = [float(e["standing_recognised_after_s"]) for e in seen if e["standing_recognised_after_s"] is not None]
    hold_all = [float(e["at_hold_after_s"]) for _, e in ups if e.get("at_hold_after_s") is not None]
    hold_adaptive = [float(e["at_hold_after_s"]) for r, e in ups if r.adaptive and e.get("at_hold_after_s") is not None]
    following = [float(e["following_after_s"]) for _, e in ups if e.get("following_after_s") is not None]
    walked = [e for _, e in ups if e.get("walked_at_s") is not None]
    return {
        "stand_ups": len(ups),
        "recognised": len(latencies),
        "recall": len(latencies) / len(seen) if seen else None,
        "recognition_latency": _stats(latencies),
        "at_hold_distance": _stats(hold_all),
        "at_hold_distance_adaptive": _stats(hold_adaptive),
        "never_at_hold_distance": len(ups) - len(hold_all),
        "following_again": _stats(following),
        "never_following_again": len(walked) - len(following),
    }
