"""The MCAP file layout a recording relies on: a file complete after every write, read record by record.

A recording's ``.mcap`` is written unchunked through :class:`CompleteFile`, which ends the
file, after every flush, in :data:`TAIL` (a data-end record and a footer without summary),
so that it is a complete MCAP file at every moment between two writes; the next write
overwrites that tail. :func:`whole_records` reads such a file back record by record and
stops at the last whole one, so that a file cut short (killed writer, full disk) still
yields everything before the cut.

MCAP records are an opcode byte, a little-endian ``uint64`` body length and the body
(:data:`RECORD_HEADER`), after the 8-byte :data:`MAGIC`.
"""

from __future__ import annotations

import logging
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import IO

LOG = logging.getLogger("attendant.recording")

MAGIC = b"\x89MCAP0\r\n"
"""The 8 bytes an MCAP file starts and ends with."""
RECORD_HEADER = struct.Struct("<BQ")
"""A record's opcode (``uint8``) and body length in bytes (``uint64``)."""
OP_FOOTER = 0x02
"""The footer record's opcode: the last record of a file."""
TAIL = struct.pack("<BQI", 0x0F, 4, 0) + struct.pack("<BQQQI", OP_FOOTER, 20, 0, 0, 0) + MAGIC
"""Data end (no CRC) and a footer without summary: what makes the data written so far a complete MCAP file."""


class CompleteFile:
    """A file that holds a complete MCAP after every :meth:`flush`: what was written, then :data:`TAIL`.

    The MCAP writer writes records to :meth:`write`; :meth:`flush` writes them over the
    previous tail, followed by a fresh tail, in one unbuffered write. A write that fails
    cuts the file back to the last flushed record and puts the tail back.
    """

    def __init__(self, path: Path) -> None:
        self._raw = path.open("w+b", buffering=0)
        self._end = 0
        self._pending = bytearray()
        self._tail = True

    def write(self, data: bytes | bytearray | memoryview) -> int:
        self._pending += data
        return len(data)

    def tell(self) -> int:
        return self._end + len(self._pending)

    def fileno(self) -> int:
        return self._raw.fileno()

    def finishing(self) -> None:
        """The writer is about to write its own data end, summary and footer: no tail from now on."""
        self._tail = False

    def _write_at(self, offset: int, data: bytes) -> None:
        self._raw.seek(offset)
        view = memoryview(data)
        while view:
            n = self._raw.write(view)
            if n is None or n <= 0:
                raise OSError(f"short write at byte {offset}")
            view = view[n:]

    def flush(self) -> None:
        if not self._pending:
            return
        data = bytes(self._pending) + (TAIL if self._tail else b"")
        try:
            self._write_at(self._end, data)
        except OSError:
            self._restore()
            raise
        self._end += len(self._pending)
        self._pending.clear()
        if not self._tail:
            self._raw.truncate(self._end)

    def _restore(self) -> None:
        self._pending.clear()
        try:
            self._raw.truncate(self._end)
            self._write_at(self._end, TAIL)
        except OSError as exc:
            LOG.error("could not rewrite the end of the recording after a failed write: %s", exc)

    def close(self) -> None:
        self._raw.close()


def whole_records(f: IO[bytes], size: int) -> Iterator[tuple[int, int, bytes]]:
    """(offset, opcode, body) of each whole record after the magic of ``f`` (``size`` bytes), up to the footer.

    Stops before a record cut short. One record in memory at a time, whatever the file's size.
    """
    pos = len(MAGIC)
    while pos + RECORD_HEADER.size <= size:
        header = f.read(RECORD_HEADER.size)
        if len(header) < RECORD_HEADER.size:  # the file shrank while being read
            return
        opcode, length = RECORD_HEADER.unpack(header)
        if length > size - pos - RECORD_HEADER.size:
            return
        body = f.read(length)
        if len(body) < length:
            return
        yield pos, opcode, body
        pos += RECORD_HEADER.size + length
        if opcode == OP_FOOTER:
            return
