"""The simulator benchmark's IR-SIM path: the same scene, the same ranges, the figures it prints."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from attendant.evaluation.sim import bench, episode, irsim_replay
from attendant.evaluation.sim.irsim_scene import static_obstacles
from attendant.sim.config import LaserConfig, RigConfig, SimConfig
from attendant.sim.env import SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower

needs_irsim = pytest.mark.skipif(
    not irsim_replay.irsim_available(), reason="ir-sim is not installed (the peers extra: pip install -e '.[peers]')"
)


def _exact_config() -> SimConfig:
    """The default rig without range noise and dropouts, so that ranges can be compared exactly."""
    base = SimConfig()
    exact = LaserConfig(noise_sigma_m=0.0, dropout_probability=0.0)
    return dataclasses.replace(
        base, rig=RigConfig(tuple(dataclasses.replace(s, laser=exact) for s in base.rig.scanners))
    )


def _our_ranges(steps: int, config: SimConfig) -> list[list[np.ndarray]]:
    """Each timed step's scans (ranges per scanner) of the benchmark episode, seed 0."""
    scenario = episode.bench_scenario()
    env = SimEnv(scenario, config)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
    env.reset(0)
    truth = env.truth()
    out = []
    for k in range(-episode.WARMUP_STEPS, steps):
        obs, truth = env.step(follower.command(truth))
        if k >= 0:
            out.append([s.ranges_m for s in obs.scans])
    return out


def test_the_scene_is_the_scenario_file_as_shipped() -> None:
    scenario = episode.bench_scenario()
    recording = episode.record_episode(scenario, 3, 0, SimConfig())
    assert scenario.source.name == "scenario2.yaml"
    # one torso outline and two legs per person of the file, nobody added
    assert recording.torso_local_xy_m.shape[0] == 1 + len(scenario.others) == 2
    assert recording.leg_radius_m.shape == (4,) and len(recording.frames) == 3
    # the chair's four legs are the only circles, its board and backrest the only polygons besides the walls
    static = static_obstacles(scenario)
    assert static.circle_xy_m.shape == (4, 2)


@needs_irsim
@pytest.mark.parametrize("map_as", ["lines", "rectangles"])
def test_irsim_like_for_like_reproduces_our_ranges(tmp_path: Path, map_as: str) -> None:
    cfg = _exact_config()
    ours = _our_ranges(12, cfg)
    recording = episode.record_episode(episode.bench_scenario(), 12, 0, cfg)
    replay = irsim_replay.IrsimReplay(episode.bench_scenario(), recording, cfg, map_as, True, tmp_path, noise=False)
    try:
        for k in (0, 11):
            replay.step(k)
            theirs = [r for w in replay.worlds for r in irsim_replay.irsim_scans(w)]
            assert len(theirs) == 4
            for a, b in zip(ours[k], theirs, strict=True):
                hit = np.isfinite(a)
                assert np.array_equal(hit, b < 30.0)  # the same beams hit something
                # legs are exact circles here, 64-gons there: within a millimetre
                assert np.max(np.abs(a[hit] - b[hit])) < 1e-3
    finally:
        replay.close()


@needs_irsim
def test_one_irsim_world_sees_the_torsos_at_shin_height(tmp_path: Path) -> None:
    cfg = _exact_config()
    recording = episode.record_episode(episode.bench_scenario(), 2, 0, cfg)
    split = irsim_replay.IrsimReplay(episode.bench_scenario(), recording, cfg, "lines", True, tmp_path, noise=False)
    one = irsim_replay.IrsimReplay(episode.bench_scenario(), recording, cfg, "lines", False, tmp_path, noise=False)
    try:
        split.step(1)
        one.step(1)
        assert len(split.worlds) == 2 and len(one.worlds) == 1
        shin_split = irsim_replay.irsim_scans(split.worlds[0])[0]
        shin_one = irsim_replay.irsim_scans(one.worlds[0])[0]
        # without heights the target's torso hides its legs from the front shin lidar
        assert np.any(shin_one < shin_split - 0.05)
    finally:
        split.close()
        one.close()


@needs_irsim
def test_run_benchmark_reports_the_like_for_like_headline() -> None:
    out = bench.run_benchmark(sim_steps=4, irsim_steps=2, seed=0, repeats=2, other_steps=1)
    assert out["irsim_map_form"] in bench.LIKE_FOR_LIKE_FORMS
    form = out["irsim_map_form"]
    assert out["irsim_step_ms_median"] == out[f"irsim_{form}_step_ms_median"] > 0
    assert out["speedup_vs_irsim"] == out[f"speedup_vs_irsim_{form}"] > 0
    assert len(out["speedup_vs_irsim_per_repeat"]) == 2 and len(out["sim_step_ms_median_per_repeat"]) == 2
    for key in ("irsim_lines", "irsim_rectangles", "irsim_one_world", "irsim_image_map"):
        assert out[f"{key}_step_ms_median"] > 0
    assert out["scene"]["people"] == 2 and out["scene"]["beams_per_step"] == 4 * 1081


def test_without_irsim_the_reason_is_given(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bench, "irsim_available", lambda: False)
    out = bench.run_benchmark(sim_steps=3, irsim_steps=2, seed=0, repeats=1)
    assert out["irsim_step_ms_median"] is None and "not installed" in out["irsim_reason"]
    assert out["sim_step_ms_median"] > 0
    assert out["sim_step_ms_median_8_aware"] > 0 and out["aware_scene"]["people"] == 8


def test_the_aware_crowd_is_eight_robot_aware_people(tmp_path: Path) -> None:
    from attendant.evaluation.sim.episode import aware_crowd_scenario

    scenario = aware_crowd_scenario(tmp_path)
    people = (scenario.target, *scenario.others)
    assert len(people) == 8 and all(p.aware for p in people)


def test_several_scenarios_are_timed_each_and_summarised(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bench, "irsim_available", lambda: False)
    heard: list[str] = []
    out = bench.run_benchmarks(["scenario1", "scenario2"], 3, 2, 0, repeats=1, progress=heard.append)
    first, second = out["per_scenario"]
    assert [first["scene"]["scenario"], second["scene"]["scenario"]] == ["scenario1", "scenario2"]
    medians = [first["sim_step_ms_median"], second["sim_step_ms_median"]]
    assert out["sim_step_ms_median_range"] == [min(medians), max(medians)]
    assert out["sim_step_ms_median"] == pytest.approx(sum(medians) / 2, abs=1e-4)
    assert out["irsim_step_ms_median"] is None and out["speedup_vs_irsim_range"] is None
    # the robot-aware crowd is timed once, not per scenario
    assert out["sim_step_ms_median_8_aware"] > 0 and "sim_step_ms_median_8_aware" not in first | second
    assert sum("robot-aware" in h for h in heard) == 1 and heard[0].startswith("scenario 1/2 scenario1: ")
    one = bench.run_benchmarks(["scenario1"], 3, 2, 0, repeats=1)
    assert one["scene"]["scenario"] == "scenario1" and "per_scenario" not in one  # one scenario: as run_benchmark
