"""Progress of a long run, told through a callback: the layers count, the command line draws.

A long computation below the commands takes a :class:`Progress` and calls it with how many
of how many steps are done and a few words on what it is doing. It calls it once before the
first step, with the steps already done (0, or those resumed from an earlier run), then after
each step. The command line (``attendant.commands.long_run.ProgressBar``) draws the calls as a
bar on stderr with the count and an estimate of the time left; a library caller or a test
passes :func:`no_progress` or a function of its own. No terminal library is imported here.
"""

from __future__ import annotations

from typing import Protocol


class Progress(Protocol):
    """Told how far a run of ``total`` steps has come."""

    def __call__(self, done: int, total: int, what: str = "") -> None:
        """``done`` of ``total`` steps are finished; ``what`` says in a few words what the run is on."""
        ...


def no_progress(done: int, total: int, what: str = "") -> None:
    """The :class:`Progress` that tells no one."""


class Steps:
    """Counts the steps of a run whose length is known up front, telling a :class:`Progress`.

    ``Steps(total, progress)`` tells ``(0, total)`` at once; each :meth:`done` adds one step.
    """

    def __init__(self, total: int, progress: Progress, what: str = "") -> None:
        if total < 0:
            raise ValueError(f"total must be >= 0, got {total}")
        self.total = total
        self.count = 0
        self._progress = progress
        progress(0, total, what)

    def done(self, what: str = "") -> None:
        """One more step finished; ``what``: the step now running (or the one just done)."""
        self.count = min(self.count + 1, self.total)
        self._progress(self.count, self.total, what)
