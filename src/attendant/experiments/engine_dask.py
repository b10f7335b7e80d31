"""The Dask distributed backend of :mod:`attendant.experiments.engine` (the ``cluster`` extra).

:meth:`DaskEngine.start` either starts a local cluster (one scheduler in this process, ``workers``
worker processes of one thread each, on 127.0.0.1, no dashboard), stopped by :meth:`close`, or
joins a running cluster at its scheduler's address (``tcp://host:8786``), left running. Jobs are
submitted all at once; the scheduler hands them to free workers, and when a worker dies (killed,
out of memory, its machine gone) the jobs it held are run again on the others (up to Dask's
``distributed.scheduler.allowed-failures``, 3, per job). Every worker runs the set-ups of
:meth:`DaskEngine.prepare` once when it starts, a worker that replaces a lost one too. Joining
checks that the workers run this version of attendant: the jobs are its functions, by name.
"""

from __future__ import annotations

import logging
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import dask
from distributed import Client, LocalCluster, as_completed
from distributed.diagnostics.plugin import WorkerPlugin

from attendant import __version__
from attendant.errors import AttendantError

T = TypeVar("T")
R = TypeVar("R")

LOGGERS = ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker", "tornado")
"""Loggers silenced below ERROR: a worker restarted after a kill is the engine's business, not the user's."""


WORKER_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.admin.large-graph-warning-threshold": "1GB",
    "logging.distributed": "error",
}
"""Dask settings of a local cluster's workers: no statistical profiler (it samples every 10 ms) and a slow
system monitor, so that a worker's CPU goes to its trials; on a running cluster, the same as environment
variables of its workers (docs/cluster.md)."""


class _SetUp(WorkerPlugin):
    """Runs one set-up callable when a worker starts (``WorkerPlugin.setup``)."""

    def __init__(self, setup: Callable[[], object]) -> None:
        self.setup_call = setup

    def setup(self, worker: Any) -> None:
        """Called by the worker once, before its first job."""
        self.setup_call()


def worker_identity() -> dict[str, Any]:
    """A worker's attendant version and process id (run on each worker when joining and by the benchmark)."""
    return {"version": __version__, "pid": os.getpid()}


def _quiet() -> None:
    for name in LOGGERS:
        logging.getLogger(name).setLevel(logging.ERROR)


class DaskEngine:
    """A Dask cluster running jobs; see the module docstring. Made by :meth:`start`."""

    inherits = False

    def __init__(self, client: Client, cluster: LocalCluster | None, description: str) -> None:
        self.client: Any = client  # distributed's classes are untyped
        self.cluster: Any = cluster
        self.description = description
        self._prepared: set[str] = set()

    @classmethod
    def start(cls, workers: int | None, address: str | None, timeout_s: float = 10.0) -> DaskEngine:
        """A local cluster of ``workers`` processes, or the running cluster at ``address`` (one of the two).

        A user error (:class:`~attendant.errors.AttendantError`, one line) when the address is not
        one, nothing answers there within ``timeout_s`` (s), no worker joins it in that time, or
        its workers run another version of attendant.
        """
        _quiet()
        dask.config.set(WORKER_CONFIG)
        if address is None:
            n = workers or 1
            # the workers ignore Ctrl-C (a terminal sends it to the whole group): the command stops them itself
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                cluster = LocalCluster(  # type: ignore[no-untyped-call]
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address="127.0.0.1:0",
                    silence_logs=logging.ERROR,
                )
            finally:
                signal.signal(signal.SIGINT, previous)
            client = Client(cluster)  # type: ignore[no-untyped-call]
            return cls(client, cluster, f"a local Dask cluster of {n} worker process(es)")
        try:
            client = Client(address, timeout=timeout_s)  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError, ValueError) as exc:
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise AttendantError(
                f"--cluster {address}: no Dask scheduler answered within {timeout_s:g} s ({why}); "
                "start one (`dask scheduler`) or check the address"
            ) from None
        try:
            client.wait_for_workers(1, timeout=timeout_s)
        except (TimeoutError, OSError):
            client.close()  # type: ignore[no-untyped-call]
            raise AttendantError(
                f"--cluster {address}: the scheduler answers but no worker joined within {timeout_s:g} s "
                "(start workers with `dask worker " + address + "`)"
            ) from None
        versions = {ident["version"] for ident in client.run(worker_identity).values()}
        if versions != {__version__}:
            client.close()  # type: ignore[no-untyped-call]
            raise AttendantError(
                f"--cluster {address}: its workers run attendant {', '.join(sorted(map(str, versions)))}; "
                f"this is {__version__}: install the same version on every worker"
            )
        count = len(client.scheduler_info(n_workers=-1)["workers"])
        return cls(client, None, f"the Dask cluster at {address} ({count} worker(s) when joined)")

    @property
    def workers(self) -> int:
        """The workers connected now (at least 1)."""
        return max(1, len(self.client.scheduler_info(n_workers=-1)["workers"]))

    def prepare(self, setup: Callable[[], object], name: str) -> None:
        """Run ``setup`` on every worker now and on every worker that joins later (once per ``name``)."""
        if name in self._prepared:
            return
        self.client.register_plugin(_SetUp(setup), name=f"attendant-{name}")
        self._prepared.add(name)

    def map_unordered(self, fn: Callable[[T], R], items: Sequence[T]) -> Iterator[R]:
        """Submit every item; yield each result as it arrives. A job that failed on every try raises here."""
        from distributed.scheduler import KilledWorker

        futures: list[Any] = [self.client.submit(fn, item, pure=False) for item in items]
        pending: Any = as_completed(futures)  # type: ignore[no-untyped-call]
        try:
            for future in pending:
                try:
                    result: R = future.result()
                except KilledWorker as exc:
                    raise AttendantError(
                        f"a job's worker died on each of its tries ({exc}); the jobs finished so far are kept"
                    ) from None
                future.release()
                yield result
        finally:
            for future in futures:
                if not future.done():
                    future.cancel()

    def worker_pids(self) -> dict[str, int]:
        """Each worker's address -> its process id."""
        return {address: int(ident["pid"]) for address, ident in self.client.run(worker_identity).items()}

    def kill_worker(self) -> int:
        """Kill one worker process (SIGKILL), as a crash would (the benchmark's and the tests' fault); its pid."""
        pids = self.worker_pids()
        pid = pids[sorted(pids)[0]]
        os.kill(pid, signal.SIGKILL)
        return pid

    def close(self) -> None:
        """Disconnect; stop the local cluster when it is this engine's."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()
