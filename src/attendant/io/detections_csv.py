"""The detections CSV that ``attendant detect`` writes: one row ``stamp_ns,x_m,y_m,score`` per detection.

``stamp_ns`` is the scan's exact header stamp (integer ns), ``x_m, y_m`` the detection in
the scan's frame (m) and ``score`` its leg probability, in [0, 1].
"""

from __future__ import annotations

import math
from pathlib import Path

from attendant.errors import InputFileError
from attendant.types import Detection

CSV_HEADER = "stamp_ns,x_m,y_m,score"
"""The first line of the file."""


def detection_row(stamp_ns: int, detection: Detection) -> str:
    """One line of the file (with its line break) for ``detection`` in the scan stamped ``stamp_ns`` (ns)."""
    return f"{stamp_ns},{detection.x_m:.4f},{detection.y_m:.4f},{detection.score:.4f}\n"


def read_detections_csv(path: Path) -> dict[int, list[tuple[float, float]]]:
    """The detections ``(x_m, y_m)`` of a detections CSV by scan stamp (ns); a malformed file names the line and field.

    Blank lines are skipped; every value must be finite and the score in [0, 1]
    (:class:`~attendant.errors.InputFileError` otherwise).
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(path, f"cannot read: {exc}") from None
    if not lines or lines[0].strip() != CSV_HEADER:
        raise InputFileError(path, f"the first line must be the header {CSV_HEADER!r}")
    out: dict[int, list[tuple[float, float]]] = {}
    names = CSV_HEADER.split(",")
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(names):
            raise InputFileError(path, f"line {number}: {len(cells)} fields, expected {len(names)}")
        try:
            stamp = int(cells[0])
        except ValueError:
            raise InputFileError(path, f"line {number}: not an integer: {cells[0]!r}", "stamp_ns") from None
        values = []
        for name, cell in zip(names[1:], cells[1:], strict=True):
            try:
                value = float(cell)
            except ValueError:
                raise InputFileError(path, f"line {number}: not a number: {cell!r}", name) from None
            if not math.isfinite(value):
                raise InputFileError(path, f"line {number}: not finite: {cell!r}", name)
            values.append(value)
        if not 0.0 <= values[2] <= 1.0:
            raise InputFileError(path, f"line {number}: not in [0, 1]: {cells[3]!r}", "score")
        out.setdefault(stamp, []).append((values[0], values[1]))
    return out
