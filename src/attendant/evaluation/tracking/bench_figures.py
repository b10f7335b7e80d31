"""The figures of ``attendant bench tracking``: the tracker on a crowd, one UKF step ours and filterpy's."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from attendant.evaluation.tracking.bench import bench_tracker, bench_ukf, scenario_detections, time_tracker_on
from attendant.progress import Progress, no_progress
from attendant.world.scenario import Scenario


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


def scenario_tracking_figures(
    scenarios: Sequence[Scenario],
    scans: int,
    repeats: int,
    ukf_filters: int,
    clock: Callable[[], float],
    steps: Progress = no_progress,
) -> dict[str, Any]:
    """Time the tracker on the people of ``scenarios`` instead of the synthetic crowd (JSON-ready figures).

    Each scenario runs ``scans`` steps (episode seed 0, :func:`scenario_detections`) as person
    detections and as leg detections; ``tracking_ms_median`` and ``tracking_legs_ms_median``
    pool every timed update of every scenario, ``per_scenario`` gives each one's people and
    medians (``people``: the most in one step). The UKF step is timed as in :func:`tracking_bench_figures`, ``ukf_filters`` per
    batch. ``steps`` counts the scenarios.
    """
    pooled: dict[bool, list[np.ndarray]] = {False: [], True: []}
    per: list[dict[str, Any]] = []
    steps(0, len(scenarios), scenarios[0].name if scenarios else "")
    for i, scenario in enumerate(scenarios):
        medians: dict[bool, float] = {}
        people = 0
        for legs in (False, True):
            frames = scenario_detections(scenario, scans, legs, 0, np.random.default_rng(0))
            people = people or max(len(dets) for _, _, dets in frames)  # person detections: one each
            times = time_tracker_on(frames, clock)
            pooled[legs].append(times)
            medians[legs] = float(np.median(times))
        per.append(
            {
                "scenario": scenario.name,
                "people": people,
                "tracking_ms_median": medians[False],
                "tracking_legs_ms_median": medians[True],
            }
        )
        steps(i + 1, len(scenarios), scenarios[i + 1].name if i + 1 < len(scenarios) else "the UKF step")
    out: dict[str, Any] = {
        "scenarios": len(scenarios),
        "scans_per_scenario": scans,
        "tracking_ms_median": float(np.median(np.concatenate(pooled[False]))),
        "tracking_legs_ms_median": float(np.median(np.concatenate(pooled[True]))),
        "per_scenario": per,
    }
    out.update(bench_ukf(ukf_filters, repeats, clock))
    return out
