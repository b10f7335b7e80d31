"""The options of tracking a recorded bag (``attendant track``, ``attendant eval tracking``).

Plain values and the standard library only: the command line reads these defaults to build
its parser without importing the tracker. :mod:`attendant.evaluation.tracking.recorded` runs
them and checks them (one builder per stage, each raising ``ValueError`` for a bad value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class RecordedTrackingConfig:
    """How a recording is tracked: the leg detector, the tracker, and which tracks are reported.

    Attributes:
        model: leg classifier file (``None``: the shipped one).
        leg_threshold: legs scoring at least this (probability) update tracks; only legs
            scoring at least the tracker's ``min_birth_score`` (0.5) start them.
        report_coast_s: report tracks not measured for up to this long (s; ``inf``: no limit).
        min_confidence: report tracks at least this likely to be a person (probability).
        confirm_hits: measurements that confirm a new track.
        static_map: with odometry, learn the static structure online so that tracks do not
            start on walls and furniture.
        warmup_scans: scans of a throwaway run before the timed one, so that loading the
            compiled kernels (a one-off of the process, up to 0.3 s) is not timed as one scan.
    """

    model: Path | None = None
    leg_threshold: float = 0.1
    report_coast_s: float = math.inf
    min_confidence: float = 0.5
    confirm_hits: int = 2
    static_map: bool = True
    warmup_scans: int = 100
