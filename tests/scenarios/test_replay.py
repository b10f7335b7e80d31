"""Real walking paths in generated worlds: the written script keeps the recording's path, speeds and stops.

Most tests use a small obsmat file written here (pedestrians walking, stopping, turning), so
they run on any machine; those marked as needing the ETH/UCY recordings skip, naming the
folder, when ``$ATTENDANT_DATA/pedestrians`` (default ``../shared/data``) is absent.
"""

from __future__ import annotations

import itertools
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from attendant.cli import main
from attendant.scenarios import replay
from attendant.scenarios.checks import PASSING_M, Scene, check_draft, densify, polyline_distance_m
from attendant.scenarios.generate import generate, scenario_text, write_scenario
from attendant.scenarios.replay import (
    MIN_STOP_S,
    SPACING_M,
    Keep,
    ReplayUnavailable,
    anywhere_placement,
    fit_walker,
    replay_script,
    tracks,
)
from attendant.scenarios.rooms import hall_canvas
from attendant.sim.config import HumanConfig
from attendant.sim.humans import draw_people, initial_state, step_person
from attendant.world.scenario import PersonSpec, Stand, Walk, load_scenario

PERIOD_S = 0.4


def _recorded(speeds_mps: list[float], heading_rad: float = 0.3) -> np.ndarray:
    """Positions every 0.4 s of someone walking at ``speeds_mps`` (one per interval), turning gently (m)."""
    xy = [np.array([2.0, 3.0])]
    h = heading_rad
    for v in speeds_mps:
        h += 0.05
        xy.append(xy[-1] + v * PERIOD_S * np.array([math.cos(h), math.sin(h)]))
    return np.array(xy)


def _script_time_s(start, script) -> float:
    here = (start.x_m, start.y_m)
    t = 0.0
    for step in script:
        if isinstance(step, Walk):
            for p in step.waypoints_xy_m:
                t += math.dist(here, p) / step.speed_mps
                here = p
        elif isinstance(step, Stand) and math.isfinite(step.duration_s):
            t += step.duration_s
    return t


def test_a_recording_becomes_walks_at_its_speeds_and_a_stand_for_its_stop():
    speeds = [1.3] * 10 + [0.05] * 5 + [0.6] * 8 + [1.5] * 6
    xy = _recorded(speeds)
    start, script = replay_script(xy)
    assert (start.x_m, start.y_m) == (2.0, 3.0)
    stands = [s for s in script if isinstance(s, Stand)]
    assert [s.duration_s for s in stands[:-1]] == [pytest.approx(5 * PERIOD_S)]  # the 2 s stop
    assert math.isinf(stands[-1].duration_s) and script[-1] is stands[-1]
    walks = [s for s in script if isinstance(s, Walk)]
    speeds = [w.speed_mps for w in walks]
    assert speeds[0] == pytest.approx(1.3) and speeds[-1] == pytest.approx(1.5) and pytest.approx(0.6) in speeds
    assert max(speeds) <= 1.5 + 1e-9 and min(speeds) >= 0.6 - 1e-9  # no burst or crawl that was not recorded
    assert isinstance(script[0], Walk) and isinstance(script[1], Stand)  # walks, stops, walks on
    assert _script_time_s(start, script) == pytest.approx((len(xy) - 1) * PERIOD_S, abs=0.05)
    arrive = 0.0  # each waypoint is reached when the recording was there
    here = (start.x_m, start.y_m)
    for step in script:
        if isinstance(step, Stand) and math.isfinite(step.duration_s):
            arrive += step.duration_s
        elif isinstance(step, Walk):
            for p in step.waypoints_xy_m:
                arrive += math.dist(here, p) / step.speed_mps
                here = p
                k = int(np.argmin(np.hypot(*(xy - p).T)))
                assert arrive == pytest.approx(k * PERIOD_S, abs=0.15)
    pts = [(start.x_m, start.y_m)] + [p for w in walks for p in w.waypoints_xy_m]
    gaps = [math.dist(a, b) for a, b in itertools.pairwise(pts)]
    assert min(gaps[:-1]) >= SPACING_M - 1e-3  # dense, but no denser than the simulator can follow
    for p in pts:  # every waypoint is a recorded position (to the millimetre)
        assert np.hypot(*(xy - p).T).min() < 0.002


