"""The MCAP file layout of recordings: complete after every flush, read back record by record."""

from __future__ import annotations

import io
import struct
from pathlib import Path
from typing import IO, cast

from mcap.reader import make_reader

from attendant.io import (
    mcap_file,
    mcap_recorder,
    recording,
    recording_reader,
    recording_recovery,
    run_recorder,
)
from attendant.io.mcap_file import MAGIC, OP_FOOTER, RECORD_HEADER, TAIL, CompleteFile, whole_records


def _record(opcode: int, body: bytes) -> bytes:
    return RECORD_HEADER.pack(opcode, len(body)) + body


def test_a_complete_file_ends_in_the_tail_after_every_flush_and_not_after_finishing(tmp_path: Path) -> None:
    path = tmp_path / "x.mcap"
    f = CompleteFile(path)
    f.write(MAGIC)
    f.write(_record(0x01, b"header"))
    assert path.read_bytes() == b""  # nothing before a flush
    f.flush()
    assert path.read_bytes() == MAGIC + _record(0x01, b"header") + TAIL
    assert f.tell() == len(MAGIC) + len(_record(0x01, b"header"))
    f.write(_record(0x05, b"message"))
    f.flush()
    assert path.read_bytes() == MAGIC + _record(0x01, b"header") + _record(0x05, b"message") + TAIL
    f.finishing()
    f.write(b"own footer")
    f.flush()
    f.close()
    assert path.read_bytes() == MAGIC + _record(0x01, b"header") + _record(0x05, b"message") + b"own footer"


def test_the_tail_makes_a_file_readers_accept(tmp_path: Path) -> None:
    from mcap.writer import CompressionType, Writer

    path = tmp_path / "y.mcap"
    f = CompleteFile(path)
    writer = Writer(cast(IO[bytes], f), use_chunking=False, compression=CompressionType.NONE)
    writer.start(profile="ros2", library="test")
    schema = writer.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
    channel = writer.register_channel("/chat", "cdr", schema)
    writer.add_message(channel, 5, b"\x00\x01\x00\x00hi", 5)
    f.flush()
    with path.open("rb") as fh:
        messages = [m.data for _, _, m in make_reader(fh).iter_messages()]
    assert messages == [b"\x00\x01\x00\x00hi"]
    f.close()


def test_whole_records_stop_at_a_cut_record_and_at_the_footer() -> None:
    records = _record(0x01, b"a") + _record(0x05, b"bb") + _record(OP_FOOTER, b"f" * 20) + _record(0x05, b"after")
    data = MAGIC + records
    fh = io.BytesIO(data)
    fh.seek(len(MAGIC))
    got = list(whole_records(fh, len(data)))
    assert [(op, body) for _, op, body in got] == [(0x01, b"a"), (0x05, b"bb"), (OP_FOOTER, b"f" * 20)]
    assert [offset for offset, _, _ in got] == [8, 8 + 10, 8 + 10 + 11]
    cut = MAGIC + _record(0x01, b"a") + _record(0x05, b"bb")[:-1]
    fh = io.BytesIO(cut)
    fh.seek(len(MAGIC))
    assert [op for _, op, _ in whole_records(fh, len(cut))] == [0x01]
    assert struct.unpack("<BQ", TAIL[:9]) == (0x0F, 4)  # a data-end record opens the tail
    assert TAIL.endswith(MAGIC)


def test_the_recording_module_still_exports_every_part() -> None:
    for name in recording.__all__:
        assert hasattr(recording, name)
    assert recording._CompleteFile is mcap_file.CompleteFile
    assert recording._TAIL is mcap_file.TAIL
    assert recording.McapRecorder is mcap_recorder.McapRecorder
    assert recording.RecorderConfig is mcap_recorder.RecorderConfig
    assert recording.read_recording is recording_reader.read_recording
    assert recording.RecordedMessage is recording_reader.RecordedMessage
    assert recording.recover_recording is recording_recovery.recover_recording
    assert recording.OutputRefusedError is recording_recovery.OutputRefusedError
    assert recording.RunRecorder is run_recorder.RunRecorder
