"""The detectors on simulated scans: the speed on one scan (``attendant bench perception``) and the body-yaw error
(``attendant eval orientation``), both from :func:`~attendant.evaluation.perception.sim_data.simulated_frames`.
"""

from __future__ import annotations

from typing import Any

from attendant.evaluation.perception.benchmark import time_perception
from attendant.evaluation.perception.detectors import people_detector
from attendant.evaluation.perception.scores import OrientationScores, evaluate_orientation
from attendant.evaluation.perception.sim_data import SimDataConfig, simulated_frames
from attendant.perception.detector import LegDetector
from attendant.types import LaserScan

BENCH_FRAMES = 12
"""The timed scan is the last of this many rig frames (seed 0, following at 1.5 m)."""


def bench_scan() -> LaserScan:
    """A simulated UTM-30LX shin scan (1081 beams, 270 deg) of scenario 2: the target and a bystander in view."""
    frames = list(simulated_frames(SimDataConfig(seed=0, follow_distance_range_m=(1.5, 1.5)), BENCH_FRAMES))
    return frames[-1].scans[0]


def perception_bench(detector: LegDetector, repeats: int) -> dict[str, Any]:
    """Time ``detector`` on :func:`bench_scan` ``repeats`` times: JSON-ready timing (ms) and the ``scan`` timed."""
    scan = bench_scan()
    timing = time_perception(detector, scan, repeats)
    return {**timing.as_dict(), "scan": f"simulated {scan.frame_id}, {scan.num_beams} beams"}


def orientation_scores(legs: LegDetector, frames: int, seed: int) -> OrientationScores:
    """Body-yaw errors of the people detector on ``legs`` over ``frames`` simulated rig frames of episode seed ``seed``."""
    return evaluate_orientation(people_detector(legs), simulated_frames(SimDataConfig(seed=seed), frames))
