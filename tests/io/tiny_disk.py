"""A recording "disk" that fills up: for the tests of how recorders and recovery meet ENOSPC."""

from __future__ import annotations

import errno
import io
from collections.abc import Callable
from pathlib import Path

from attendant.io import recording


class TinyDisk:
    """An unbuffered file that cannot grow past ``capacity`` bytes: writes past it are partial, then ENOSPC."""

    def __init__(self, raw: io.FileIO, capacity: int) -> None:
        self.raw = raw
        self.capacity = capacity

    def __getattr__(self, name: str) -> object:
        return getattr(self.raw, name)

    def write(self, data: memoryview) -> int:
        room = self.capacity - self.raw.tell()
        if room <= 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        return self.raw.write(data[:room])


def capped_file_init(capacity: int) -> Callable[[recording._CompleteFile, Path], None]:
    """A replacement ``_CompleteFile.__init__`` whose files sit on a :class:`TinyDisk` of ``capacity`` bytes."""
    real_init = recording._CompleteFile.__init__

    def init(self: recording._CompleteFile, path: Path) -> None:
        real_init(self, path)
        self._raw = TinyDisk(self._raw, capacity)

    return init
