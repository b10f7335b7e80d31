"""MCAP recordings: read back intact by rosbags and mcap, and readable after a crash or a full disk."""

import errno
import io
import logging
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosReliability
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from tiny_disk import capped_file_init

from attendant.errors import InputFileError
from attendant.io.recording import McapRecorder, read_recording, recover_recording
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.qos import QosProfile
from attendant.types import HumanState, LaserScan, Odometry, Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid

STORE = get_typestore(Stores.ROS2_HUMBLE)


def _messages(n_frames: int) -> list[tuple[str, object, int, QosProfile]]:
    """A run's worth of (topic, rosbags message, time ns, offered QoS)."""
    fam = cv.rosbags_family()
    grid = OccupancyGrid(np.zeros((20, 30), dtype=np.int8), 0.1)
    out: list[tuple[str, object, int, QosProfile]] = [
        ("map", cv.occupancy_grid_to_ros(grid, 0.0, fam), 0, QosProfile.LATCHED)
    ]
    rng = np.random.default_rng(3)
    for k in range(n_frames):
        t = 0.025 * k
        ns = round(t * 1e9)
        for name in ("front_shin", "rear_shin"):
            scan = LaserScan(t, name, -2.35, 0.0044, 0.1, 30.0, rng.uniform(0.2, 9.0, 1081))
            out.append((f"scan/{name}", cv.laser_scan_to_ros(scan, fam, 0.025), ns, QosProfile.SENSOR_DATA))
        odom = cv.odometry_to_ros(Odometry(t, Pose2D(0.01 * k, 0.0, 0.0)), fam)
        out.append(("odom", odom, ns, QosProfile.SENSOR_DATA))
        track = Track(1, t, "map", 2.0, 1.0, 0.5, 0.0, 0.0, np.eye(5))
        out.append(("people", cv.tracks_to_ros([track], t, "map", fam), ns, QosProfile.DEFAULT))
        out.append(("target/state", cv.human_state_to_ros(HumanState.WALKING, fam), ns, QosProfile.DEFAULT))
        out.append(("goal", cv.pose_stamped_to_ros(Pose2D(1.0, 1.0, 0.0), t, "map", fam), ns, QosProfile.DEFAULT))
        out.append(("cmd_vel", cv.twist_to_ros(Twist2D(0.1 * k, 0.0, 0.0), fam), ns, QosProfile.DEFAULT))
    return out


def _cdr(msg: object) -> bytes:
    return bytes(STORE.serialize_cdr(msg, msg.__msgtype__))


