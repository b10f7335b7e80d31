"""The command line turns bad input files and refused writes into one line on stderr and exit status 2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore

from attendant.cli import main
from attendant.world.scenario import SHIPPED_DIR

UNWRITABLE = Path("/dev/null/out")
"""A path no one can create, root included: its parent is a file."""


def _error_line(capsys: pytest.CaptureFixture[str]) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert lines and "Traceback" not in captured.err
    assert lines[-1].startswith("attendant: error: ")
    return lines[-1]


def _scan_bag(path: Path) -> Path:
    """A ROS 1 bag with one 1081-beam laser scan on ``/scan``."""
    store = get_typestore(Stores.ROS1_NOETIC)
    t = store.types
    inc = math.radians(0.25)
    with Writer(path) as w:
        c = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=store)
        msg = t["sensor_msgs/msg/LaserScan"](
            header=t["std_msgs/msg/Header"](
                seq=0, stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id="laser"
            ),
            angle_min=-math.radians(135.0),
            angle_max=-math.radians(135.0) + 1080 * inc,
            angle_increment=inc,
            time_increment=0.0,
            scan_time=0.025,
            range_min=0.1,
            range_max=30.0,
            ranges=np.full(1081, 2.0, dtype=np.float32),
            intensities=np.zeros(0, dtype=np.float32),
        )
        w.write(c, 1_000_000_000, store.serialize_ros1(msg, "sensor_msgs/msg/LaserScan"))
    return path


def test_detect_out_on_an_unwritable_path_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = _scan_bag(tmp_path / "scan.bag")
    assert main(["detect", str(bag), "--scan-topic", "/scan", "--out", str(UNWRITABLE / "legs.csv")]) == 2
    assert _error_line(capsys) == f"attendant: error: {UNWRITABLE / 'legs.csv'}: Not a directory"


@pytest.mark.slow
def test_demo_out_on_an_unwritable_path_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    # the demo runs its eight trials (about 20 s) before it writes the report
    assert main(["demo", "--out", str(UNWRITABLE), "--jobs", "2"]) == 2
    assert _error_line(capsys) == f"attendant: error: {UNWRITABLE}: Not a directory"


def test_a_bad_scenario_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = (
        (SHIPPED_DIR / "scenario1.yaml").read_text().replace("map: corridor.yaml", f"map: {SHIPPED_DIR}/corridor.yaml")
    )
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        text.replace("start: {x_m: 1.2, y_m: 2.0, yaw_deg: 0}", "start: {x_m: 1.2, y_m: 2.0, yaw_deg: .inf}")
    )
    assert main(["simulate", str(bad), "--out", str(tmp_path / "out")]) == 2
    line = _error_line(capsys)
    assert (
        line == f"attendant: error: {bad}: field 'robot.start.yaw_deg': expected a number in [-360, 360] deg, got inf"
    )
    bad.write_bytes(text.encode().replace(b"corridor and", b"corridor \xff and"))
    assert main(["simulate", str(bad), "--out", str(tmp_path / "out")]) == 2
    assert _error_line(capsys).startswith(
        f"attendant: error: {bad}: scenario YAML is not UTF-8 text: byte 0xff at line 3"
    )
