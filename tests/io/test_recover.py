"""`attendant ros2 recover`: never changes the recording, refuses an existing output without --force, atomic."""

import hashlib
import io
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.writer import CompressionType, Writer
from rosbags.rosbag2 import Reader
from tiny_disk import capped_file_init

from attendant.cli import main
from attendant.errors import AttendantError, InputFileError
from attendant.io import recording
from attendant.io.recording import McapRecorder, OutputRefusedError, read_recording, recover_recording
from attendant.io.ros2 import conversions as cv
from attendant.io.ros2.qos import QosProfile
from attendant.types import LaserScan


def _record(folder: Path, n: int, beams: int = 1081) -> Path:
    fam = cv.rosbags_family()
    with McapRecorder.open(folder) as rec:
        for k in range(n):
            scan = LaserScan(k * 0.025, "front_shin", -2.35, 0.0044, 0.1, 30.0, np.full(beams, 1.0 + k))
            rec.write("scan/front_shin", cv.laser_scan_to_ros(scan, fam), k * 25_000_000, QosProfile.SENSOR_DATA)
    return folder


def _tree(root: Path) -> dict[str, str]:
    """Every entry under ``root`` (names relative to it): a file's SHA-256, 'dir' or the target of a symlink."""
    out: dict[str, str] = {}
    for p in sorted(root.rglob("*")):
        name = str(p.relative_to(root))
        if p.is_symlink():
            out[name] = f"-> {os.readlink(p)}"
        elif p.is_dir():
            out[name] = "dir"
        else:
            out[name] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def _metadata(folder: Path) -> dict:
    return yaml.safe_load((folder / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def _recover(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    status = main(["ros2", "recover", *args])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def rec_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """``tmp_path`` as the working directory, holding the recording ``REC`` (20 scans), ``LINK -> REC`` and ``other/``."""
    monkeypatch.chdir(tmp_path)
    _record(tmp_path / "REC", 20)
    (tmp_path / "LINK").symlink_to("REC")
    (tmp_path / "other").mkdir()
    return tmp_path


SAME = "is the recording being recovered; write the recovered bag to a new folder"


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["REC", "REC"], f"REC: {SAME}"),
        (["REC", "./REC/"], f"REC: {SAME}"),
        (["REC", "other/../REC"], f"other/../REC: {SAME}"),
        (["REC", "REC.mcap"], f"REC: {SAME}"),  # NAME.mcap is the folder NAME
        (["REC", "LINK"], f"LINK: {SAME}"),
        (["LINK", "REC"], f"REC: {SAME}"),
        (["REC", "REC", "--force"], f"REC: {SAME}"),
        (["REC", "REC/fixed"], "REC/fixed: lies inside the recording REC; write the recovered bag outside it"),
        (["REC", "LINK/a/b", "--force"], "LINK/a/b: lies inside the recording REC; write the recovered bag outside it"),
        (["REC/REC_0.mcap", "REC"], "REC: holds the recording REC/REC_0.mcap; write the recovered bag elsewhere"),
        (["REC", ".", "--force"], ".: holds the recording REC; write the recovered bag elsewhere"),
        (["REC", "other"], "other: already exists; give --force to replace it"),
        (["NOPE", "fixed"], "NOPE: does not exist"),
    ],
)
def test_recover_refuses_to_touch_the_recording_or_an_existing_output(
    rec_dir: Path, capsys: pytest.CaptureFixture[str], args: list[str], line: str
) -> None:
    before = _tree(rec_dir)
    status, out, err = _recover(capsys, *args)
    assert (status, out, err) == (2, "", f"attendant: error: {line}\n")
    assert _tree(rec_dir) == before  # nothing written, nothing removed, no temporary folder left


def test_refusals_are_user_errors_raised_before_anything_is_written(rec_dir: Path) -> None:
    with pytest.raises(OutputRefusedError) as info:
        recover_recording(rec_dir / "REC", rec_dir / "REC")
    assert isinstance(info.value, AttendantError) and info.value.path == str(rec_dir / "REC")


