"""Progress of long runs: the callback the layers tell, the bar the commands draw, Ctrl-C and SIGTERM as one line."""

from __future__ import annotations

import io
import os
import signal

import pytest

from attendant.commands.long_run import ProgressBar, clock, interrupts, time_left_s
from attendant.progress import Steps, no_progress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_steps_tell_the_count_from_zero_to_the_total() -> None:
    heard: list[tuple[int, int, str]] = []
    steps = Steps(3, lambda done, total, what="": heard.append((done, total, what)), "reading")
    for name in ("a", "b", "c", "d"):
        steps.done(name)
    assert heard == [(0, 3, "reading"), (1, 3, "a"), (2, 3, "b"), (3, 3, "c"), (3, 3, "d")]  # never past the total
    no_progress(1, 2, "ignored")
    with pytest.raises(ValueError, match="total"):
        Steps(-1, no_progress)


def test_the_time_left_is_the_mean_pace_of_the_steps_done() -> None:
    assert time_left_s(30.0, 3, 10) == pytest.approx(70.0)
    assert time_left_s(30.0, 0, 10) is None  # no step done yet: no estimate
    assert time_left_s(30.0, 10, 10) == 0.0
    assert clock(None) == "-:--" and clock(65.4) == "1:05" and clock(3725.0) == "1:02:05"


def test_on_a_terminal_the_bar_shows_the_count_and_the_time_left() -> None:
    stream = _Terminal()
    with ProgressBar("trials", stream=stream) as bar:
        assert bar.drawn
        bar(2, 8, "")  # two resumed: the estimate counts from here
        bar.line("one trial's line")
        bar(3, 8, "scenario1 subject 0 with")
        assert bar.left_s(3, 8) is not None
        bar._rich.refresh()
    text = stream.getvalue()
    assert "trials" in text and "3/8" in text and "left" in text and "scenario1 subject 0 with" in text
    assert "one trial's line" in text


def test_off_a_terminal_there_is_no_bar_and_lines_are_plain() -> None:
    stream = io.StringIO()
    with ProgressBar("trials", stream=stream) as bar:
        assert not bar.drawn
        bar(1, 4, "x")
        bar.line("[  1/4] a line for the log")
    assert stream.getvalue() == "[  1/4] a line for the log\n"


def test_quiet_shows_nothing_even_on_a_terminal() -> None:
    stream = _Terminal()
    with ProgressBar("trials", quiet=True, stream=stream) as bar:
        assert not bar.drawn
        bar(1, 4, "x")
        bar.line("a line")
    assert stream.getvalue() == ""


def test_sigterm_stops_a_run_as_ctrl_c_does_and_the_handlers_come_back() -> None:
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt), interrupts():
        os.kill(os.getpid(), signal.SIGTERM)
        pytest.fail("SIGTERM did not interrupt")
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
