"""The perception commands: CSV output of ``detect``, JSON of ``eval detection`` (real data) and ``bench``."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore

from attendant.cli import main

STORE = get_typestore(Stores.ROS1_NOETIC)
DATA = Path(os.environ.get("ATTENDANT_DATA") or Path(__file__).resolve().parents[2].parent / "shared" / "data")
LEG_TRACKER = DATA / "leg_tracker"


def legs_scan_bag(path: Path, scans: int) -> Path:
    """A ROS 1 bag with ``scans`` UTM-30LX-like scans of two legs 1.5 m ahead (and invalid readings)."""
    t = STORE.types
    inc = math.radians(0.25)
    a0 = -math.radians(135.0)
    angles = a0 + inc * np.arange(1081)
    ranges = np.full(1081, np.inf)
    for cy in (0.15, -0.15):
        b = np.cos(angles) * 1.5 + np.sin(angles) * cy
        disc = b * b - (1.5**2 + cy**2 - 0.06**2)
        near = b - np.sqrt(np.maximum(disc, 0.0))
        ranges = np.where((disc > 0) & (near > 0), np.minimum(ranges, near), ranges)
    ranges[::97] = np.nan
    ranges[5::89] = 0.0
    with Writer(path) as w:
        c = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=STORE)
        for k in range(scans):
            msg = t["sensor_msgs/msg/LaserScan"](
                header=t["std_msgs/msg/Header"](
                    seq=k, stamp=t["builtin_interfaces/msg/Time"](sec=100 + k, nanosec=5), frame_id="laser"
                ),
                angle_min=a0,
                angle_max=a0 + 1080 * inc,
                angle_increment=inc,
                time_increment=0.0,
                scan_time=0.025,
                range_min=0.1,
                range_max=30.0,
                ranges=ranges.astype(np.float32),
                intensities=np.zeros(0, dtype=np.float32),
            )
            w.write(c, 1_000 + k, STORE.serialize_ros1(msg, "sensor_msgs/msg/LaserScan"))
    return path


def test_detect_writes_stamp_position_score_rows(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = legs_scan_bag(tmp_path / "legs.bag", 3)
    out = tmp_path / "legs.csv"
    assert main(["detect", str(bag), "--scan-topic", "/scan", "--out", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "stamp_ns,x_m,y_m,score"
    rows = [line.split(",") for line in lines[1:]]
    assert {r[0] for r in rows} == {"100000000005", "101000000005", "102000000005"}
    xy = np.array([[float(r[1]), float(r[2])] for r in rows])
    assert np.all(np.abs(xy[:, 0] - 1.5) < 0.1) and np.all(np.abs(np.abs(xy[:, 1]) - 0.15) < 0.05)
    assert all(0.0 <= float(r[3]) <= 1.0 for r in rows)
    assert main(["detect", str(bag), "--scan-topic", "/scan", "--level", "people"]) == 0
    people = capsys.readouterr().out.splitlines()
    assert people[0] == "stamp_ns,x_m,y_m,score"
    assert len(people) == 1 + 3
    assert abs(float(people[1].split(",")[2])) < 0.05  # between the two legs


def test_detect_missing_topic_is_a_user_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = legs_scan_bag(tmp_path / "legs.bag", 1)
    assert main(["detect", str(bag), "--scan-topic", "/front"]) == 2
    err = capsys.readouterr().err
    assert "/front" in err and "/scan (sensor_msgs/msg/LaserScan)" in err
    assert "Traceback" not in err


def test_eval_detection_on_held_out_real_data(capsys: pytest.CaptureFixture[str]) -> None:
    pos = LEG_TRACKER / "positive_4_extracted.bag"
    neg = LEG_TRACKER / "negative_2.bag"
    if not (pos.is_file() and neg.is_file()):
        pytest.skip(f"real leg_tracker data not found in {LEG_TRACKER} (set ATTENDANT_DATA)")
    assert main(["eval", "detection", "--positive", str(pos), "--negative", f"{neg}@0.85:1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) >= {"precision", "recall", "f1", "clusters", "false_positive_rate", "f1_negatives_1_in_50"}
    assert result["clusters"] > 3000
    # Floors below the shipped model's measured figures on this held-out data (recall 0.70,
    # F1 0.76, 1.2 % of the non-legs called legs; the previous model: recall 0.76, F1 0.74).
    assert result["recall"] > 0.65
    assert result["f1"] > 0.72
    assert 0.0 < result["false_positive_rate"] < 0.02
    # Fewer non-legs per leg (leg_tracker's 1-in-50 test) can only raise F1.
    assert result["f1_negatives_1_in_50"] > result["f1"]


def test_bench_perception_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "perception", "--repeats", "5", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["beams"] == 1081
    assert result["perception_ms_median"] > 0.0
    assert result["legs"] >= 2


def test_leave_one_bag_out_needs_two_bags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = legs_scan_bag(tmp_path / "legs.bag", 1)
    assert main(["eval", "detection-lobo", "--positive", str(bag), "--negative", str(bag), "--sim-scans", "0"]) == 2
    err = capsys.readouterr().err
    assert "two positive bags" in err and "Traceback" not in err


def test_bad_tree_options_are_user_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = legs_scan_bag(tmp_path / "legs.bag", 1)
    args = ["eval", "detection-lobo", "--positive", str(bag), str(bag), "--negative", str(bag), "--sim-scans", "0"]
    assert main([*args, "--tree-depth", "none", "--tree-leaves", "none"]) == 2
    err = capsys.readouterr().err
    assert "limit the trees" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        main([*args, "--tree-depth", "deep"])
    assert "integer or 'none'" in capsys.readouterr().err