def test_recover_writes_a_complete_bag_at_a_new_path(rec_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = _tree(rec_dir / "REC")
    assert _recover(capsys, "REC", "runs/fixed") == (0, "runs/fixed: 20 messages recovered from REC\n", "")
    assert _tree(rec_dir / "REC") == before
    assert sorted(p.name for p in (rec_dir / "runs").iterdir()) == ["fixed"]  # the temporary folder is gone
    assert sorted(p.name for p in (rec_dir / "runs" / "fixed").iterdir()) == ["fixed_0.mcap", "metadata.yaml"]
    meta = _metadata(rec_dir / "runs" / "fixed")
    assert meta["relative_file_paths"] == ["fixed_0.mcap"] and meta["custom_data"] == {"complete": "true"}
    with Reader(rec_dir / "runs" / "fixed") as reader:
        assert reader.message_count == 20
        got = [bytes(d) for _, _, d in reader.messages()]
    assert got == [m.data for m in read_recording(rec_dir / "REC")]


def test_force_replaces_an_existing_output_and_only_it(rec_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (rec_dir / "other" / "old.txt").write_text("old")
    (rec_dir / "afile").write_text("a file")
    (rec_dir / "target").mkdir()
    (rec_dir / "target" / "keep.txt").write_text("keep")
    (rec_dir / "alias").symlink_to("target")
    before = _tree(rec_dir / "REC")
    for name in ("other", "afile", "alias"):
        assert _recover(capsys, "REC", name, "--force") == (0, f"{name}: 20 messages recovered from REC\n", "")
        assert not (rec_dir / name).is_symlink()
        assert {p.name for p in (rec_dir / name).iterdir()} == {"metadata.yaml", f"{name}_0.mcap"}
        assert _metadata(rec_dir / name)["message_count"] == 20
    assert (rec_dir / "target" / "keep.txt").read_text() == "keep"  # a symlink is replaced, not its target
    assert _tree(rec_dir / "REC") == before
    assert not [p for p in rec_dir.iterdir() if ".recover-" in p.name]


def _unknown_type_bag(path: Path) -> Path:
    """An MCAP with a message of a type no ROS 2 typestore has (after one scan it can copy)."""
    scan = next(read_recording(_record(path.parent / "one", 1)))
    with path.open("wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="test")
        known = w.register_schema("sensor_msgs/msg/LaserScan", "ros2msg", b"")
        unknown = w.register_schema("acme_msgs/msg/Gizmo", "ros2msg", b"int32 x")
        w.add_message(w.register_channel("/scan/front_shin", "cdr", known), 0, scan.data, 0)
        w.add_message(w.register_channel("/gizmo", "cdr", unknown), 1, b"\x00\x01\x00\x00\x07\x00\x00\x00", 1)
        w.finish()
    return path


def test_a_failed_recovery_leaves_the_output_path_as_it_was(rec_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = _unknown_type_bag(rec_dir / "bad.mcap")
    status, _, err = _recover(capsys, "bad.mcap", "fresh")
    assert (
        status == 2
        and err == "attendant: error: bad.mcap: field '/gizmo': unknown message type 'acme_msgs/msg/Gizmo'\n"
    )
    assert not os.path.lexists(rec_dir / "fresh")
    (rec_dir / "other" / "old.txt").write_text("old")
    before = _tree(rec_dir)
    assert _recover(capsys, str(bad), "other", "--force")[0] == 2
    assert _tree(rec_dir) == before  # the old output is still there, untouched; no temporary folder


def test_recover_reads_chunked_compressed_mcap_of_other_writers(tmp_path: Path) -> None:
    scans = [m.data for m in read_recording(_record(tmp_path / "ours", 30))]
    chunked = tmp_path / "chunked.mcap"
    with chunked.open("wb") as f:  # as ros2 bag record writes: zstd chunks of about 4 kB, then the summary
        w = Writer(f, chunk_size=4096, compression=CompressionType.ZSTD)
        w.start(profile="ros2", library="test")
        schema = w.register_schema("sensor_msgs/msg/LaserScan", "ros2msg", b"")
        channel = w.register_channel("/scan/front_shin", "cdr", schema)
        for k, data in enumerate(scans):
            w.add_message(channel, k * 25_000_000, data, k * 25_000_000)
        w.finish()
    assert recover_recording(chunked, tmp_path / "fixed") == 30
    with Reader(tmp_path / "fixed") as reader:
        assert [bytes(d) for _, _, d in reader.messages()] == scans


def test_a_malformed_record_ends_the_readable_part_with_a_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    stream = io.BytesIO()
    rec = McapRecorder(stream)
    for k in range(2):
        rec.write_cdr("cmd_vel", "geometry_msgs/msg/Twist", k, b"\x00\x01\x00\x00" + bytes(48))
    good = stream.getvalue()
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(good + b"\x05" + (5).to_bytes(8, "little") + b"short" + recording._TAIL)
    with caplog.at_level(logging.WARNING, logger="attendant.recording"):
        assert [m.log_time_ns for m in read_recording(bad)] == [0, 1]
    assert f"record at byte {len(good)} is malformed" in caplog.text


def test_a_full_disk_or_an_interrupt_leaves_no_output(rec_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tiny = capped_file_init(30_000)
    before = _tree(rec_dir)
    with monkeypatch.context() as m:
        m.setattr(recording._CompleteFile, "__init__", tiny)
        with pytest.raises(InputFileError, match=r"^fixed: cannot be written: No space left on device$"):
            recover_recording("REC", "fixed")
    assert _tree(rec_dir) == before

    real_write = McapRecorder.write_cdr
    calls: list[int] = []

    def interrupted(self: McapRecorder, *args: object, **kwargs: object) -> bool:
        calls.append(1)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return real_write(self, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(McapRecorder, "write_cdr", interrupted)
    with pytest.raises(KeyboardInterrupt):
        recover_recording("REC", "other", force=True)
    assert _tree(rec_dir) == before


def test_recover_streams_a_recording_in_bounded_memory(tmp_path: Path) -> None:
    _record(tmp_path / "big", 2_000)  # 8.8 MB of scans
    size = (tmp_path / "big" / "big_0.mcap").stat().st_size
    tracemalloc.start()
    try:
        assert recover_recording(tmp_path / "big", tmp_path / "fixed") == 2_000
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert size > 8_000_000 and peak < 2_000_000  # a few messages at a time, not the file


def test_a_run_recorder_killed_by_sigkill_is_completed_by_ros2_recover(tmp_path: Path) -> None:
    folder = tmp_path / "killed"
    script = textwrap.dedent(
        f"""
        import numpy as np
        from attendant.io.recording import McapRecorder, RunRecorder
        from attendant.io.ros2.stack import StackOutput
        from attendant.types import HumanState, LaserScan, Odometry, Pose2D, Twist2D
        run = RunRecorder(McapRecorder.open({str(folder)!r}))
        k = 0
        while True:
            t = 0.025 * k
            scans = [LaserScan(t, n, -2.35, 0.0044, 0.1, 30.0, np.full(1081, 1.0 + k)) for n in ("front", "rear")]
            out = StackOutput(Twist2D(0.1, 0.0, 0.0), (), HumanState.WALKING, Pose2D(1.0, 2.0, 0.0))
            run.frame(t, scans, Odometry(t, Pose2D(0.01 * k, 0.0, 0.0)), out)
            k += 1
            if k == 60:
                print("ready", flush=True)
        """
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        time.sleep(0.2)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=10)
    assert child.returncode == -signal.SIGKILL
    assert _metadata(folder)["custom_data"] == {"complete": "false"}
    readable = [(m.topic, m.log_time_ns, m.data) for m in read_recording(folder)]
    assert len(readable) >= 60 * 7
    cmd = [sys.executable, "-m", "attendant.cli", "ros2", "recover", str(folder), str(tmp_path / "fixed")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == f"{tmp_path / 'fixed'}: {len(readable)} messages recovered from {folder}\n"
    meta = _metadata(tmp_path / "fixed")
    assert meta["custom_data"] == {"complete": "true"} and meta["message_count"] == len(readable)
    with Reader(tmp_path / "fixed") as reader:
        assert [(c.topic, t, bytes(d)) for c, t, d in reader.messages()] == readable
        assert {c.topic for c in reader.connections} == {
            "/scan/front",
            "/scan/rear",
            "/odom",
            "/cmd_vel",
            "/people",
            "/target/state",
            "/goal",
        }