def test_short_or_drifting_slow_spells_are_walked_not_stood():
    speeds = [1.2] * 6 + [0.1] * (math.ceil(MIN_STOP_S / PERIOD_S) - 1) + [1.2] * 6
    _, script = replay_script(_recorded(speeds))
    assert sum(isinstance(s, Stand) for s in script) == 1  # only the last stand, for good
    start, script = replay_script(_recorded([1.2] * 6 + [0.15] * 12 + [1.2] * 6))  # 4.8 s shuffling 0.7 m
    speeds = [s.speed_mps for s in script if isinstance(s, Walk)]
    assert max(speeds) <= 1.2 + 1e-9 and min(speeds) < 0.3  # shuffled slowly, no catching up afterwards
    assert _script_time_s(start, script) == pytest.approx(24 * PERIOD_S, abs=0.05)


def _lagged_error_m(spec: PersonSpec, xy: np.ndarray) -> tuple[float, float]:
    """Median distance (m) of the simulated walker from the recorded positions ``xy``, and the lag (s) that gives it.

    The simulated walker starts from rest and trails the recording by a constant lag (its
    acceleration limit); the best lag in 0-2 s is taken.
    """
    cfg = HumanConfig()
    (model,) = draw_people([spec], [], cfg, np.random.default_rng(1))
    state, dt = initial_state(model, spec.start), 0.025
    sim = []
    for _ in range(int((len(xy) * PERIOD_S + 3.0) / dt)):
        sim.append((state.x_m, state.y_m))
        state = step_person(model, state, cfg, dt)
    sim_xy = np.array(sim)
    at = np.arange(len(xy)) * PERIOD_S
    return min(
        (float(np.median(np.hypot(*(sim_xy[np.round((at + lag) / dt).astype(int)] - xy).T))), float(lag))
        for lag in np.arange(0.0, 2.0, 0.05)
    )


def test_the_simulated_walker_follows_the_recording():
    """After the start from rest (about 0.7 s behind), within 0.1 m of the recorded positions."""
    xy = _recorded([1.0] * 8 + [1.4] * 10 + [0.05] * 4 + [0.8] * 12)
    start, script = replay_script(xy)
    error, lag = _lagged_error_m(PersonSpec("p", start, tuple(script)), xy)
    assert error < 0.1 and 0.3 <= lag <= 1.2


def _write_obsmat(folder: Path, recording: str = "eth") -> Path:
    """A small obsmat file: 12 pedestrians crossing a 16 m square, some stopping; frames step 6 (0.4 s)."""
    rng = np.random.default_rng(7)
    rows = []
    for pid in range(1, 13):
        h = rng.uniform(-math.pi, math.pi)
        p = np.array([8.0, 8.0]) - 7.0 * np.array([math.cos(h), math.sin(h)])
        frame = 6 * int(rng.integers(0, 50))
        for k in range(40):
            v = 0.0 if (pid % 3 == 0 and 15 <= k < 20) else 1.3
            h += rng.normal(0.0, 0.03)
            p = p + v * PERIOD_S * np.array([math.cos(h), math.sin(h)])
            rows.append([frame + 6 * k, pid, p[0], 0.0, p[1], 0.0, 0.0, 0.0])
    path = folder / "pedestrians" / recording / "obsmat.txt"
    path.parent.mkdir(parents=True)
    np.savetxt(path, np.array(rows), fmt="%.7e")
    return path


@pytest.fixture
def fake_data(tmp_path, monkeypatch) -> Path:
    root = tmp_path / "data"
    _write_obsmat(root)
    monkeypatch.setenv("ATTENDANT_DATA", str(root))
    return root


@pytest.fixture
def no_data(tmp_path, monkeypatch) -> Path:
    root = tmp_path / "nothing"
    monkeypatch.setenv("ATTENDANT_DATA", str(root))
    return root


