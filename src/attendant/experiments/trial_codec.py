"""A :class:`~attendant.experiments.trial.TrialResult` as JSON and back, exactly.

The results file of a resumable run (:mod:`attendant.experiments.results_file`) keeps every
finished trial whole, so that a resumed run summarises, tabulates and draws what an
uninterrupted one does. Numbers come back bit for bit: floats as JSON numbers (Python writes
the shortest text that reads back to the same double), non-finite ones as ``{"$float": "nan"}``,
arrays as their raw bytes (zlib, base64) with dtype and shape. Only the types of a trial result
are read back (:data:`TYPES`), so a file can name no other class.
"""

from __future__ import annotations

import base64
import dataclasses
import enum
import math
import zlib
from typing import Any

import numpy as np

from attendant.behaviour.waiting_types import ScoreMaps, WaitingPosition
from attendant.experiments.attending_metrics import TrialLog
from attendant.experiments.trial import TrialResult
from attendant.types import HumanState, Pose2D

TYPES: dict[str, type[Any]] = {cls.__name__: cls for cls in (TrialResult, TrialLog, WaitingPosition, ScoreMaps, Pose2D)}
"""The dataclasses a trial result is made of, by name."""
ENUMS: dict[str, type[enum.Enum]] = {HumanState.__name__: HumanState}
"""The enumerations in a trial result, by name."""
DTYPES = frozenset({"<f8", "<f4", "<i8", "<i4", "|b1", "|u1"})
"""Array element types a trial result holds (little-endian numbers and booleans; never objects)."""


class CodecError(ValueError):
    """A JSON value that is not an encoded trial result (what is wrong, in the message)."""


def encode(value: Any) -> Any:
    """``value`` (a trial result or any part of one) as JSON-ready data."""
    if isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        if array.dtype.str not in DTYPES:
            raise CodecError(f"cannot encode an array of {array.dtype}")
        data = base64.b64encode(zlib.compress(array.tobytes(), 6)).decode("ascii")
        return {"$array": array.dtype.str, "shape": list(array.shape), "data": data}
    if isinstance(value, np.generic):
        return encode(value.item())
    if isinstance(value, enum.Enum):
        return {"$enum": type(value).__name__, "value": value.value}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        name = type(value).__name__
        if TYPES.get(name) is not type(value):
            raise CodecError(f"cannot encode a {name}")
        return {"$type": name, "fields": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    if isinstance(value, float) and not math.isfinite(value):
        return {"$float": repr(value)}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, tuple):
        return {"$tuple": [encode(v) for v in value]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        for key in value:
            if not isinstance(key, str) or key.startswith("$"):
                raise CodecError(f"cannot encode a mapping key {key!r}")
        return {key: encode(v) for key, v in value.items()}
    raise CodecError(f"cannot encode a {type(value).__name__}")


def _array(doc: dict[str, Any]) -> np.ndarray:
    kind, shape = doc.get("$array"), doc.get("shape")
    if kind not in DTYPES or not isinstance(shape, list) or not all(isinstance(n, int) and n >= 0 for n in shape):
        raise CodecError(f"not an array: dtype {kind!r}, shape {shape!r}")
    try:
        raw = zlib.decompress(base64.b64decode(str(doc.get("data", "")), validate=True))
    except (ValueError, zlib.error) as exc:
        raise CodecError(f"array data unreadable: {exc}") from None
    dtype = np.dtype(kind)
    if len(raw) != dtype.itemsize * math.prod(shape):
        raise CodecError(f"array data of {len(raw)} bytes does not fill shape {shape} of {kind}")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def decode(doc: Any) -> Any:
    """The value that :func:`encode` made ``doc`` from; a :class:`CodecError` for anything else."""
    if isinstance(doc, list):
        return [decode(v) for v in doc]
    if not isinstance(doc, dict):
        if doc is None or isinstance(doc, (bool, int, float, str)):
            return doc
        raise CodecError(f"unexpected {type(doc).__name__}")
    if "$array" in doc:
        return _array(doc)
    if "$tuple" in doc:
        items = doc["$tuple"]
        if not isinstance(items, list):
            raise CodecError("a tuple must hold a list")
        return tuple(decode(v) for v in items)
    if "$float" in doc:
        if doc["$float"] not in ("nan", "inf", "-inf"):
            raise CodecError(f"not a non-finite float: {doc['$float']!r}")
        return float(doc["$float"])
    if "$enum" in doc:
        cls = ENUMS.get(str(doc["$enum"]))
        if cls is None:
            raise CodecError(f"unknown enumeration {doc['$enum']!r}")
        try:
            return cls(doc.get("value"))
        except ValueError as exc:
            raise CodecError(str(exc)) from None
    if "$type" in doc:
        kind = TYPES.get(str(doc["$type"]))
        fields = doc.get("fields")
        if kind is None or not isinstance(fields, dict):
            raise CodecError(f"unknown type {doc['$type']!r}")
        try:
            return kind(**{name: decode(v) for name, v in fields.items()})
        except TypeError as exc:
            raise CodecError(f"{doc['$type']}: {exc}") from None
    return {key: decode(v) for key, v in doc.items()}


def decode_trial(doc: Any) -> TrialResult:
    """A :class:`TrialResult` from :func:`encode`'s data; a :class:`CodecError` if it is not one."""
    result = decode(doc)
    if not isinstance(result, TrialResult):
        raise CodecError(f"not a trial result but a {type(result).__name__}")
    return result
