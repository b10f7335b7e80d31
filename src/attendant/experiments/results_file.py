"""The results file of a resumable run: one JSON line per finished trial, after a header line.

The header names the command, the attendant's version, the file's format and the run's
arguments (with a digest of everything that decides the trials: scenario files, seeds,
configuration). Each later line is one finished trial, whole (:mod:`attendant.experiments.trial_codec`),
with its place in the run's fixed order. Lines are appended and flushed to disk one trial at a
time, so a run stopped in any way (Ctrl-C, a killed process, a full disk) loses at most the
trials it was running; the same command then reads the file and runs only the rest.

A file that is not this command's, or of another version or other arguments, is refused with an
:class:`~attendant.errors.AttendantError` naming it, and never overwritten. A last line cut
short (the process died while writing it) is dropped.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from attendant.errors import AttendantError
from attendant.experiments.trial import TrialResult
from attendant.experiments.trial_codec import CodecError, decode_trial, encode

RESULTS_NAME = "results.jsonl"
"""The results file's name in a run's output folder."""
FORMAT = 1
"""The layout of the lines; a file of another format is refused."""


def trial_key(result: TrialResult) -> list[Any]:
    """What identifies a trial in its run: scenario, subject and condition."""
    return [result.scenario, result.subject, "with" if result.adaptive else "without"]


def _kept(path: Path, why: str) -> AttendantError:
    return AttendantError(
        f"{path}: {why}; the file is kept as it is: rerun with its arguments, move it away, or give another --out"
    )


def _differences(was: Mapping[str, Any], now: Mapping[str, Any]) -> str:
    keys = sorted(set(was) | set(now))
    diffs = [f"{k} {json.dumps(was.get(k))} (now {json.dumps(now.get(k))})" for k in keys if was.get(k) != now.get(k)]
    return ", ".join(diffs)


class ResultsFile:
    """The results file at ``path`` of a run whose header is ``header`` (command, version, format, arguments).

    Opening reads the trials already there (:attr:`done`, by their place in the run) after
    checking the header and that each trial is the one ``keys`` expects at its place; a new file
    gets the header. :meth:`append` adds one finished trial.
    """

    def __init__(self, path: Path, header: Mapping[str, Any], keys: Sequence[list[Any]]) -> None:
        self.path = path
        self.header: dict[str, Any] = json.loads(json.dumps({"format": FORMAT, **header}))
        self.done: dict[int, TrialResult] = {}
        self._keys = list(keys)
        end = self._read() if path.exists() else self._create()
        self._file = open(path, "r+b")  # noqa: SIM115  (kept open for the run's appends)
        self._file.truncate(end)  # a last line cut short goes
        self._file.seek(end)

    def _create(self) -> int:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        line = (json.dumps(self.header, sort_keys=True) + "\n").encode()
        part = self.path.with_name(self.path.name + ".part")
        with open(part, "wb") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
        os.replace(part, self.path)  # the header whole, or no file
        return len(line)

    def _read(self) -> int:
        """Check the file and load its trials; the byte offset where its last complete line ends."""
        if not self.path.is_file():
            raise _kept(self.path, "exists and is not a file")
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        try:
            head = json.loads(lines[0])
        except (UnicodeDecodeError, ValueError):
            head = None
        what = f"`attendant {self.header['command']}`"
        if not isinstance(head, dict) or "command" not in head or len(lines) < 2:
            raise _kept(self.path, f"not a results file of {what} (its first line is not a results header)")
        if head["command"] != self.header["command"]:
            raise _kept(self.path, f"results of `attendant {head['command']}`, not of {what}")
        for key in ("format", "version"):
            if head.get(key) != self.header[key]:
                raise _kept(
                    self.path,
                    f"results of attendant {head.get('version')} (format {head.get('format')}); this is attendant "
                    f"{self.header['version']} (format {FORMAT})",
                )
        if head.get("arguments") != self.header["arguments"]:
            raise _kept(
                self.path,
                f"results of other arguments: {_differences(head.get('arguments') or {}, self.header['arguments'])}",
            )
        if head.get("design") != self.header.get("design"):
            raise _kept(
                self.path,
                "results of other trials with the same arguments (a scenario file, a map or the experiment's "
                "configuration changed since)",
            )
        end = len(lines[0]) + 1
        # every line but the last ended with a newline; the last is empty or was cut short: dropped
        for number, raw in enumerate(lines[1:-1], start=2):
            try:
                record = json.loads(raw)
                index = record["index"]
                result = decode_trial(record["trial"])
            except (UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
                detail = str(exc) if isinstance(exc, CodecError) else type(exc).__name__
                raise _kept(self.path, f"line {number} is not a trial record ({detail})") from None
            if not (isinstance(index, int) and 0 <= index < len(self._keys)) or trial_key(result) != self._keys[index]:
                raise _kept(self.path, f"line {number}: a trial this run does not have at that place")
            self.done[index] = result
            end += len(raw) + 1
        return end

    def append(self, index: int, result: TrialResult) -> None:
        """Add the finished trial at place ``index`` of the run, on disk before this returns."""
        record = {"index": index, "key": trial_key(result), "trial": encode(result)}
        self._file.write((json.dumps(record, allow_nan=False) + "\n").encode())
        self._file.flush()
        os.fsync(self._file.fileno())
        self.done[index] = result

    def close(self) -> None:
        """Close the file (its lines are on disk already)."""
        self._file.close()

    def __enter__(self) -> ResultsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
