"""Reading a recording back: every whole message of a rosbag2 folder or ``.mcap``, also of one cut short.

:func:`read_recording` yields :class:`RecordedMessage` in file order, reading record by
record (:func:`~attendant.io.mcap_file.whole_records`) without the file's index or
summary, so that a recording whose writer was killed or ran out of disk yields every
message before the cut.
"""

from __future__ import annotations

import logging
import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path

import yaml

from attendant.errors import InputFileError
from attendant.io.mcap_file import MAGIC, whole_records
from attendant.io.ros2.qos import QosProfile, profile_of_offered_qos

LOG = logging.getLogger("attendant.recording")


@dataclass(frozen=True)
class RecordedMessage:
    """One message read back: topic, ROS type, log time (ns), CDR bytes, and the writer's QoS profile."""

    topic: str
    ros_type: str
    log_time_ns: int
    data: bytes
    qos: QosProfile = QosProfile.DEFAULT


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
            if f.read(len(MAGIC)) != MAGIC:
                raise InputFileError(p, "is not an MCAP file (bad magic)")
            for offset, opcode, body in whole_records(f, size):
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
