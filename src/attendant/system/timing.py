"""Where a cycle's time goes: wall time per stage, measured by the pipeline itself.

Each stage call of a cycle runs inside :meth:`StageClock.stage`, which adds the wall time
(:func:`time.perf_counter`, s) the call took to that stage's total for the cycle and counts
the call; the cycle's report carries both (:class:`~attendant.system.report.CycleReport`).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager


class StageClock:
    """Per-stage wall time (s) and call counts of the current cycle."""

    def __init__(self) -> None:
        self._s: dict[str, float] = {}
        self._calls: dict[str, int] = {}

    def start(self) -> None:
        """Begin a cycle: forget the last one's times."""
        self._s = {}
        self._calls = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time the block as (another call of) stage ``name``, also when it raises."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self._s[name] = self._s.get(name, 0.0) + time.perf_counter() - t0
            self._calls[name] = self._calls.get(name, 0) + 1

    def seconds(self) -> dict[str, float]:
        """Wall time (s) of each stage that ran in this cycle so far (a copy)."""
        return dict(self._s)

    def calls(self) -> dict[str, int]:
        """How often each stage ran in this cycle so far (a copy)."""
        return dict(self._calls)
