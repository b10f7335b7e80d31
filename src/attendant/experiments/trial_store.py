"""The results store: one Parquet file per finished trial in a folder, for analysts to query directly.

Layout of a store ``STORE/``:

- ``store.json``: the store's format (:data:`STORE_FORMAT`) and the attendant version that made
  it. A store of another format or version is refused with one line, and nothing is written.
- ``trials/part-<run>-<index>.parquet``: one row per trial (:func:`trial_row`): the run (a digest
  of the command, its arguments and its design), the trial's place in it, family, split, scenario,
  subject, episode seed, condition, the configuration (the parameters set away from their defaults,
  as JSON, and one column per parameter), the outcome, every measure, timing, and the whole trial
  (:mod:`attendant.experiments.trial_codec`, JSON) so that a summary of the store is the run's.

A part is written to a hidden temporary file and renamed into place, so a run killed at any
moment leaves whole parts only and loses at most the trials in flight; a part's name is fixed by
its run and place, so a trial is kept once however often it ran (a retry after a lost worker, a
rerun). Any Parquet reader takes the folder: ``duckdb -c "SELECT family, condition,
avg(face_time_s) FROM 'STORE/trials/*.parquet' GROUP BY ALL"``, ``pyarrow.dataset.dataset(STORE/trials)``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from attendant import __version__
from attendant.errors import AttendantError
from attendant.experiments.trial import TrialResult
from attendant.experiments.trial_codec import CodecError, decode_trial, encode

STORE_FORMAT = 1
"""The layout of a store's rows; a store of another format is refused."""
META_NAME = "store.json"
"""The store's description file."""
TRIALS_DIR = "trials"
"""The folder of the store's Parquet parts."""
STORE_EXTRA_HINT = "the results store is Parquet through pyarrow: pip install 'attendant[cluster]'"
"""What to install for ``--store`` and ``results summarise``."""


def _pyarrow() -> Any:
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise AttendantError(f"--store needs pyarrow, which is not installed: {STORE_EXTRA_HINT}") from None
    return pyarrow


def _kept(path: Path, why: str) -> AttendantError:
    return AttendantError(f"{path}: {why}; nothing was written: give another --store, or use that version")


def _check_meta(path: Path) -> None:
    meta_path = path / META_NAME
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        raise _kept(path, f"{META_NAME} is not a results store description") from None
    if not isinstance(meta, dict) or "store_format" not in meta:
        raise _kept(path, f"{META_NAME} is not a results store description")
    if meta.get("store_format") != STORE_FORMAT or meta.get("attendant_version") != __version__:
        raise _kept(
            path,
            f"a results store of attendant {meta.get('attendant_version')} (store format {meta.get('store_format')}); "
            f"this is attendant {__version__} (store format {STORE_FORMAT})",
        )


def open_store(path: Path, create: bool = True) -> Path:
    """Check (or, with ``create``, make) the store folder ``path``; the folder of its parts.

    Refused with one line (an :class:`~attendant.errors.AttendantError`), and nothing written:
    a file, a folder with other things in it and no ``store.json``, or a store of another format
    or version; without ``create``, a missing store.
    """
    _pyarrow()
    if path.exists() and not path.is_dir():
        raise _kept(path, "exists and is not a results store folder")
    if (path / META_NAME).exists():
        _check_meta(path)
    elif not create:
        raise AttendantError(f"{path}: no results store here (no {META_NAME})")
    elif path.exists() and any(path.iterdir()):
        raise _kept(path, f"a folder that is not a results store (no {META_NAME}, and not empty)")
    else:
        path.mkdir(parents=True, exist_ok=True)
        meta = {"store_format": STORE_FORMAT, "attendant_version": __version__, "layout": "trials/*.parquet"}
        part = path / f".{META_NAME}.tmp"
        part.write_text(json.dumps(meta, indent=1) + "\n")
        os.replace(part, path / META_NAME)
    trials = path / TRIALS_DIR
    trials.mkdir(exist_ok=True)
    return trials


