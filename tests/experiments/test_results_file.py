"""The results file of a resumable run: trials kept whole and exactly, bad files refused and kept, cut lines dropped."""

from __future__ import annotations

import dataclasses
import errno
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attendant.errors import AttendantError
from attendant.experiments.results_file import ResultsFile, trial_key
from attendant.experiments.trial import TrialResult, run_trial
from attendant.experiments.trial_codec import CodecError, decode, decode_trial, encode
from attendant.recognition import load_default_model
from attendant.types import HumanState, Pose2D
from attendant.world.scenario import load_scenario, resolve_scenario

HEADER = {"command": "experiment attending", "version": "0.1.0", "arguments": {"subjects": 2, "seed": 0}, "design": "d"}


@pytest.fixture(scope="module")
def trials() -> list[TrialResult]:
    """Two short trials of scenario2 (with and without adaptation): the first 6 s."""
    scenario = dataclasses.replace(load_scenario(resolve_scenario("scenario2")), duration_s=6.0)
    return [run_trial(scenario, 0, True, load_default_model()), run_trial(scenario, 0, False)]


def _same(a: Any, b: Any, where: str = "result") -> None:
    """``a`` and ``b`` hold the same values, bit for bit, in the same types (numpy scalars as Python numbers)."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tobytes() == b.tobytes(), where
    elif dataclasses.is_dataclass(a):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            _same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), where
    else:
        assert a == b and (type(a) is type(b) or isinstance(a, np.generic)), (where, a, b)


def test_a_trial_comes_back_whole_and_exact(trials: list[TrialResult]) -> None:
    for trial in trials:
        text = json.dumps(encode(trial), allow_nan=False)  # strict JSON: NaN and inf are encoded
        back = decode_trial(json.loads(text))
        _same(trial, back)
        assert json.dumps(back.summary()) == json.dumps(trial.summary())
    assert decode(encode((math.nan, -math.inf, HumanState.SITTING, Pose2D(1.0, 2.0, 0.5)))) == (
        pytest.approx(math.nan, nan_ok=True),
        -math.inf,
        HumanState.SITTING,
        Pose2D(1.0, 2.0, 0.5),
    )


def test_only_the_types_of_a_trial_are_read_back() -> None:
    with pytest.raises(CodecError, match="unknown type"):
        decode({"$type": "Path", "fields": {}})
    with pytest.raises(CodecError, match="not an array"):
        decode({"$array": "|O", "shape": [1], "data": ""})
    with pytest.raises(CodecError, match="cannot encode"):
        encode(Path("x"))
    with pytest.raises(CodecError, match="not a trial result"):
        decode_trial(encode(Pose2D(0.0, 0.0)))


def _keys(results: list[TrialResult]) -> list[list[Any]]:
    return [trial_key(r) for r in results]


def test_trials_are_kept_and_read_back_in_their_places(tmp_path: Path, trials: list[TrialResult]) -> None:
    path = tmp_path / "results.jsonl"
    with ResultsFile(path, HEADER, _keys(trials)) as store:
        assert store.done == {}
        store.append(1, trials[1])
    assert json.loads(path.read_text().splitlines()[0])["command"] == "experiment attending"
    with ResultsFile(path, HEADER, _keys(trials)) as again:
        assert list(again.done) == [1]
        _same(again.done[1], trials[1])
        again.append(0, trials[0])
    with ResultsFile(path, HEADER, _keys(trials)) as third:
        assert sorted(third.done) == [0, 1]


def test_a_line_cut_short_is_dropped_and_the_run_goes_on(tmp_path: Path, trials: list[TrialResult]) -> None:
    path = tmp_path / "results.jsonl"
    with ResultsFile(path, HEADER, _keys(trials)) as store:
        store.append(0, trials[0])
    whole = path.read_bytes()
    path.write_bytes(whole + b'{"index": 1, "key": ["scenario2", 0, "with')  # killed while writing
    with ResultsFile(path, HEADER, _keys(trials)) as store:
        assert list(store.done) == [0]
        store.append(1, trials[1])
    with ResultsFile(path, HEADER, _keys(trials)) as store:
        assert sorted(store.done) == [0, 1]


class _FullDisk:
    """A file whose disk fills up after ``room`` more bytes: the write is partial, then ENOSPC."""

    def __init__(self, raw: Any, room: int) -> None:
        self.raw = raw
        self.room = room

    def __getattr__(self, name: str) -> Any:
        return getattr(self.raw, name)

    def write(self, data: bytes) -> int:
        self.raw.write(data[: self.room])
        raise OSError(errno.ENOSPC, "No space left on device")


def test_a_full_disk_loses_only_the_trial_being_written(tmp_path: Path, trials: list[TrialResult]) -> None:
    path = tmp_path / "results.jsonl"
    store = ResultsFile(path, HEADER, _keys(trials))
    store.append(0, trials[0])
    store._file = _FullDisk(store._file, 1000)  # type: ignore[assignment]
    with pytest.raises(OSError, match="No space left"):
        store.append(1, trials[1])
    store.close()
    with ResultsFile(path, HEADER, _keys(trials)) as again:  # room again: the same command goes on
        assert list(again.done) == [0]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"command": "experiment recognition"}, "results of `attendant experiment recognition`, not of"),
        ({"version": "0.0.1"}, "results of attendant 0.0.1 (format 1); this is attendant 0.1.0"),
        ({"arguments": {"subjects": 3, "seed": 0}}, "results of other arguments: subjects 3 (now 2)"),
        ({"design": "other"}, "results of other trials with the same arguments"),
    ],
)
def test_a_file_of_another_run_is_refused_and_kept(
    tmp_path: Path, trials: list[TrialResult], change: dict[str, Any], message: str
) -> None:
    path = tmp_path / "results.jsonl"
    with ResultsFile(path, {**HEADER, **change}, _keys(trials)) as store:
        store.append(0, trials[0])
    before = path.read_bytes()
    with pytest.raises(AttendantError, match="the file is kept") as err:
        ResultsFile(path, HEADER, _keys(trials))
    assert str(err.value).startswith(f"{path}: ") and message in str(err.value)
    assert path.read_bytes() == before


def test_a_file_that_is_not_a_results_file_is_refused_and_kept(tmp_path: Path, trials: list[TrialResult]) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text("trial,outcome\n1,settled\n")
    with pytest.raises(AttendantError, match="not a results file of `attendant experiment attending`"):
        ResultsFile(path, HEADER, _keys(trials))
    assert path.read_text() == "trial,outcome\n1,settled\n"
    good = tmp_path / "good.jsonl"
    with ResultsFile(good, HEADER, _keys(trials)) as store:
        store.append(0, trials[0])
    lines = good.read_text().splitlines()
    with pytest.raises(AttendantError, match="line 2: a trial this run does not have at that place"):
        ResultsFile(good, HEADER, _keys(trials[::-1]))  # the same arguments, but trial 0 is another one
    good.write_text("\n".join([lines[0], "not json", lines[1]]) + "\n")  # a broken line before a whole one
    with pytest.raises(AttendantError, match="line 2 is not a trial record"):
        ResultsFile(good, HEADER, _keys(trials))
