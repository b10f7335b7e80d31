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
    # Floors below the shipped model's measured figures on this held-out data (recall 0.75,
    # F1 0.81, 0.9 % of the non-legs called legs; the depth-3 model before it: recall 0.70, F1 0.76).
    assert result["recall"] > 0.7
    assert result["f1"] > 0.77
    assert 0.0 < result["false_positive_rate"] < 0.02
    # Fewer non-legs per leg (leg_tracker's 1-in-50 test) can only raise F1.
    assert result["f1_negatives_1_in_50"] > result["f1"]


def _label_before_each_scan(source: Path, path: Path, legs_xy: list[tuple[float, float]]) -> Path:
    """A copy of ``source``'s scans with a /leg_cluster_positions PoseArray of ``legs_xy`` just before each."""
    from rosbags.rosbag1 import Reader

    t = STORE.types
    poses = [
        t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )
        for x, y in legs_xy
    ]
    header = t["std_msgs/msg/Header"](seq=0, stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id="laser")
    label = STORE.serialize_ros1(
        t["geometry_msgs/msg/PoseArray"](header=header, poses=poses), "geometry_msgs/msg/PoseArray"
    )
    with Reader(source) as r, Writer(path) as w:
        scans = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=STORE)
        labels = w.add_connection("/leg_cluster_positions", "geometry_msgs/msg/PoseArray", typestore=STORE)
        for _, stamp, raw in r.messages():
            w.write(labels, stamp - 1, label)
            w.write(scans, stamp, raw)
    return path


def test_eval_detections_csv_scores_detect_output_against_labels(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the two legs' centres (radius 0.06 m, 1.5 m ahead) and a third label where nothing stands
    bag = _label_before_each_scan(
        legs_scan_bag(tmp_path / "legs.bag", 3), tmp_path / "labelled.bag", [(1.56, 0.15), (1.56, -0.15), (3.0, 2.0)]
    )
    out = tmp_path / "legs.csv"
    assert main(["detect", str(bag), "--scan-topic", "/scan", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["eval", "detections-csv", str(out), "--bag", str(bag), "--scan-topic", "/scan", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["labelled_scans"] == 3 and result["labels"] == 9
    assert result["detections"] == result["at_label"] == result["matched"] == 6  # both legs in every scan
    assert result["found"] == 6 and result["recall"] == pytest.approx(6 / 9)
    assert result["f1"] == pytest.approx(2 * (6 / 9) / (1 + 6 / 9))
    # a tighter radius than the centroid's offset from the leg's centre finds nothing
    assert (
        main(
            [
                "eval",
                "detections-csv",
                str(out),
                "--bag",
                str(bag),
                "--scan-topic",
                "/scan",
                "--radius",
                "0.01",
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["found"] == 0


def test_scans_labelled_with_no_legs_count_their_detections_as_wrong(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = _label_before_each_scan(legs_scan_bag(tmp_path / "legs.bag", 2), tmp_path / "labelled.bag", [])
    out = tmp_path / "legs.csv"
    assert main(["detect", str(bag), "--scan-topic", "/scan", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["eval", "detections-csv", str(out), "--bag", str(bag), "--scan-topic", "/scan", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)  # valid JSON: an undefined recall is null
    assert result["labelled_scans"] == 2 and result["labels"] == 0
    assert result["detections"] == 4 and result["precision"] == 0.0 and result["recall"] is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x,y\n", "header"),
        ("stamp_ns,x_m,y_m,score\n100,1.0\n", "line 2: 2 fields"),
        ("stamp_ns,x_m,y_m,score\n100,1.0,0.0,0.9\n1e3,1.0,0.0,0.9\n", "field 'stamp_ns': line 3"),
        ("stamp_ns,x_m,y_m,score\n100,nan,0.0,0.9\n", "field 'x_m': line 2: not finite"),
        ("stamp_ns,x_m,y_m,score\n100,1.0,0.0,1.5\n", "field 'score': line 2: not in [0, 1]"),
    ],
)
def test_a_malformed_detections_csv_names_the_line_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, message: str
) -> None:
    bag = _label_before_each_scan(legs_scan_bag(tmp_path / "legs.bag", 1), tmp_path / "labelled.bag", [(1.56, 0.15)])
    csv = tmp_path / "bad.csv"
    csv.write_text(text)
    assert main(["eval", "detections-csv", str(csv), "--bag", str(bag), "--scan-topic", "/scan"]) == 2
    err = capsys.readouterr().err
    assert str(csv) in err and message in err and "Traceback" not in err


def test_a_detections_csv_of_another_bag_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = _label_before_each_scan(legs_scan_bag(tmp_path / "legs.bag", 1), tmp_path / "labelled.bag", [(1.56, 0.15)])
    csv = tmp_path / "other.csv"
    csv.write_text("stamp_ns,x_m,y_m,score\n42,1.0,0.0,0.9\n")
    assert main(["eval", "detections-csv", str(csv), "--bag", str(bag), "--scan-topic", "/scan"]) == 2
    assert "no stamp_ns matches a labelled scan" in capsys.readouterr().err


def test_detection_rows_read_back_by_scan_stamp(tmp_path: Path) -> None:
    from attendant.io.detections_csv import CSV_HEADER, detection_row, read_detections_csv
    from attendant.types import Detection, DetectionKind

    def leg(x_m: float, y_m: float, score: float) -> Detection:
        return Detection(0.0, "laser", x_m, y_m, score, DetectionKind.LEG)

    rows = [detection_row(100, leg(1.23456, -0.5, 0.91234)), detection_row(100, leg(2.0, 0.25, 0.5))]
    assert rows[0] == "100,1.2346,-0.5000,0.9123\n"
    path = tmp_path / "legs.csv"
    path.write_text(CSV_HEADER + "\n" + "".join(rows) + "\n" + detection_row(7, leg(0.0, 1.0, 1.0)))
    assert read_detections_csv(path) == {100: [(1.2346, -0.5), (2.0, 0.25)], 7: [(0.0, 1.0)]}


def test_detections_within_a_label_on_real_data(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = LEG_TRACKER / "positive_4_extracted.bag"
    if not bag.is_file():
        pytest.skip(f"real leg_tracker data not found in {LEG_TRACKER} (set ATTENDANT_DATA)")
    out = tmp_path / "legs.csv"
    assert main(["detect", str(bag), "--scan-topic", "/training_scan", "--level", "legs", "--out", str(out)]) == 0
    capsys.readouterr()
    assert (
        main(["eval", "detections-csv", str(out), "--bag", str(bag), "--scan-topic", "/training_scan", "--json"]) == 0
    )
    result = json.loads(capsys.readouterr().out)
    assert result["labelled_scans"] == 295 and result["labels"] == 415
    # a floor below the shipped model's measured F1 0.770 (precision 0.794, recall 0.747)
    assert result["f1"] > 0.74 and result["precision"] > 0.75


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
