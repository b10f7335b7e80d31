"""Writing a recording: :class:`McapRecorder`, a rosbag2 (MCAP storage) writer that a crash cannot spoil.

Messages go unchunked, one flush per message, through
:class:`~attendant.io.mcap_file.CompleteFile`, so the ``.mcap`` is a complete MCAP file
between any two writes. ``metadata.yaml`` is (re)written atomically at open, when a topic
is added, every :data:`METADATA_PERIOD_NS` of recorded time, and at close with the exact
counts. A write that fails stops the recording (logged once), never the caller. The
layout and the reasons are in :mod:`attendant.io.recording`.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, cast

import yaml

from attendant.errors import InputFileError
from attendant.io.mcap_file import CompleteFile
from attendant.io.ros2.qos import QosProfile, rosbag2_offered_qos

LOG = logging.getLogger("attendant.recording")

METADATA_VERSION = 5
"""rosbag2 metadata version written (that of ROS 2 Humble; Iron and Jazzy read it)."""
METADATA_PERIOD_NS = 1_000_000_000
"""``metadata.yaml`` is rewritten when the recorded time advanced this much (ns) since the last write."""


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
        stream: IO[bytes] | CompleteFile,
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
            stream = CompleteFile(folder / f"{folder.name}_0.mcap")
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
            if isinstance(self._stream, CompleteFile):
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