def test_the_distance_to_a_path_is_to_its_segments():
    segments = np.array([[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 4.0, 3.0], [9.0, 9.0, 9.0, 9.0]])
    pts = np.array([[2.0, 1.0], [5.0, 1.5], [-3.0, -4.0], [9.0, 8.0], [4.0, 3.5]])
    assert np.allclose(replay._segments_distance(pts, segments), [1.0, 1.0, 5.0, 1.0, 0.5])
    assert np.isinf(replay._segments_distance(pts, np.zeros((0, 4)))).all()


def test_tracks_are_read_from_the_data_folder(fake_data):
    library = tracks()
    assert len(library) == 12 and {t.recording for t in library} == {"eth"}
    assert all(t.xy_m.shape == (40, 2) for t in library)
    assert library[0].label == "eth:1"


def test_a_track_is_cut_at_a_gap_in_its_frames():
    rows = np.array([[6.0 * k, 1, 0.5 * k, 0, 0, 0, 0, 0] for k in [*range(12), *range(20, 25)]])
    (track,) = replay._tracks_of("x", rows)
    assert track.xy_m.shape == (12, 2)  # the longer run before the gap


def test_a_fitted_walker_keeps_clear_and_walks_a_moved_copy_of_the_recording(fake_data):
    canvas, hall = hall_canvas(12.0, 10.0)
    canvas.block_box(6.0, 5.0, 1.5, 1.0, 0.4)  # a table in the middle
    scene = Scene(canvas, [])
    target_path = densify([(1.0, 1.0), (1.0, 9.0)])
    keep = Keep(np.array([[1.0, 1.0]]), (1.0, 2.0), np.array([[1.0, 1.0, 1.0, 9.0]]))
    library = tracks()
    fits = [
        fit_walker("p", library, np.random.default_rng(s), scene, anywhere_placement(hall), keep) for s in range(20)
    ]
    fits = [f for f in fits if f is not None]
    assert len(fits) >= 15
    for f in fits:
        original = f.track.xy_m[f.first : f.first + f.xy_m.shape[0]]
        assert np.allclose(f.transform.transform_points(original), f.xy_m)  # a rigid copy, nothing invented
        assert scene.walkable(f.xy_m)
        assert np.hypot(f.xy_m[0, 0] - 1.0, f.xy_m[0, 1] - 2.0) >= 1.2  # starts clear of the robot
        assert polyline_distance_m(target_path, tuple(f.xy_m[-1])) >= PASSING_M  # ends (and stands) off its path
        assert re.fullmatch(r"p=eth:\d+@\d+\.\ds", f.label)
        assert _script_time_s(f.spec.start, f.spec.script) == pytest.approx((f.xy_m.shape[0] - 1) * PERIOD_S, abs=0.6)


def test_crowd_walkers_replay_the_recordings_and_the_file_says_which(fake_data, tmp_path):
    found = 0
    for seed in range(12):
        gen = generate("crowd", "train", seed)
        found += len(gen.draft.replayed)
        assert len(gen.draft.replayed) <= gen.draft.replay_slots
        text = scenario_text(gen, "maps/x.yaml")
        for label in gen.draft.replayed:
            assert label in text.splitlines()[2]
            person_id = label.split("=")[0]
            spec = next(p for p in gen.draft.others if p.person_id == person_id)
            assert sum(len(s.waypoints_xy_m) for s in spec.script if isinstance(s, Walk)) >= 5
        if gen.draft.replayed:
            assert "on real ETH/UCY paths" in gen.description and "Pellegrini" in text
            load_scenario(write_scenario(gen, tmp_path))
    assert found >= 10


