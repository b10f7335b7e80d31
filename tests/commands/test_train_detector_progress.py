"""``attendant train detector`` counts the trees it fits, with the time left: on a terminal only, never with ``--quiet``."""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

import pytest

from attendant.cli import main

SMALL = ["train", "detector", "--real", "no", "--sim-scans", "60", "--trees", "3"]
"""Simulated scans only, three trees: 3 x (3 calibration folds + the model) = 12 trees, in seconds."""


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_on_a_terminal_the_fit_shows_its_tree_count_and_the_time_left(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main([*SMALL, "--out", str(tmp_path / "m.npz"), "--json"]) == 0
    text = terminal.getvalue()
    assert "reading data" in text and "simulating 60 scans" in text
    assert "fitting 3 boosted trees 4 times (3 calibration folds, then the model) ..." in text
    assert "trees" in text and "12/12" in text and "left" in text  # the bar: count, time so far, time left
    assert json.loads(capsys.readouterr().out)["kind"] == "boosted_trees"  # stdout keeps only the JSON


def test_off_a_terminal_and_with_quiet_there_is_no_bar(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*SMALL, "--out", str(tmp_path / "m.npz")]) == 0
    err = capsys.readouterr().err
    assert "12/12" not in err and "left" not in err
    assert err.splitlines() == [
        "reading 0 bags and simulating 60 scans ...",
        "fitting 3 boosted trees 4 times (3 calibration folds, then the model) ...",
        f"wrote the model to {(tmp_path / 'm.npz').resolve()} (use it with --model {tmp_path / 'm.npz'})",
    ]
    assert main([*SMALL, "--out", str(tmp_path / "m.npz"), "--quiet"]) == 0
    assert capsys.readouterr().err.splitlines() == [
        f"wrote the model to {(tmp_path / 'm.npz').resolve()} (use it with --model {tmp_path / 'm.npz'})"
    ]