def run_digest(command: str, arguments: Mapping[str, Any], design: str) -> str:
    """A run's identity in a store: 16 hex digits of the command, its arguments and its design digest."""
    text = json.dumps({"command": command, "arguments": arguments, "design": design}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class TrialPlace:
    """What the store records of a trial beside its result: where it sits in its run and what it is.

    ``family``: the generated family (``shipped`` for the paper's scenarios, a folder's name for
    ``--scenario-dir``); ``split``: its seed split (None for shipped ones); ``seed``: the episode's seed.
    """

    index: int
    family: str
    split: str | None
    seed: int


def _finite(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def trial_row(
    result: TrialResult,
    place: TrialPlace,
    run: Mapping[str, Any],
    config: Mapping[str, Any],
) -> dict[str, Any]:
    """The store's row of one trial (column -> value); ``run``: command, run, design, arguments, trials, recogniser.

    ``config``: the parameters set away from their defaults (name -> value; a sweep's point).
    """
    summary = result.summary()
    row: dict[str, Any] = {
        "store_format": STORE_FORMAT,
        "attendant_version": __version__,
        "command": run["command"],
        "run": run["run"],
        "design": run["design"],
        "arguments": json.dumps(run["arguments"], sort_keys=True),
        "run_trials": int(run["trials"]),
        "recogniser": run.get("recogniser"),
        "config": json.dumps(dict(config), sort_keys=True),
        "trial_index": place.index,
        "family": place.family,
        "split": place.split,
        "scenario": result.scenario,
        "subject": result.subject,
        "seed": place.seed,
        "condition": "with" if result.adaptive else "without",
        "adaptive": result.adaptive,
        "outcome": result.outcome,
    }
    for name, value in config.items():
        row[f"param.{name}"] = value
    for name in sorted(result.measures):
        row[name] = _finite(result.measures[name])
    row.update(
        {
            "sat_at_s": result.sat_at_s,
            "arrived_at_s": result.arrived_at_s,
            "recognised_at_s": result.recognised_at_s,
            "settle_after_switch_s": _finite(result.settle_after_switch_s),
            "follow_distance_m": _finite(result.follow_distance_m),
            "follow_distance_steady_m": _finite(result.follow_distance_steady_m),
            "contacts": len(result.contacts),
            "false_sittings": result.false_sittings,
            "sim_s": result.sim_s,
            "wall_s": result.wall_s,
            "cycle_ms_median": summary["cycle_ms_median"],
            "trial": json.dumps(encode(result), allow_nan=False),
        }
    )
    return row


def part_name(run: str, index: int) -> str:
    """The file name of the part holding trial ``index`` of ``run``."""
    return f"part-{run}-{index:06d}.parquet"


_STRINGS = frozenset(
    {"attendant_version", "command", "run", "design", "arguments", "recogniser", "config", "family", "split"}
    | {"scenario", "condition", "outcome", "trial"}
)
_INTEGERS = frozenset({"store_format", "run_trials", "trial_index", "subject", "seed", "contacts", "false_sittings"})


def _column_type(pa: Any, name: str, value: Any) -> Any:
    """A column's Parquet type: fixed for the store's own columns, float64 for measures, a parameter's by its value."""
    if name in _STRINGS:
        return pa.string()
    if name in _INTEGERS:
        return pa.int64()
    if name == "adaptive" or isinstance(value, bool):
        return pa.bool_()
    if name.startswith("param.") and isinstance(value, int):
        return pa.int64()
    if name.startswith("param.") and isinstance(value, str):
        return pa.string()
    return pa.float64()


def write_part(trials: Path, row: Mapping[str, Any]) -> Path:
    """Write one row as its own Parquet part in ``trials`` (atomic: whole or absent); an existing part is kept."""
    pa = _pyarrow()
    final = trials / part_name(str(row["run"]), int(row["trial_index"]))
    if final.exists():
        return final
    schema = pa.schema([(name, _column_type(pa, name, value)) for name, value in row.items()])
    table = pa.Table.from_pylist([dict(row)], schema=schema)
    tmp = trials / f".{final.name}.{os.getpid()}.tmp"
    pa.parquet.write_table(table, tmp, compression="zstd")
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    return final


def read_rows(trials: Path, run: str | None = None, columns: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Every row of the store's parts (of one ``run`` when given), as dicts, in part-name order."""
    pa = _pyarrow()
    pattern = f"part-{run}-*.parquet" if run is not None else "part-*.parquet"
    rows: list[dict[str, Any]] = []
    for path in sorted(trials.glob(pattern)):
        try:
            table = pa.parquet.read_table(path, columns=list(columns) if columns is not None else None)
        except (OSError, ValueError, pa.lib.ArrowException) as exc:
            raise AttendantError(f"{path}: not a readable Parquet part ({exc})") from None
        rows.extend(table.to_pylist())
    return rows


def decode_row(row: Mapping[str, Any], where: Path) -> TrialResult:
    """The whole trial a row holds; a user error naming ``where`` when it is not one."""
    try:
        return decode_trial(json.loads(row["trial"]))
    except (CodecError, ValueError, KeyError, TypeError) as exc:
        raise AttendantError(f"{where}: a row of run {row.get('run')} is not a whole trial ({exc})") from None


class StoreRun:
    """One run's view of a store: the trials of the run already kept (:attr:`done`), and :meth:`append`.

    ``header``: command, arguments, design digest, trials (count) and recogniser of the run;
    ``places``: each planned trial's :class:`TrialPlace` in the run's order; ``keys``: what each
    place must hold (scenario, subject, condition), checked when reading back.
    """

    def __init__(
        self,
        store: Path,
        header: Mapping[str, Any],
        places: Sequence[TrialPlace],
        keys: Sequence[list[Any]],
        config: Mapping[str, Any] | None = None,
    ) -> None:
        self.path = store
        self.trials = open_store(store)
        self.run = run_digest(str(header["command"]), header["arguments"], str(header["design"]))
        self.header = {**header, "run": self.run}
        self.places = list(places)
        self.config = dict(config or {})
        self.done: dict[int, TrialResult] = {}
        for row in read_rows(self.trials, self.run):
            index = int(row["trial_index"])
            result = decode_row(row, self.trials / part_name(self.run, index))
            key = [result.scenario, result.subject, "with" if result.adaptive else "without"]
            if not 0 <= index < len(keys) or key != list(keys[index]):
                raise AttendantError(f"{self.trials / part_name(self.run, index)}: a trial this run does not have")
            self.done[index] = result

    def append(self, index: int, result: TrialResult) -> None:
        """Keep the finished trial at place ``index`` (on disk before this returns; once, whatever happens)."""
        if index in self.done:
            return
        write_part(self.trials, trial_row(result, self.places[index], self.header, self.config))
        self.done[index] = result

    def close(self) -> None:
        """Nothing to close: every part is whole on disk once written."""
