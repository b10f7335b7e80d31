"""Summary statistics of a stream of values in bounded memory, for per-frame timings of long runs.

A node that appends every frame's timing to a list grows by about 32 bytes a value
(the float and its list slot): 40 frames a second and a few timings a frame is about
1 GB a day. :class:`RollingStats` keeps the count, mean, minimum and maximum of every
value added, and the last :data:`DEFAULT_WINDOW` values for the median and
percentiles, so its memory stays fixed however long the run.
"""

from __future__ import annotations

import math
import statistics
from collections import deque

DEFAULT_WINDOW = 4096
"""Values kept for the median and percentiles: at 40 frames a second, the last 102 s of a run."""


class RollingStats:
    """Count, mean, min and max of every value added; median and percentiles of the last ``window`` values.

    Memory is fixed: the last ``window`` values (a deque of floats, about 32 bytes each:
    128 kB at the default 4096) and four numbers. Values keep the caller's unit (the
    timings of the ROS 2 nodes are in ms). With fewer than ``window`` values added, the
    median and percentiles are exact over all of them, as on a list.
    """

    def __init__(self, window: int = DEFAULT_WINDOW) -> None:
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise ValueError(f"window must be a positive integer, got {window!r}")
        self._recent: deque[float] = deque(maxlen=window)
        self._count = 0
        self._sum = 0.0
        self._min = math.inf
        self._max = -math.inf

    def add(self, value: float) -> None:
        """Add one value (finite; a NaN or infinity raises ValueError and changes nothing)."""
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"RollingStats takes finite values, got {value!r}")
        self._recent.append(v)
        self._count += 1
        self._sum += v
        self._min = min(self._min, v)
        self._max = max(self._max, v)

    @property
    def window(self) -> int:
        """How many of the latest values the median and percentiles are taken over."""
        maxlen = self._recent.maxlen
        assert maxlen is not None
        return maxlen

    @property
    def count(self) -> int:
        """Values added since creation (not only those retained)."""
        return self._count

    def __len__(self) -> int:
        """Values added since creation, as ``len`` of the list this replaces."""
        return self._count

    @property
    def mean(self) -> float | None:
        """Mean of every value added; None before the first."""
        return self._sum / self._count if self._count else None

    @property
    def min(self) -> float | None:
        """Smallest value added; None before the first."""
        return self._min if self._count else None

    @property
    def max(self) -> float | None:
        """Largest value added; None before the first."""
        return self._max if self._count else None

    def median(self) -> float | None:
        """Median of the retained values (mean of the middle two for an even number); None if empty."""
        return statistics.median(self._recent) if self._recent else None

    def percentile(self, q: float) -> float | None:
        """The ``q``-quantile (0 <= q <= 1) of the retained values, by lower rank; None if empty.

        The value at index ``int(q * (n - 1))`` of the ``n`` retained values sorted: 0 the
        minimum, 1 the maximum, 0.95 the 95th percentile, never interpolated.
        """
        if not 0.0 <= q <= 1.0:
            raise ValueError(f"q must be in [0, 1], got {q!r}")
        if not self._recent:
            return None
        ordered = sorted(self._recent)
        return ordered[int(q * (len(ordered) - 1))]
