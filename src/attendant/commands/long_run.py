"""What the long commands share: a progress bar on stderr, ``--quiet``, and Ctrl-C or SIGTERM as one line.

:class:`ProgressBar` is the command line's :class:`attendant.progress.Progress`: a bar with the
count, the time so far and an estimate of the time left (rich), drawn on stderr only when
stderr is a terminal and ``--quiet`` is not given. Lines a command prints through
:meth:`ProgressBar.line` appear above the bar, or plainly when there is no bar (a log file),
and not at all with ``--quiet``. :func:`interrupts` makes SIGINT and SIGTERM stop a run as
Ctrl-C does: the command line then prints one line (``attendant: interrupted``) and exits 130.
Building the parser imports no terminal library: rich is imported when a bar is drawn.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import TracebackType
from typing import Any, TextIO

QUIET_HELP = "no progress on stderr (no bar, no per-step lines); results, warnings and errors are still printed"


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """Add ``--quiet`` (see :data:`QUIET_HELP`)."""
    parser.add_argument("--quiet", action="store_true", help=QUIET_HELP)


def time_left_s(elapsed_s: float, done: int, total: int) -> float | None:
    """Estimated time (s) to finish ``total`` steps when ``done`` took ``elapsed_s`` (s); None before the first."""
    if done <= 0 or elapsed_s < 0:
        return None
    return max(total - done, 0) * elapsed_s / done


def clock(seconds: float | None) -> str:
    """``h:mm:ss`` (or ``m:ss`` under an hour) of a duration in s; ``-:--`` when unknown."""
    if seconds is None:
        return "-:--"
    whole = round(seconds)
    h, rest = divmod(whole, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or unusual stream
        return False


class ProgressBar:
    """A :class:`attendant.progress.Progress` drawn on ``stream`` (stderr) while the ``with`` block runs.

    ``label`` heads the bar (``"trials"``). The estimate of the time left counts from the first
    call (which gives the steps already done, e.g. resumed ones) at the mean pace of the steps
    done since; ``estimate=False`` leaves it out (steps of very different lengths). ``terminal``
    overrides the check of ``stream`` (for tests).
    """

    def __init__(
        self,
        label: str,
        quiet: bool = False,
        stream: TextIO | None = None,
        terminal: bool | None = None,
        estimate: bool = True,
    ) -> None:
        self.label = label
        self.quiet = quiet
        self.estimate = estimate
        self.stream = stream if stream is not None else sys.stderr
        is_terminal = _is_terminal(self.stream) if terminal is None else terminal
        self.drawn = not quiet and is_terminal
        self._rich: Any = None
        self._task: Any = None
        self._base: tuple[float, int] | None = None

    def __enter__(self) -> ProgressBar:
        if self.drawn:
            self._rich = _rich_progress(self)
            self._rich.start()
            self._task = self._rich.add_task(self.label, total=None, what="")
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if self._rich is not None:
            self._rich.stop()
            self._rich = None

    def __call__(self, done: int, total: int, what: str = "") -> None:
        """Show ``done`` of ``total`` steps and ``what`` the run is on."""
        if self._rich is None:
            return
        if self._base is None:
            self._base = (time.monotonic(), done)
        self._rich.update(self._task, completed=done, total=total, what=what)

    def left_s(self, done: int, total: int) -> float | None:
        """The estimate of the time left (s) the bar shows at ``done`` of ``total``."""
        if self._base is None:
            return None
        t0, done0 = self._base
        return time_left_s(time.monotonic() - t0, done - done0, total - done0)

    def line(self, text: str) -> None:
        """Print one line on ``stream``: above the bar while it is drawn; nothing with ``quiet``."""
        if self.quiet:
            return
        if self._rich is not None:
            self._rich.console.print(text, markup=False, highlight=False, soft_wrap=True)
        else:
            print(text, file=self.stream, flush=True)


def _rich_progress(bar: ProgressBar) -> Any:
    """The rich ``Progress`` that draws ``bar``: label, bar, count, time so far, time left, what it is on."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, Task, TextColumn
    from rich.text import Text

    class TimeLeft(ProgressColumn):
        def render(self, task: Task) -> Text:
            total = int(task.total) if task.total is not None else 0
            return Text(f"{clock(bar.left_s(int(task.completed), total))} left", style="progress.remaining")

    class Elapsed(ProgressColumn):
        def render(self, task: Task) -> Text:
            return Text(clock(task.elapsed), style="progress.elapsed")

    console = Console(file=bar.stream, force_terminal=True)  # drawn only on a terminal
    columns: list[ProgressColumn] = [TextColumn("{task.description}"), BarColumn(bar_width=30), MofNCompleteColumn()]
    columns += [Elapsed(), TimeLeft()] if bar.estimate else [Elapsed()]
    return Progress(
        *columns,
        TextColumn("{task.fields[what]}", style="dim"),
        console=console,
        transient=True,
        redirect_stdout=False,  # stdout may be a pipe for the JSON: never draw on it
        redirect_stderr=True,
    )


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def stop_on_signals() -> None:
    """From now on SIGINT and SIGTERM stop the process as Ctrl-C does (``KeyboardInterrupt``).

    Also when it was started in the background of a script, where SIGINT is ignored, and by
    ``ros2 launch``, ``docker stop`` or systemd (SIGTERM): a node then stops the robot and
    prints its summary. :func:`interrupts` does the same for a block and restores the handlers.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)


@contextmanager
def interrupts() -> Iterator[None]:
    """Inside: SIGINT and SIGTERM stop the run as Ctrl-C does (``KeyboardInterrupt``); the handlers are restored after.

    Also when SIGINT was ignored (started in the background of a script). Off the main thread
    (where signals cannot be handled) it changes nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    stop_on_signals()
    try:
        yield
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)
