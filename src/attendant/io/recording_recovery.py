"""Recovering a recording cut short: its readable part rewritten as a complete rosbag2 folder, atomically.

:func:`recover_recording` reads a recording message by message
(:func:`~attendant.io.recording_reader.read_recording`) into a new
:class:`~attendant.io.mcap_recorder.McapRecorder` folder written beside the output, syncs
it and renames it into place; it refuses (:class:`OutputRefusedError`) any output that
would destroy data.
"""

from __future__ import annotations

import logging
import os
import shutil
import tempfile
from pathlib import Path

from attendant.errors import AttendantError, InputFileError
from attendant.io.mcap_recorder import McapRecorder, bag_folder
from attendant.io.recording_reader import read_recording, recording_files

LOG = logging.getLogger("attendant.recording")


class OutputRefusedError(AttendantError):
    """An output path that writing would destroy data at: the recording itself, a folder
    inside it or holding it, or (without ``force``) an existing file or folder."""

    def __init__(self, path: object, message: str) -> None:
        self.path = str(path)
        super().__init__(f"{self.path}: {message}")


def recover_recording(path: str | Path, out_path: str | Path, force: bool = False) -> int:
    """Rewrite the readable part of a recording as a complete rosbag2 folder ``out_path``; returns the message count.

    The recording is only read, never changed. Refused (:class:`OutputRefusedError`,
    before anything is written): an output that is the recording (by any spelling:
    ``..``, a symlink, another mount of it), lies inside it or holds it, even with
    ``force``; an existing output (file, folder or symlink) without ``force``.

    Atomic: the bag is written to a hidden folder beside the output
    (``.NAME.recover-XXXXXXXX``), synced to disk, then renamed into place. A failure
    (unreadable recording, unknown message type, full disk, interrupt) removes the
    temporary folder and leaves the output path as it was. With ``force`` an existing
    output is renamed aside just before, then deleted (put back if the rename fails).
    Reading and writing go message by message: memory does not grow with the recording.

    Raises:
        InputFileError: the recording is missing or is not MCAP; the output cannot be written.
        OutputRefusedError: see above.
    """
    source = Path(path)
    recording_files(source)  # the recording exists and has .mcap files
    shown = bag_folder(out_path)
    folder = Path(os.path.abspath(shown))
    _check_output(source, shown, folder, force)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        scratch = Path(tempfile.mkdtemp(prefix=f".{folder.name}.recover-", dir=folder.parent))
    except OSError as exc:
        raise InputFileError(shown, f"cannot be written: {exc.strerror or exc}") from exc
    try:
        bag = scratch / folder.name
        count = _rewrite(source, bag)
        for p in [*bag.iterdir(), bag]:
            _fsync(p)
        _move_into_place(bag, folder, scratch / "replaced")
        _fsync(folder.parent)
    except OSError as exc:
        raise InputFileError(shown, f"cannot be written: {exc.strerror or exc}") from exc
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
        if scratch.exists():
            LOG.warning("could not remove the temporary folder %s", scratch)
    return count


def _check_output(source: Path, shown: Path, folder: Path, force: bool) -> None:
    if _lies_in(folder, source):
        if _same_file(folder, source):
            raise OutputRefusedError(shown, "is the recording being recovered; write the recovered bag to a new folder")
        raise OutputRefusedError(shown, f"lies inside the recording {source}; write the recovered bag outside it")
    if _lies_in(source, folder):
        raise OutputRefusedError(shown, f"holds the recording {source}; write the recovered bag elsewhere")
    if os.path.lexists(folder) and not force:
        raise OutputRefusedError(shown, "already exists; give --force to replace it")


def _lies_in(path: Path, folder: Path) -> bool:
    """Whether ``path`` is ``folder`` or lies inside it, however either is spelled (``..``, symlinks, mounts)."""
    resolved = Path(os.path.realpath(path))
    return any(_same_file(p, folder) for p in (resolved, *resolved.parents))


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # one does not exist
        return False


def _rewrite(source: Path, bag: Path) -> int:
    count = 0
    with McapRecorder.open(bag) as out:
        for msg in read_recording(source):
            if msg.ros_type not in out.known_types:
                raise InputFileError(source, f"unknown message type {msg.ros_type!r}", msg.topic)
            out.write_cdr(msg.topic, msg.ros_type, msg.log_time_ns, msg.data, msg.qos)
            count += 1
    if out.error is not None:
        raise out.error
    return count


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _move_into_place(new: Path, dest: Path, aside: Path) -> None:
    """Rename ``new`` to ``dest``; an existing ``dest`` is first renamed to ``aside``, and back if that fails."""
    replaced = os.path.lexists(dest)
    if replaced:
        os.rename(dest, aside)
    try:
        os.rename(new, dest)
    except OSError:
        if replaced:
            os.rename(aside, dest)
        raise
