"""Recording runs as rosbag2 bags (MCAP storage), written so that a crash loses nothing.

A recording is a rosbag2 folder, as ``ros2 bag record -s mcap -o NAME`` writes it::

    NAME/metadata.yaml    rosbag2 format (version 5, storage_identifier mcap, topics with
                          their offered QoS profiles, message counts, start and duration)
    NAME/NAME_0.mcap      ``ros2`` profile, ``ros2msg`` schemas, ``cdr`` messages

``ros2 bag info/play``, Foxglove, ``rosbags`` (``rosbags.rosbag2.Reader("NAME")``,
``AnyReader([Path("NAME")])``) and ``mcap`` open it. :meth:`McapRecorder.open` given
``NAME.mcap`` writes the folder ``NAME``.

Made to survive a kill or a full disk: messages are written unchunked and, after
every message, the file ends in a data-end record and a footer without summary, so the
``.mcap`` is a complete MCAP file at every moment between two writes (readers scan it
from the start; ``rosbags`` and ``mcap`` both do). The next message overwrites that
tail. ``metadata.yaml`` is written at open, again when a topic is added and every
second of recorded time, and finally at close with the exact counts, index and summary
of the MCAP. A killed writer leaves a folder that opens as is and yields every message
written; only the counts in ``metadata.yaml`` (what ``ros2 bag info`` and
``Reader.message_count`` report) lag by at most a second of recording
(:func:`recover_recording` rewrites the bag complete; ``ros2 bag reindex NAME`` the
metadata). A write that fails (disk full, I/O error) is logged once and stops the
recording; the caller keeps running; the file is cut back to its last whole message and
its tail rewritten, so what was written before stays readable. (``rosbags.rosbag2.Writer`` was not used: it keeps up
to 1 MiB of messages, and before the first chunk the schemas and channels, in memory,
and writes the footer and ``metadata.yaml`` only at close: killed, it left an empty file
or one ``rosbags`` could not open.)

:class:`RunRecorder` records a run without DDS (in-process, replay) under the topic
names and QoS the ROS 2 nodes use.
"""

from __future__ import annotations

import logging
import os
import shutil
import struct
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import IO, Any, cast

import yaml

from attendant.errors import AttendantError, InputFileError
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.qos import QosProfile, profile_of_offered_qos, rosbag2_offered_qos
from attendant.io.ros2.stack import StackOutput
from attendant.types import LaserScan, Odometry
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.recording")

_MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEADER = struct.Struct("<BQ")
_OP_FOOTER = 0x02
_TAIL = struct.pack("<BQI", 0x0F, 4, 0) + struct.pack("<BQQQI", _OP_FOOTER, 20, 0, 0, 0) + _MAGIC
"""Data end (no CRC) and a footer without summary: what makes the data written so far a complete MCAP file."""

METADATA_VERSION = 5
"""rosbag2 metadata version written (that of ROS 2 Humble; Iron and Jazzy read it)."""
METADATA_PERIOD_NS = 1_000_000_000
"""``metadata.yaml`` is rewritten when the recorded time advanced this much (ns) since the last write."""


class OutputRefusedError(AttendantError):
    """An output path that writing would destroy data at: the recording itself, a folder
    inside it or holding it, or (without ``force``) an existing file or folder."""

    def __init__(self, path: object, message: str) -> None:
        self.path = str(path)
        super().__init__(f"{self.path}: {message}")


@dataclass(frozen=True)
class RecorderConfig:
    """How a recording is written.

    Attributes:
        typestore: ``rosbags`` typestore giving the message definitions (``ros2_humble``,
            ``ros2_jazzy``).
        fsync: also ``os.fsync`` after each flush (survives power loss; slower).
    """

    typestore: str = "ros2_humble"
    fsync: bool = False

    def __post_init__(self) -> None:
        if self.typestore not in ("ros2_humble", "ros2_jazzy", "ros2_iron", "ros2_foxy", "ros2_galactic"):
            raise ValueError(f"typestore must name a ROS 2 typestore, got {self.typestore!r}")


