"""The ``simulate`` command: outputs, summary content, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from attendant.cli import main
from attendant.evaluation.sim.irsim_scene import occupied_rectangles
from attendant.types import Pose2D
from attendant.world.scenario import resolve_scenario


def short_scenario(tmp_path: Path, target_start: str = "{x_m: 2.2, y_m: 2.0, yaw_deg: 0}") -> Path:
    src = Path(resolve_scenario("scenario1"))
    text = src.read_text().replace("map: corridor.yaml", f"map: {src.parent / 'corridor.yaml'}")
    text = text.replace("duration_s: 30", "duration_s: 2")
    text = text.replace("start: {x_m: 2.2, y_m: 2.0, yaw_deg: 0}", f"start: {target_start}")
    path = tmp_path / "short.yaml"
    path.write_text(text)
    return path


def test_simulate_writes_summary_and_picture(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", str(short_scenario(tmp_path)), "--seed", "2", "--out", str(out), "--json", "--gif"]) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert summary == json.loads((out / "summary.json").read_text())
    assert "frame 11/11" in captured.err  # the animation shows its progress
    assert summary["steps"] == 80 and summary["seed"] == 2
    assert summary["collisions"] == {"steps": 0, "events": 0}
    assert summary["final"]["people"]["target"]["state"] == "walking"
    assert summary["min_distance_m"]["target_centre"] >= 0.99
    assert (out / "topdown.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(out / "episode.gif") as gif:
        assert gif.n_frames == 11  # 2 s at 5 frames/s, both ends included


def test_simulate_prints_a_readable_line(tmp_path, capsys):
    assert main(["simulate", str(short_scenario(tmp_path)), "--out", str(tmp_path / "o")]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("scenario1: 80 steps, 0 collisions, min clearance map ")
    assert "target centre" in line and "{" not in line
    # a scenario without seats has no seat clearance: a dash, not a crash
    corridor = Path(resolve_scenario("scenario1")).parent / "corridor.yaml"
    bare = tmp_path / "bare.yaml"
    bare.write_text(
        f"name: bare\nmap: {corridor}\nduration_s: 1\nrobot: {{start: {{x_m: 1.2, y_m: 2.0}}}}\n"
        "target: {start: {x_m: 2.2, y_m: 2.0}, script: [{walk: {to: [[4.0, 2.0]]}}]}\n"
    )
    assert main(["simulate", str(bare), "--out", str(tmp_path / "b")]) == 0
    assert "seats -," in capsys.readouterr().out


def test_person_inside_a_wall_exits_2_with_one_line(tmp_path):
    bad = short_scenario(tmp_path, "{x_m: 0.55, y_m: 2.0, yaw_deg: 0}")
    proc = subprocess.run(
        [sys.executable, "-m", "attendant.cli", "simulate", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "target.start" in lines[0] and str(bad) in lines[0]


def test_missing_scenario_name_exits_2(tmp_path, capsys):
    assert main(["simulate", "no_such_scenario", "--out", str(tmp_path)]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_occupied_rectangles_cover_exactly_the_occupied_cells():
    rng = np.random.default_rng(0)
    mask = rng.random((30, 40)) < 0.3
    mask[5:12, 3:20] = True
    rects = occupied_rectangles(mask, 0.1, Pose2D(1.0, -2.0, 0.0))
    cover = np.zeros(mask.shape, int)
    for r in rects:
        c0, r0 = np.round((r[0] - [1.0, -2.0]) / 0.1).astype(int)
        c1, r1 = np.round((r[2] - [1.0, -2.0]) / 0.1).astype(int)
        cover[r0:r1, c0:c1] += 1
    np.testing.assert_array_equal(cover, mask.astype(int))


def test_bench_sim_json_without_irsim(monkeypatch, capsys):
    import attendant.evaluation.sim.bench as bench

    monkeypatch.setattr(bench, "irsim_available", lambda: False)
    assert main(["bench", "sim", "--json", "--steps", "3"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    result = json.loads(out[0])
    assert result["sim_step_ms_median"] > 0 and result["sim_step_ms_p95"] >= result["sim_step_ms_median"]
    assert result["irsim_step_ms_median"] is None and "not installed" in result["irsim_reason"]
    assert result["scene"]["people"] == 2 and result["scene"]["beams_per_step"] == 4 * 1081  # scenario2 as shipped


def test_a_negative_or_non_integer_seed_is_a_usage_error(capsys):
    for bad in ("-1", "1.5"):
        try:
            main(["simulate", "scenario2", "--seed", bad])
        except SystemExit as exc:
            assert exc.code == 2
        else:
            raise AssertionError("a bad seed was accepted")
        assert f"argument --seed: expected a non-negative integer, got {bad}" in capsys.readouterr().err


@pytest.mark.parametrize("command", [["demo"], ["experiment", "attending"]])
def test_jobs_below_one_is_a_usage_error(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*command, "--jobs", "0"])
    assert exc.value.code == 2
    assert "argument --jobs: expected a positive integer, got 0" in capsys.readouterr().err
