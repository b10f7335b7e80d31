"""The figures of ``attendant bench tracking``: the tracker on a crowd, one UKF step ours and filterpy's."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from attendant.evaluation.tracking.bench import bench_tracker, bench_ukf


def tracking_bench_figures(people: int, scans: int, repeats: int, clock: Callable[[], float]) -> dict[str, Any]:
    """Time the tracker and the UKF step (JSON-ready figures; ``clock()`` in s).

    ``people`` walk at 40 Hz through ``scans`` scans, measured as person detections and as
    leg detections, each from the crowd of seed 0: the median ms of one tracker update
    (``tracking_ms_median``, ``tracking_legs_ms_median``). Then
    :func:`~attendant.evaluation.tracking.bench.bench_ukf` times ``repeats`` UKF steps, one
    filter and a batch of ``people`` filters, ours and filterpy's (its keys added, in us).
    """
    out: dict[str, Any] = {
        "people": people,
        "tracking_ms_median": bench_tracker(people, scans, False, clock, np.random.default_rng(0)),
        "tracking_legs_ms_median": bench_tracker(people, scans, True, clock, np.random.default_rng(0)),
    }
    out.update(bench_ukf(people, repeats, clock))
    return out