@dataclass(frozen=True)
class RecordedMessage:
    """One message read back: topic, ROS type, log time (ns), CDR bytes, and the writer's QoS profile."""

    topic: str
    ros_type: str
    log_time_ns: int
    data: bytes
    qos: QosProfile = QosProfile.DEFAULT


class _CompleteFile:
    """A file that holds a complete MCAP after every :meth:`flush`: what was written, then :data:`_TAIL`.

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
        data = bytes(self._pending) + (_TAIL if self._tail else b"")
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
            self._write_at(self._end, _TAIL)
        except OSError as exc:
            LOG.error("could not rewrite the end of the recording after a failed write: %s", exc)

    def close(self) -> None:
        self._raw.close()


def bag_folder(path: str | Path) -> Path:
    """The rosbag2 folder a recording named ``path`` is written to (``NAME.mcap`` -> ``NAME``)."""
    p = Path(path)
    return p.with_suffix("") if p.suffix == ".mcap" else p


class McapRecorder:
    """Writes ROS 2 messages to an MCAP stream, message by message; with :meth:`open`, a rosbag2 folder.

    Topics are declared on their first message, with the QoS profile they are offered
    with. Log times must not go backwards (readers of unindexed files need them in
    order): an earlier time is raised to the last one written, and the original kept as
    publish time.
    """

    def __init__(
        self,
        stream: IO[bytes] | _CompleteFile,
        config: RecorderConfig | None = None,
        name: str = "<stream>",
        folder: Path | None = None,
    ) -> None:
        from mcap.writer import CompressionType, Writer
        from rosbags.typesys import Stores, get_typestore

        self.config = config or RecorderConfig()
        self.name = name
        self.folder = folder
        """The rosbag2 folder (None: a bare MCAP stream)."""
        self._stream = stream
        self._store = get_typestore(Stores(self.config.typestore))
        self._writer = Writer(cast(IO[bytes], stream), use_chunking=False, compression=CompressionType.NONE)
        self._channels: dict[str, tuple[int, str, QosProfile]] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._first_ns: int | None = None
        self._last_ns = 0
        self._metadata_ns = 0
        self._error: OSError | None = None
        self._closed = False
        self.message_count = 0
        if self._guard(lambda: self._writer.start(profile="ros2", library="attendant")):
            self._write_metadata()

    @classmethod
    def open(cls, path: str | Path, config: RecorderConfig | None = None, overwrite: bool = False) -> McapRecorder:
        """Create the rosbag2 folder ``path`` (``NAME.mcap``: the folder ``NAME``).

        An existing folder that is not empty is refused (a recording is never overwritten by
        accident) unless ``overwrite``, for folders the caller owns (a report it regenerates).
        """
        folder = bag_folder(path)
        if folder.exists() and not folder.is_dir():
            raise InputFileError(folder, "exists and is not a directory; a recording is a rosbag2 folder")
        if not overwrite and folder.is_dir() and any(folder.iterdir()):
            raise InputFileError(folder, "already exists and is not empty; record into a new folder")
        try:
            folder.mkdir(parents=True, exist_ok=True)
            stream = _CompleteFile(folder / f"{folder.name}_0.mcap")
        except OSError as exc:
            raise InputFileError(folder, f"cannot be written: {exc.strerror or exc}") from exc
        return cls(stream, config, name=str(folder), folder=folder)

    @property
    def known_types(self) -> frozenset[str]:
        """The ROS types this recorder can describe (those of its typestore)."""
        return frozenset(self._store.types)

    @property
    def recording(self) -> bool:
        """Whether messages are still being written (not closed, no write error)."""
        return self._error is None and not self._closed

    @property
    def error(self) -> OSError | None:
        """The write error that stopped the recording, if any."""
        return self._error

    def _stop(self, exc: OSError) -> None:
        self._error = exc
        LOG.error(
            "recording %s stopped after %d messages: %s (what was written stays readable)",
            self.name,
            self.message_count,
            exc,
        )

    def _guard(self, action: Any) -> bool:
        if not self.recording:
            return False
        try:
            action()
            self._stream.flush()
            if self.config.fsync:
                os.fsync(self._stream.fileno())
        except OSError as exc:
            self._stop(exc)
            return False
        return True

    def _metadata(self, final: bool) -> dict[str, Any]:
        assert self.folder is not None
        start = self._first_ns if self._first_ns is not None else 0
        duration = self._last_ns - start if self._first_ns is not None else 0
        file_name = f"{self.folder.name}_0.mcap"
        return {
            "rosbag2_bagfile_information": {
                "version": METADATA_VERSION,
                "storage_identifier": "mcap",
                "relative_file_paths": [file_name],
                "duration": {"nanoseconds": duration},
                "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": self.message_count,
                "topics_with_message_count": [
                    {
                        "topic_metadata": {
                            "name": f"/{topic.lstrip('/')}",
                            "type": ros_type,
                            "serialization_format": "cdr",
                            "offered_qos_profiles": rosbag2_offered_qos(qos),
                        },
                        "message_count": self._counts.get(topic, 0),
                    }
                    for topic, (_, ros_type, qos) in self._channels.items()
                ],
                "compression_format": "",
                "compression_mode": "",
                "files": [
                    {
                        "path": file_name,
                        "starting_time": {"nanoseconds_since_epoch": start},
                        "duration": {"nanoseconds": duration},
                        "message_count": self.message_count,
                    }
                ],
                "custom_data": {"complete": "true" if final else "false"},
            }
        }

    def _write_metadata(self, final: bool = False) -> None:
        """(Re)write ``metadata.yaml`` atomically; a failure stops the recording like any write error."""
        if self.folder is None or self._error is not None:
            return
        path = self.folder / "metadata.yaml"
        tmp = path.with_suffix(".yaml.tmp")
        try:
            tmp.write_text(yaml.safe_dump(self._metadata(final), sort_keys=False), encoding="utf-8")
            os.replace(tmp, path)
        except OSError as exc:
            self._stop(exc)
            return
        self._metadata_ns = self._last_ns

    def _channel(self, topic: str, ros_type: str, qos: QosProfile) -> int | None:
        known = self._channels.get(topic)
        if known is not None:
            if known[1] != ros_type:
                raise ValueError(f"topic {topic!r} is recorded as {known[1]}, not {ros_type}")
            return known[0]
        if ros_type not in self._schemas:
            msgdef, _ = self._store.generate_msgdef(ros_type, ros_version=2)
            ids: list[int] = []
            if not self._guard(lambda: ids.append(self._writer.register_schema(ros_type, "ros2msg", msgdef.encode()))):
                return None
            self._schemas[ros_type] = ids[0]
        metadata = {"offered_qos_profiles": rosbag2_offered_qos(qos)}
        ids = []
        if not self._guard(
            lambda: ids.append(
                self._writer.register_channel(f"/{topic.lstrip('/')}", "cdr", self._schemas[ros_type], metadata)
            )
        ):
            return None
        self._channels[topic] = (ids[0], ros_type, qos)
        self._write_metadata()
        return ids[0]

    def write_cdr(
        self, topic: str, ros_type: str, timestamp_ns: int, data: bytes, qos: QosProfile = QosProfile.DEFAULT
    ) -> bool:
        """Record CDR bytes ``data`` (with encapsulation header) of ``ros_type`` on ``topic``.

        ``qos`` is the profile the topic is offered with (taken from its first message).
        Returns False (and writes nothing) once the recording has stopped.
        """
        if not self.recording:
            return False
        channel = self._channel(topic, ros_type, qos)
        if channel is None:
            return False
        log_ns = max(int(timestamp_ns), self._last_ns)
        if not self._guard(lambda: self._writer.add_message(channel, log_ns, bytes(data), int(timestamp_ns))):
            return False
        self._last_ns = log_ns
        if self._first_ns is None:
            self._first_ns = log_ns
        self._counts[topic] = self._counts.get(topic, 0) + 1
        self.message_count += 1
        if log_ns - self._metadata_ns >= METADATA_PERIOD_NS:
            self._write_metadata()
        return True

    def write(self, topic: str, msg: Any, timestamp_ns: int, qos: QosProfile = QosProfile.DEFAULT) -> bool:
        """Record a ``rosbags`` message object (its type is ``msg.__msgtype__``)."""
        ros_type = str(msg.__msgtype__)
        return self.write_cdr(topic, ros_type, timestamp_ns, bytes(self._store.serialize_cdr(msg, ros_type)), qos)

    def close(self) -> None:
        """Write the MCAP summary and footer and the final ``metadata.yaml``; close (also after a write error)."""
        if self._closed:
            return
        if self._error is None:
            if isinstance(self._stream, _CompleteFile):
                self._stream.finishing()
            if self._guard(self._writer.finish):
                self._write_metadata(final=True)
        self._closed = True
        try:
            self._stream.close()
        except OSError as exc:
            LOG.error("recording %s: closing failed: %s", self.name, exc)

    def __enter__(self) -> McapRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def recording_files(path: str | Path) -> list[Path]:
    """The ``.mcap`` files of a recording: the file itself, or those of a rosbag2 folder in order.

    Raises:
        InputFileError: missing, or a folder without ``.mcap`` files.
    """
    p = Path(path)
    if p.is_dir():
        names: list[str] = []
        meta = p / "metadata.yaml"
        if meta.exists():
            try:
                info = yaml.safe_load(meta.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
                names = [Path(str(x)).name for x in info["relative_file_paths"]]
            except (OSError, yaml.YAMLError, KeyError, TypeError):
                names = []
        files = [p / n for n in names if (p / n).exists()] or sorted(p.glob("*.mcap"))
        if not files:
            raise InputFileError(p, "is a folder without .mcap files")
        return files
    if not p.exists():
        raise InputFileError(p, "does not exist")
    return [p]


def _whole_records(f: IO[bytes], size: int) -> Iterator[tuple[int, int, bytes]]:
    """(offset, opcode, body) of each whole record after the magic of ``f`` (``size`` bytes), up to the footer.

    Stops before a record cut short. One record in memory at a time, whatever the file's size.
    """
    pos = len(_MAGIC)
    while pos + _RECORD_HEADER.size <= size:
        header = f.read(_RECORD_HEADER.size)
        if len(header) < _RECORD_HEADER.size:  # the file shrank while being read
            return
        opcode, length = _RECORD_HEADER.unpack(header)
        if length > size - pos - _RECORD_HEADER.size:
            return
        body = f.read(length)
        if len(body) < length:
            return
        yield pos, opcode, body
        pos += _RECORD_HEADER.size + length
        if opcode == _OP_FOOTER:
            return


def _read_mcap(p: Path) -> Iterator[RecordedMessage]:
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError
    from mcap.opcode import Opcode
    from mcap.records import Channel, Chunk, McapRecord, Message, Schema
    from mcap.stream_reader import breakup_chunk

    try:
        f = p.open("rb")
    except OSError as exc:
        raise InputFileError(p, f"cannot be read: {exc.strerror or exc}") from exc
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str, QosProfile]] = {}
    with f:
        try:
            size = os.fstat(f.fileno()).st_size
            if size == 0:
                raise InputFileError(p, "is empty")
            if f.read(len(_MAGIC)) != _MAGIC:
                raise InputFileError(p, "is not an MCAP file (bad magic)")
            for offset, opcode, body in _whole_records(f, size):
                stream = ReadDataStream(BytesIO(body))
                records: list[McapRecord]
                try:
                    if opcode == Opcode.SCHEMA:
                        records = [Schema.read(stream)]
                    elif opcode == Opcode.CHANNEL:
                        records = [Channel.read(stream)]
                    elif opcode == Opcode.MESSAGE:
                        records = [Message.read(stream, len(body))]
                    elif opcode == Opcode.CHUNK:
                        records = breakup_chunk(Chunk.read(stream))
                    else:
                        continue
                except (McapError, struct.error, ValueError) as exc:
                    LOG.warning("%s: record at byte %d is malformed (%s); read up to it", p, offset, exc)
                    return
                for record in records:
                    if isinstance(record, Schema):
                        schemas[record.id] = record.name
                    elif isinstance(record, Channel):
                        qos = profile_of_offered_qos(record.metadata.get("offered_qos_profiles", ""))
                        channels[record.id] = (record.topic, schemas.get(record.schema_id, ""), qos)
                    elif isinstance(record, Message) and record.channel_id in channels:
                        topic, ros_type, qos = channels[record.channel_id]
                        yield RecordedMessage(topic, ros_type, record.log_time, bytes(record.data), qos)
        except OSError as exc:
            raise InputFileError(p, f"cannot be read: {exc.strerror or exc}") from exc


def read_recording(path: str | Path) -> Iterator[RecordedMessage]:
    """Every complete message of a recording (rosbag2 folder or ``.mcap``) in file order, also of one cut short.

    A file whose writer was killed or ran out of disk may end in the middle of a
    record; reading stops at the last whole record.

    Raises:
        InputFileError: the recording is missing or is not MCAP.
    """
    for p in recording_files(path):
        yield from _read_mcap(p)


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


class RunRecorder:
    """Records a run's frames (scans, odometry, the stack's outputs) under the ROS 2 nodes' topic names.

    For runs without DDS (in-process, replay): messages are built with the ``rosbags``
    typestore of ``recorder``. Topics: ``scan/<frame_id>``, ``odom``, ``map``, ``cmd_vel``,
    ``people``, ``target/state``, ``goal``, as :mod:`attendant.io.ros2` publishes them.
    """

    def __init__(self, recorder: McapRecorder) -> None:
        self.recorder = recorder
        self._family = cv.rosbags_family(recorder.config.typestore)

    def map(self, grid: OccupancyGrid, stamp_s: float = 0.0) -> None:
        """Record the map (latched)."""
        msg = cv.occupancy_grid_to_ros(grid, stamp_s, self._family)
        self.recorder.write("map", msg, _ns(stamp_s), QosProfile.LATCHED)

    def scan(self, scan: LaserScan, topic: str | None = None) -> None:
        """Record one scan on ``topic`` (default ``scan/<frame_id>``) at its stamp."""
        name = topic if topic is not None else f"scan/{scan.frame_id}"
        self.recorder.write(name, cv.laser_scan_to_ros(scan, self._family), _ns(scan.stamp_s), QosProfile.SENSOR_DATA)

    def odometry(self, odom: Odometry, topic: str = "odom") -> None:
        """Record odometry at its stamp."""
        self.recorder.write(topic, cv.odometry_to_ros(odom, self._family), _ns(odom.stamp_s), QosProfile.SENSOR_DATA)

    def outputs(self, stamp_s: float, output: StackOutput) -> None:
        """Record what the stack decided at ``stamp_s``: command, people, state, goal."""
        f, ns = self._family, _ns(stamp_s)
        self.recorder.write("cmd_vel", cv.twist_to_ros(output.cmd, f), ns)
        self.recorder.write("people", cv.tracks_to_ros(output.tracks, stamp_s, output.frame_id, f), ns)
        if output.target_state is not None:
            self.recorder.write("target/state", cv.human_state_to_ros(output.target_state, f), ns)
        if output.goal is not None:
            self.recorder.write("goal", cv.pose_stamped_to_ros(output.goal, stamp_s, output.frame_id, f), ns)

    def frame(self, stamp_s: float, scans: Sequence[LaserScan], odometry: Odometry, output: StackOutput) -> None:
        """Record one whole frame: its scans, odometry and the stack's outputs."""
        for scan in scans:
            self.scan(scan)
        self.odometry(odometry)
        self.outputs(stamp_s, output)


def _ns(stamp_s: float) -> int:
    return round(stamp_s * 1e9)