def test_without_the_recordings_the_worlds_are_the_same_but_for_the_walkers(fake_data, monkeypatch, tmp_path):
    with_data = {s: generate("crowd", "train", s) for s in range(20)}
    monkeypatch.setenv("ATTENDANT_DATA", str(tmp_path / "nothing"))
    with pytest.warns(ReplayUnavailable, match="no ETH/UCY recordings"):
        without = {s: generate("crowd", "train", s) for s in range(20)}
    compared = 0
    for s, a in with_data.items():
        b = without[s]
        check_draft(b.draft)
        assert not b.draft.replayed and b.draft.replay_slots >= 0
        if b.draft.replay_slots:
            assert "synthetic (no ETH/UCY recordings)" in b.description
            assert "none used" in scenario_text(b, "m.yaml").splitlines()[2]
        if a.attempt != b.attempt:
            continue
        compared += 1
        assert (a.draft.canvas.occupied == b.draft.canvas.occupied).all()
        assert a.draft.target == b.draft.target and a.draft.seats == b.draft.seats
        replayed = {label.split("=")[0] for label in a.draft.replayed}
        assert len(a.draft.others) == len(b.draft.others)
        for p, q in zip(a.draft.others, b.draft.others, strict=True):
            assert p.person_id == q.person_id
            assert (p == q) == (p.person_id not in replayed)
    assert compared >= 12


def test_without_the_recordings_generation_warns_once_in_one_line(no_data, tmp_path, capsys):
    assert main(["scenarios", "generate", "crowd", "--count", "4", "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and err[0].startswith("attendant: warning: real walking paths not replayed")
    assert str(no_data) in err[0] and "0 of" in err[1]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        generate("crowd", "train", 5)  # said once: not again in this process


def _real_data() -> Path:
    root = replay.data_root() / "pedestrians"
    if not all((root / r / "obsmat.txt").is_file() for r in replay.RECORDINGS):
        pytest.skip(f"the ETH/UCY recordings are not at {root} (set ATTENDANT_DATA to the shared data folder)")
    return root


def test_the_real_recordings_give_tracks_of_both_scenes():
    _real_data()
    library = tracks()
    by = {r: [t for t in library if t.recording == r] for r in replay.RECORDINGS}
    assert len(by["eth"]) > 300 and len(by["zara01"]) > 140
    speeds = np.concatenate([np.hypot(*np.diff(t.xy_m, axis=0).T) / PERIOD_S for t in library])
    assert 1.0 < float(np.median(speeds)) < 1.6  # people walk at people's speeds


def test_real_paths_in_crowd_and_open_room_are_used_and_checked(tmp_path):
    _real_data()
    library = {t.label: t for t in tracks()}
    used = 0
    for name in ("crowd", "open_room"):
        for seed in range(15):
            gen = generate(name, "train", seed)
            check_draft(gen.draft)
            used += len(gen.draft.replayed)
            for label in gen.draft.replayed:
                person_id, rest = label.split("=")
                track = library[rest.split("@")[0]]
                spec = next(p for p in gen.draft.others if p.person_id == person_id)
                recorded = np.hypot(*np.diff(track.xy_m, axis=0).T) / PERIOD_S
                for w in (s for s in spec.script if isinstance(s, Walk)):
                    assert recorded.min() - 0.3 <= w.speed_mps <= recorded.max() + 0.3, label
            if gen.draft.replayed:
                assert "eth:" in scenario_text(gen, "m.yaml") or "zara01:" in scenario_text(gen, "m.yaml")
    assert used >= 15


def test_real_paths_are_walked_as_recorded_in_the_simulator():
    _real_data()
    canvas, hall = hall_canvas(14.0, 12.0)
    canvas.block_disc(7.0, 6.0, 0.3)  # a pillar
    scene = Scene(canvas, [])
    keep = Keep(np.zeros((0, 2)), (1.0, 1.0), np.array([[1.0, 1.0, 1.0, 1.0]]))
    library = tracks()
    errors = []
    for seed in range(12):
        f = fit_walker("p", library, np.random.default_rng(seed), scene, anywhere_placement(hall), keep)
        assert f is not None
        error, lag = _lagged_error_m(f.spec, f.xy_m)
        errors.append(error)
        assert lag <= 1.5, f.label
    assert float(np.median(errors)) < 0.1 and max(errors) < 0.3
