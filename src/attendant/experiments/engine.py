"""Where an experiment's jobs run: this process, a pool of forked processes, or a Dask cluster.

An :class:`Engine` maps a module-level function over independent jobs (trials, episodes) and
hands back each result as it finishes, in any order; the caller puts them back in its own order.
Three backends:

- :class:`ProcessPool` (``jobs`` processes, forked from this one; ``jobs=1`` runs in this
  process): the default, needs nothing but the standard library. What this process loaded
  before the map (the compiled kernels, the recogniser's model) the forks inherit.
- :class:`~attendant.experiments.engine_dask.DaskEngine` (the ``cluster`` extra): a local cluster
  of ``workers`` processes started and stopped with the engine, or a running Dask cluster joined
  at its scheduler's address. Each worker runs :meth:`Engine.prepare`'s set-up once when it
  starts (a worker that replaces a lost one too); a job whose worker died is run again on another.

:func:`open_engine` picks one from the command line's ``--jobs``, ``--workers`` and ``--cluster``.
"""

from __future__ import annotations

import multiprocessing
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from attendant.errors import AttendantError

T = TypeVar("T")
R = TypeVar("R")

CLUSTER_EXTRA_HINT = "the distributed engine is the `cluster` extra: pip install 'attendant[cluster]'"
"""What to install for ``--workers`` and ``--cluster``."""


class Engine(Protocol):
    """Runs jobs somewhere; see the module docstring.

    Attributes:
        workers: how many jobs run at a time (a cluster's worker count when it was joined).
        inherits: True when the jobs run in this process or in processes forked from it, so
            that what this process loaded (compiled kernels, models) they have already.
        description: one line for the user: which backend, how many workers, where.
    """

    @property
    def workers(self) -> int:
        """Jobs at a time."""
        ...

    @property
    def inherits(self) -> bool:
        """True when jobs run in this process or its forks."""
        ...

    @property
    def description(self) -> str:
        """One line: the backend, its size, where."""
        ...

    def prepare(self, setup: Callable[[], object], name: str) -> None:
        """Run ``setup`` (picklable, module-level) in every worker before its first job, and in any later worker.

        ``name`` identifies the set-up: preparing the same name twice runs it once per worker.
        Engines that :attr:`inherits` run nothing here (the caller sets up this process).
        """
        ...

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """``fn(item)`` for every item, each result as soon as it is done (any order); an error is raised here."""
        ...

    def close(self) -> None:
        """Stop what the engine started (a local cluster); a joined cluster is left running."""
        ...


def ignore_interrupts() -> None:
    """A pool worker's start: Ctrl-C is the parent's to handle (it ends the pool), and SIGTERM ends the worker.

    On Linux the worker also ends when the parent dies (killed: it can no longer hand back results).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform == "linux":
        try:
            import ctypes

            ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


@dataclass
class ProcessPool:
    """``jobs`` forked processes (a new pool per map, so that it inherits what was loaded before it); 1: this process."""

    jobs: int = 1
    inherits: bool = True

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise ValueError(f"jobs must be at least 1, got {self.jobs}")

    @property
    def workers(self) -> int:
        """Jobs at a time."""
        return self.jobs

    @property
    def description(self) -> str:
        """One line: the backend and its size."""
        return "this process" if self.jobs == 1 else f"a pool of {self.jobs} processes on this machine"

    def prepare(self, setup: Callable[[], object], name: str) -> None:
        """Nothing: the forks inherit this process, which the caller sets up."""

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """``fn`` over ``items`` in this process (one job, or one item) or in a fork pool."""
        if self.jobs <= 1 or len(items) <= 1:
            for item in items:
                yield fn(item)
            return
        ctx = multiprocessing.get_context("fork" if sys.platform != "win32" else "spawn")
        with ctx.Pool(min(self.jobs, len(items)), initializer=ignore_interrupts) as pool:
            yield from pool.imap_unordered(fn, items)

    def close(self) -> None:
        """Nothing to stop (each map's pool ends with it)."""


@dataclass(frozen=True)
class EngineChoice:
    """The command line's choice: ``jobs`` pool processes, or a local cluster of ``workers``, or the cluster at ``cluster``.

    ``connect_timeout_s``: how long joining ``cluster`` may take (s) before it is an error.
    """

    jobs: int = 1
    workers: int | None = None
    cluster: str | None = None
    connect_timeout_s: float = 10.0

    @property
    def distributed(self) -> bool:
        """True when the choice needs the distributed engine (``--workers`` or ``--cluster``)."""
        return self.workers is not None or self.cluster is not None


def open_engine(choice: EngineChoice, note: Callable[[str], None] | None = None) -> Engine:
    """The engine ``choice`` names, started (``close`` it after); a user error when it cannot be had.

    Without ``--workers`` and ``--cluster``: the process pool. Otherwise the Dask engine, which
    needs the ``cluster`` extra (:data:`CLUSTER_EXTRA_HINT` when it is missing).
    """
    if not choice.distributed:
        return ProcessPool(choice.jobs)
    if choice.workers is not None and choice.cluster is not None:
        raise AttendantError("give --workers N (a local cluster) or --cluster ADDRESS (a running one), not both")
    try:
        from attendant.experiments.engine_dask import DaskEngine
    except ImportError as exc:
        option = "--cluster" if choice.cluster is not None else "--workers"
        raise AttendantError(
            f"{option} needs Dask distributed ({exc.name} is not installed): {CLUSTER_EXTRA_HINT}"
        ) from None
    engine: Engine = DaskEngine.start(choice.workers, choice.cluster, choice.connect_timeout_s)
    if note is not None:
        note(f"engine: {engine.description}")
    return engine


def engine_note(engine: Engine) -> dict[str, Any]:
    """What a result records of the engine it ran on (JSON-ready): backend description and workers."""
    return {"engine": engine.description, "workers": engine.workers}