def _metadata(folder: Path) -> dict:
    return yaml.safe_load((folder / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def test_recording_is_a_rosbag2_folder_read_back_intact_by_rosbags_and_mcap(tmp_path: Path) -> None:
    messages = _messages(40)
    with McapRecorder.open(tmp_path / "run.mcap") as rec:  # NAME.mcap: the folder NAME
        for topic, msg, ns, qos in messages:
            assert rec.write(topic, msg, ns, qos)
    folder = tmp_path / "run"
    assert rec.message_count == len(messages) and rec.folder == folder
    assert sorted(p.name for p in folder.iterdir()) == ["metadata.yaml", "run_0.mcap"]
    expected = [(f"/{topic}", ns, _cdr(msg)) for topic, msg, ns, _ in messages]

    meta = _metadata(folder)
    assert (meta["version"], meta["storage_identifier"], meta["relative_file_paths"]) == (5, "mcap", ["run_0.mcap"])
    assert meta["message_count"] == len(messages) and meta["duration"]["nanoseconds"] == 39 * 25_000_000
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    assert counts == {"/map": 1, **{f"/{t}": 40 for t in ("scan/front_shin", "scan/rear_shin", "odom", "people")}} | {
        f"/{t}": 40 for t in ("target/state", "goal", "cmd_vel")
    }
    assert meta["custom_data"] == {"complete": "true"}

    with Reader(folder) as reader:
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
        for c, _, d in list(reader.messages())[:8]:
            STORE.deserialize_cdr(d, c.msgtype)
    assert got == expected
    assert qos["/map"].durability is QosDurability.TRANSIENT_LOCAL and qos["/map"].depth == 1
    assert qos["/scan/front_shin"].reliability is QosReliability.BEST_EFFORT and qos["/odom"].depth == 5
    assert qos["/cmd_vel"].reliability is QosReliability.RELIABLE and qos["/cmd_vel"].depth == 10
    with AnyReader([folder]) as reader:
        assert reader.message_count == len(messages)
        assert {c.topic: c.msgtype for c in reader.connections}["/target/state"] == "std_msgs/msg/String"

    with (folder / "run_0.mcap").open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        got = [(ch.topic, m.log_time, bytes(m.data)) for _, ch, m in reader.iter_messages(log_time_order=False)]
    assert got == expected
    assert [(m.topic, m.log_time_ns, m.data) for m in read_recording(folder)] == expected


def test_a_recording_cut_anywhere_keeps_every_whole_message(tmp_path: Path) -> None:
    messages = _messages(6)
    with McapRecorder.open(tmp_path / "full") as rec:
        for topic, msg, ns, qos in messages:
            rec.write(topic, msg, ns, qos)
    data = (tmp_path / "full" / "full_0.mcap").read_bytes()
    expected = [(f"/{topic}", _cdr(msg)) for topic, msg, _, _ in messages]
    cut = tmp_path / "cut.mcap"
    counts = []
    for size in range(20, len(data), 997):
        cut.write_bytes(data[:size])
        got = [(m.topic, m.data) for m in read_recording(cut)]
        assert got == expected[: len(got)]
        counts.append(len(got))
    assert counts == sorted(counts) and counts[-1] >= len(expected) - 2
    # A file cut at an arbitrary byte has no footer: rosbags refuses it; recovery makes it whole.
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(Exception, match="magic"):
        Reader(cut).open()
    n = recover_recording(cut, tmp_path / "fixed")
    with Reader(tmp_path / "fixed") as reader:
        assert reader.message_count == n == _metadata(tmp_path / "fixed")["message_count"] > 0
        assert [c.topic for c in reader.connections if c.ext.offered_qos_profiles[0].depth == 1] == ["/map"]
    with pytest.raises(InputFileError, match="not an MCAP"):
        list(read_recording(_write(tmp_path / "junk.mcap", b"hello")))


def _write(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def test_a_full_disk_stops_the_recording_and_leaves_a_readable_bag(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    from attendant.io import recording

    tiny = capped_file_init(60_000)
    monkeypatch.setattr(recording._CompleteFile, "__init__", tiny)
    messages = _messages(20)
    written = 0
    with caplog.at_level(logging.ERROR, logger="attendant.recording"):
        rec = McapRecorder.open(tmp_path / "full")
        for topic, msg, ns, qos in messages:
            written += rec.write(topic, msg, ns, qos)
        rec.close()
    assert not rec.recording and rec.error is not None and rec.error.errno == errno.ENOSPC
    assert 0 < written < len(messages)
    assert "No space left on device" in caplog.text and caplog.text.count("stopped after") == 1
    # The bag opens as it is: the file was cut back to its last whole message, its tail rewritten.
    assert (tmp_path / "full" / "full_0.mcap").stat().st_size <= 60_000
    expected = [(f"/{topic}", ns, _cdr(msg)) for topic, msg, ns, _ in messages[:written]]
    with Reader(tmp_path / "full") as reader:
        assert [(c.topic, t, bytes(d)) for c, t, d in reader.messages()] == expected
    assert _metadata(tmp_path / "full")["custom_data"] == {"complete": "false"}


def test_a_full_stream_stops_the_recording_not_the_caller(caplog: pytest.LogCaptureFixture) -> None:
    stream = _DiskFull(60_000)
    rec = McapRecorder(stream)
    written = 0
    with caplog.at_level(logging.ERROR, logger="attendant.recording"):
        for topic, msg, ns, qos in _messages(20):
            written += rec.write(topic, msg, ns, qos)
        rec.close()
    assert not rec.recording and rec.error is not None and rec.error.errno == errno.ENOSPC
    assert 0 < written < len(_messages(20)) and caplog.text.count("stopped after") == 1


class _DiskFull(io.BytesIO):
    """A stream that fails with ENOSPC once ``capacity`` bytes have been flushed."""

    def __init__(self, capacity: int) -> None:
        super().__init__()
        self.capacity = capacity

    def flush(self) -> None:
        if len(self.getvalue()) > self.capacity:
            raise OSError(errno.ENOSPC, "No space left on device")


def test_a_killed_writer_leaves_a_bag_that_opens_as_it_is(tmp_path: Path) -> None:
    folder = tmp_path / "killed"
    script = textwrap.dedent(
        f"""
        import sys, time
        import numpy as np
        from attendant.io.recording import McapRecorder
        from attendant.io.ros2 import conversions as cv
        from attendant.io.ros2.qos import QosProfile
        from attendant.types import LaserScan
        fam = cv.rosbags_family()
        rec = McapRecorder.open({str(folder)!r})
        k = 0
        while True:
            scan = LaserScan(k * 0.025, "front_shin", -2.35, 0.0044, 0.1, 30.0, np.full(1081, 1.0 + k))
            rec.write("scan/front_shin", cv.laser_scan_to_ros(scan, fam), k * 25_000_000, QosProfile.SENSOR_DATA)
            k += 1
            if k == 50:
                print("ready", flush=True)
            time.sleep(0.001)
        """
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        time.sleep(0.05)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=10)
    got = list(read_recording(folder))
    assert len(got) >= 50
    ranges = [STORE.deserialize_cdr(m.data, m.ros_type).ranges[0] for m in got]
    assert ranges == [1.0 + k for k in range(len(got))]
    meta = _metadata(folder)  # written at open, on the new topic and every recorded second
    assert meta["topics_with_message_count"][0]["topic_metadata"]["name"] == "/scan/front_shin"
    assert meta["custom_data"] == {"complete": "false"} and meta["message_count"] <= len(got)
    with Reader(folder) as reader:  # opens without recovery; its counts are metadata.yaml's, every message is read
        assert reader.message_count == meta["message_count"] >= len(got) - 40
        assert [float(STORE.deserialize_cdr(d, c.msgtype).ranges[0]) for c, _, d in reader.messages()] == ranges
    assert recover_recording(folder, tmp_path / "fixed") == len(got)
    assert _metadata(tmp_path / "fixed")["message_count"] == len(got)


def test_run_recorder_names_topics_as_the_ros2_nodes_do(tmp_path: Path) -> None:
    from attendant.io.recording import RunRecorder
    from attendant.io.ros2.stack import StackOutput

    with McapRecorder.open(tmp_path / "inproc.mcap") as rec:
        run = RunRecorder(rec)
        run.map(OccupancyGrid(np.zeros((3, 4), dtype=np.int8), 0.5))
        for k in range(3):
            t = 0.025 * k
            scans = [LaserScan(t, n, -1.0, 0.01, 0.1, 30.0, np.ones(201)) for n in ("front_shin", "rear_shin")]
            out = StackOutput(Twist2D(0.1, 0.0, 0.0), (), HumanState.SITTING, None)
            run.frame(t, scans, Odometry(t, Pose2D(0.0, 0.0, 0.0)), out)
    with Reader(tmp_path / "inproc") as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        states = [
            STORE.deserialize_cdr(d, c.msgtype).data for c, _, d in reader.messages() if c.topic == "/target/state"
        ]
    assert counts == {
        "/map": 1,
        "/scan/front_shin": 3,
        "/scan/rear_shin": 3,
        "/odom": 3,
        "/cmd_vel": 3,
        "/people": 3,
        "/target/state": 3,
    }
    assert states == ["sitting"] * 3


def test_a_recorder_does_not_grow_in_memory_per_message(tmp_path: Path) -> None:
    import tracemalloc

    fam = cv.rosbags_family()
    msgs = [_cdr(cv.odometry_to_ros(Odometry(0.025 * k, Pose2D(0.01 * k, 0.0, 0.0)), fam)) for k in range(64)]
    with McapRecorder.open(tmp_path / "long") as rec:
        tracemalloc.start()
        try:
            for k in range(500):  # topics, schemas and buffers settle
                rec.write_cdr("odom", "nav_msgs/msg/Odometry", k * 25_000_000, msgs[k % 64], QosProfile.SENSOR_DATA)
            settled, _ = tracemalloc.get_traced_memory()
            for k in range(500, 10_500):  # 250 s of odometry at 40 Hz, metadata.yaml rewritten every second
                rec.write_cdr("odom", "nav_msgs/msg/Odometry", k * 25_000_000, msgs[k % 64], QosProfile.SENSOR_DATA)
            grown = tracemalloc.get_traced_memory()[0] - settled
        finally:
            tracemalloc.stop()
    assert rec.message_count == 10_500 and _metadata(tmp_path / "long")["message_count"] == 10_500
    assert grown < 20_000  # under 2 bytes a message: nothing kept per message (10 000 list slots alone are 80 kB)


def test_an_existing_recording_is_never_overwritten_by_accident(tmp_path: Path) -> None:
    folder = tmp_path / "run"
    with McapRecorder.open(folder) as rec:
        rec.write_cdr("chatter", "std_msgs/msg/String", 1, b"\x00\x01\x00\x00\x01\x00\x00\x00\x00\x00\x00\x00")
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    with pytest.raises(InputFileError, match="already exists and is not empty"):
        McapRecorder.open(folder)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before
    (tmp_path / "empty").mkdir()
    McapRecorder.open(tmp_path / "empty").close()  # an empty folder made beforehand is fine
    McapRecorder.open(folder, overwrite=True).close()
