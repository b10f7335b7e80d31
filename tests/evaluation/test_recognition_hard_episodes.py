"""A hard benchmark episode simulated for real: the attendant's perception, the lock's target, the scan summary."""

from __future__ import annotations

import numpy as np

from attendant.evaluation.recognition.hard_cache import load_hard, save_hard, scenario_digest
from attendant.evaluation.recognition.hard_episodes import SCAN_COLUMNS, in_memory_scenario, simulate_hard_episode
from attendant.evaluation.recognition.records import STATE_CODES, TRACK_MEASURED
from attendant.scenarios.generate import generate, write_scenario
from attendant.types import HumanState
from attendant.world.scenario import load_scenario


def test_a_bench_episode_is_tracked_and_summarised(tmp_path) -> None:
    episode = simulate_hard_episode("bench", "train", 0)
    n = episode.stamps_s.size
    assert episode.truth_xy_m.shape == (n, 2) and episode.scan.shape == (n, len(SCAN_COLUMNS))
    assert np.all(np.diff(episode.stamps_s) > 0)
    assert (episode.truth_state == STATE_CODES.index(HumanState.SITTING)).any()  # the target sat
    measured = episode.track_status == TRACK_MEASURED
    assert measured.mean() > 0.7 and episode.on_target[measured].mean() > 0.9
    # where the track is, the waist scanners see a torso around it
    col = SCAN_COLUMNS.index("waist_count")
    assert np.median(episode.scan[measured, col]) > 5
    assert np.all(episode.scan[~measured & (episode.track_status == 0), col] == 0)
    # the episode ends a few seconds after the target has sat down, not at the scenario's full length
    assert episode.stamps_s[-1] < generate("bench", "train", 0).draft.duration_s
    path = tmp_path / "hard.npz"
    save_hard(path, [episode], ["abc"])
    ((back, digest),) = load_hard(path)
    assert digest == "abc" and (back.family, back.split, back.seed) == ("bench", "train", 0)
    assert back.seats == episode.seats
    np.testing.assert_array_equal(back.scan, episode.scan)


def test_the_in_memory_scenario_is_the_file_the_generator_writes(tmp_path) -> None:
    gen = generate("hesitate", "validation", 10002)
    mine = in_memory_scenario(gen)
    loaded = load_scenario(write_scenario(gen, tmp_path))
    assert mine.seats == loaded.seats and mine.target == loaded.target and mine.others == loaded.others
    assert mine.robot_start == loaded.robot_start and mine.duration_s == loaded.duration_s
    np.testing.assert_array_equal(mine.grid.data, loaded.grid.data)
    assert scenario_digest("hesitate", "validation", 10002) == scenario_digest("hesitate", "validation", 10002)
    assert scenario_digest("hesitate", "validation", 10002) != scenario_digest("hesitate", "validation", 10003)
