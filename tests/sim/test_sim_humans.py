"""People: gait alternation, sitting geometry and states, variation, pedestrian replay."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from attendant.errors import InputFileError
from attendant.sim.body import sample_params, torso_outline
from attendant.sim.config import HumanConfig
from attendant.sim.env import SimEnv
from attendant.sim.humans import PersonModel, initial_state, step_person
from attendant.sim.pedestrians import ANNOTATION_PERIOD_S, load_obsmat, pedestrian_path
from attendant.sim.shapes import PeopleGeometry, seat_obstacles
from attendant.sim.tasks import plan_tasks
from attendant.types import HumanState, Pose2D, Twist2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.scenario import PersonSpec, Sit, StandUp, Walk, load_scenario, resolve_scenario

DT = 0.025
CFG = HumanConfig()


def data_dir() -> Path:
    env = os.environ.get("ATTENDANT_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2].parent / "shared" / "data"


def make_person(spec: PersonSpec, seats: dict[str, Seat], seed: int = 0) -> PersonModel:
    params = sample_params(spec, CFG, np.random.default_rng(seed))
    return PersonModel(
        spec.person_id,
        True,
        params,
        plan_tasks(spec.script, seats, params, CFG),
        torso_outline(params.torso_half_width_m, params.torso_half_depth_m, CFG.torso_vertices),
    )


def run(model: PersonModel, start: Pose2D, steps: int):
    s = initial_state(model, start)
    out = [s]
    for _ in range(steps):
        s = step_person(model, s, CFG, DT)
        out.append(s)
    return out


def test_gait_alternates_one_leg_planted_while_the_other_swings():
    spec = PersonSpec("p", Pose2D(0.0, 0.0, 0.0), (Walk(((12.0, 0.0),)),), speed_mps=1.2)
    model = make_person(spec, {})
    states = run(model, spec.start, 520)
    feet = np.array([s.gait.feet for s in states])  # (T, 2, 2)
    moved = np.linalg.norm(np.diff(feet, axis=0), axis=2) > 1e-9  # (T-1, 2)
    assert not np.any(moved[:, 0] & moved[:, 1]), "both feet moved in the same step"
    cruise = slice(120, 320)  # well after accelerating, before stopping
    assert moved[cruise, 0].any() and moved[cruise, 1].any()
    # the swinging leg alternates: count switches of which foot moves
    who = np.where(moved[cruise, 0], 0, np.where(moved[cruise, 1], 1, -1))
    who = who[who >= 0]
    switches = np.count_nonzero(np.diff(who))
    duration_s = (cruise.stop - cruise.start) * DT
    steps_per_s = (switches + 1) / duration_s
    assert steps_per_s == pytest.approx(model.params.step_frequency_hz, rel=0.12)
    # step length = speed / frequency, in the paper-like 0.6-0.75 m band at 1.2 m/s
    left_x = feet[cruise, 0, 0]
    landings = np.unique(np.round(left_x[np.r_[True, np.abs(np.diff(left_x)) < 1e-12]], 6))
    stride = np.median(np.diff(landings)[np.diff(landings) > 0.3])
    assert stride / 2 == pytest.approx(1.2 / model.params.step_frequency_hz, rel=0.1)
    assert 0.55 < stride / 2 < 0.75
    # at the end the person stands with both feet under the hips
    end = states[-1]
    assert end.state is HumanState.STANDING and end.speed_mps == 0.0
    assert abs(feet[-1, 0, 0] - 12.0) < 0.05 and abs(feet[-1, 1, 0] - 12.0) < 0.05


def test_walk_turns_smoothly_through_waypoints():
    spec = PersonSpec("p", Pose2D(0.0, 0.0, 0.0), (Walk(((4.0, 0.0), (4.0, 4.0))),), speed_mps=1.0)
    states = run(make_person(spec, {}), spec.start, 600)
    yaws = np.unwrap([s.yaw_rad for s in states])
    assert np.max(np.abs(np.diff(yaws))) <= CFG.max_turn_rate_radps * DT + 1e-9
    assert math.hypot(states[-1].x_m - 4.0, states[-1].y_m - 4.0) < 0.05
    speeds = np.array([s.speed_mps for s in states])
    assert np.max(np.abs(np.diff(speeds))) <= CFG.accel_mps2 * DT + 1e-9


def test_a_fast_walker_who_overshoots_a_sharp_last_turn_still_arrives():
    # 1.36 m/s into a last waypoint 0.4 m away at 60 deg off the heading: the person overshoots,
    # and must then step onto the point rather than circle it (the turning circle shrinks with d)
    spec = PersonSpec("p", Pose2D(6.7, 2.68, 0.0), (Walk(((10.21, 1.98), (10.05, 1.575))),), speed_mps=1.36)
    states = run(make_person(spec, {}), spec.start, int(12.0 / DT))
    arrived = [i for i, st in enumerate(states) if st.task > 0]
    assert arrived, "the person never reached the last waypoint"
    assert arrived[0] * DT < 6.0
    assert math.hypot(states[-1].x_m - 10.05, states[-1].y_m - 1.575) < 0.05


def chair() -> Seat:
    return Seat("c", SeatKind.CHAIR, Pose2D(3.0, 2.0, -math.pi / 2), backrest_height_m=0.85)


def test_sitting_ends_with_legs_in_front_of_the_seat_and_torso_on_it():
    seat = chair()
    spec = PersonSpec("p", Pose2D(0.0, 0.0, 0.0), (Walk(((2.0, 0.5),)), Sit("c")), speed_mps=1.0)
    model = make_person(spec, {"c": seat})
    states = run(model, spec.start, 800)
    seq = [s.state for s in states]
    first_sit = seq.index(HumanState.SITTING)
    assert HumanState.WALKING in seq[:first_sit] and HumanState.STANDING in seq[:first_sit]
    assert all(x is HumanState.SITTING for x in seq[first_sit:])
    end = states[-1]
    hips = seat.sitting_pose()
    assert end.pose.distance_to(hips) < 1e-9
    assert abs(end.yaw_rad - hips.yaw_rad) < 1e-6
    assert end.seat_id == "c"
    # the torso reached the seat at the moment the state became SITTING
    assert states[first_sit].pose.distance_to(hips) < 1e-9
    assert states[first_sit - 1].pose.distance_to(hips) > 1e-4
    # lowering takes sit_down_s: the torso moves back over that long with the feet planted
    feet = np.array([s.gait.feet for s in states])
    lowering = [i for i in range(first_sit) if states[i].seated_fraction > 0.0]
    assert len(lowering) * DT == pytest.approx(CFG.sit_down_s, abs=2 * DT)
    assert np.ptp(feet[lowering[0] : first_sit + 1], axis=0).max() < 1e-12
    # legs in front of the seat's front edge (seat frame x forward)
    local = seat.pose.inverse().transform_points(feet[-1])
    assert np.all(local[:, 0] > seat.depth_m / 2.0 + model.params.leg_radius_m)
    assert np.all(np.abs(local[:, 1]) < seat.width_m / 2.0)


def test_heights_shin_sees_legs_waist_sees_seated_torso_not_the_chair():
    seat = chair()
    spec = PersonSpec("p", Pose2D(0.0, 0.0, 0.0), (Walk(((2.0, 0.5),)), Sit("c")), speed_mps=1.0)
    model = make_person(spec, {"c": seat})
    states = run(model, spec.start, 800)
    geo = PeopleGeometry.of((model,))
    for s in (states[10], states[-1]):
        ob = geo.obstacles((s,))
        assert np.all((ob.circle_z_m[:, 0] <= 0.30) & (ob.circle_z_m[:, 1] >= 0.30))
        assert np.all(ob.circle_z_m[:, 1] < 0.95)
        assert np.all((ob.segment_z_m[:, 0] <= 0.95) & (ob.segment_z_m[:, 1] >= 0.95))
        assert np.all(ob.segment_z_m[:, 0] > 0.30)
    ch = seat_obstacles(seat)
    assert np.all(ch.circle_z_m[:, 1] >= 0.30)  # chair legs at shin height
    assert not np.any((ch.segment_z_m[:, 0] <= 0.95) & (ch.segment_z_m[:, 1] >= 0.95))  # 0.85 m backrest
    tall = seat_obstacles(Seat("t", SeatKind.CHAIR, seat.pose, backrest_height_m=1.1))
    assert np.any((tall.segment_z_m[:, 0] <= 0.95) & (tall.segment_z_m[:, 1] >= 0.95))


def test_stand_up_then_walk_on():
    seat = chair()
    script = (Sit("c", duration_s=1.0), StandUp(), Walk(((0.0, 0.0),)))
    spec = PersonSpec("p", Pose2D(1.0, 1.0, 0.0), script, speed_mps=1.0)
    states = run(make_person(spec, {"c": seat}), spec.start, 1200)
    seq = [s.state for s in states]
    i_sit = seq.index(HumanState.SITTING)
    i_up = i_sit + seq[i_sit:].index(HumanState.STANDING)
    assert HumanState.WALKING in seq[i_up:]
    assert (i_up - i_sit) * DT == pytest.approx(1.0, abs=2 * DT)
    assert math.hypot(states[-1].x_m, states[-1].y_m) < 0.05


def test_variation_is_drawn_per_person_from_the_seed():
    sc = load_scenario(resolve_scenario("scenario2"))
    speeds = set()
    for seed in range(6):
        env = SimEnv(sc)
        env.reset(seed)
        p = env._models[0].params
        assert 0.8 <= p.speed_mps <= 1.4 and 0.05 <= p.leg_radius_m <= 0.07
        assert 1.8 <= p.step_frequency_hz <= 2.0 and 0.9 <= p.body_scale <= 1.1
        speeds.add(round(p.speed_mps, 6))
    assert len(speeds) == 6


def test_pedestrian_replay_follows_the_recording():
    obsmat = data_dir() / "pedestrians" / "eth" / "obsmat.txt"
    if not obsmat.exists():
        pytest.skip(f"pedestrian data not found at {obsmat} (set ATTENDANT_DATA)")
    rows = load_obsmat(obsmat)
    pid = int(rows[0, 1])
    mine = rows[rows[:, 1] == pid]
    transform = Pose2D(1.0, 2.0, 0.5)
    path = pedestrian_path(rows, pid, transform, 0.0, DT, obsmat)
    expected = transform.transform_points(mine[:, [2, 4]])
    frame_step = np.diff(np.unique(rows[:, 0])).min()
    for k in range(len(mine) - 1):
        t = (mine[k, 0] - mine[0, 0]) / frame_step * ANNOTATION_PERIOD_S
        i = round(t / DT)
        assert np.linalg.norm(path[i] - expected[k]) < 1e-6
    speed = np.linalg.norm(np.diff(path, axis=0), axis=1) / DT
    recorded = np.hypot(mine[:, 5], mine[:, 7])
    assert np.median(speed) == pytest.approx(np.median(recorded), rel=0.15)


def _fitting_pedestrian(rows: np.ndarray) -> tuple[int, Pose2D]:
    """A pedestrian whose track, turned to run along +x from (1.5, 2.5), stays inside the corridor."""
    for pid in np.unique(rows[:, 1]).astype(int):
        xy = rows[rows[:, 1] == pid][:, [2, 4]]
        if xy.shape[0] < 8:
            continue
        heading = math.atan2(xy[-1, 1] - xy[0, 1], xy[-1, 0] - xy[0, 0])
        turn = Pose2D(0.0, 0.0, -heading)
        local = turn.transform_points(xy - xy[0])
        if local[:, 0].min() > -0.5 and local[:, 0].max() < 12.0 and np.abs(local[:, 1]).max() < 1.2:
            start = turn.transform_points(xy[:1])[0]
            return int(pid), Pose2D(1.5 - start[0], 2.5 - start[1], -heading)
    raise AssertionError("no pedestrian track fits the corridor")


def _replay_scenario(tmp_path: Path, obsmat: Path, pid: int, tf: Pose2D) -> Path:
    src = Path(resolve_scenario("scenario1"))
    text = src.read_text().replace("map: corridor.yaml", f"map: {src.parent / 'corridor.yaml'}")
    text += (
        "others:\n"
        + f"  - id: walker\n    pedestrian: {{file: {obsmat}, id: {pid}, "
        + f"transform: {{x_m: {tf.x_m}, y_m: {tf.y_m}, yaw_deg: {math.degrees(tf.yaw_rad)}}}}}\n"
    )
    path = tmp_path / "replay.yaml"
    path.write_text(text)
    return path


def test_replayed_pedestrian_in_an_episode_walks_with_legs(tmp_path):
    obsmat = data_dir() / "pedestrians" / "zara01" / "obsmat.txt"
    if not obsmat.exists():
        pytest.skip(f"pedestrian data not found at {obsmat} (set ATTENDANT_DATA)")
    pid, tf = _fitting_pedestrian(load_obsmat(obsmat))
    env = SimEnv(load_scenario(_replay_scenario(tmp_path, obsmat, pid, tf)))
    env.reset(0)
    truth = None
    for _ in range(80):
        _, truth = env.step(Twist2D())
    assert truth is not None
    walker = truth.person("walker")
    assert walker.state in (HumanState.WALKING, HumanState.STANDING)
    assert walker.pose.x_m > 1.5
    assert walker.legs_xy_m.shape == (2, 2)
    assert np.linalg.norm(walker.legs_xy_m.mean(axis=0) - [walker.pose.x_m, walker.pose.y_m]) < 0.6


def test_replayed_pedestrian_through_a_wall_is_rejected(tmp_path):
    obsmat = data_dir() / "pedestrians" / "zara01" / "obsmat.txt"
    if not obsmat.exists():
        pytest.skip(f"pedestrian data not found at {obsmat} (set ATTENDANT_DATA)")
    pid, tf = _fitting_pedestrian(load_obsmat(obsmat))
    sideways = Pose2D(tf.x_m, tf.y_m, tf.yaw_rad + math.pi / 2)  # turned: the track no longer fits the corridor
    with pytest.raises(InputFileError, match=r"others\[0\]\.pedestrian\.transform.*enters an obstacle"):
        SimEnv(load_scenario(_replay_scenario(tmp_path, obsmat, pid, sideways)))


def test_step_length_and_frequency_grow_with_speed():
    lengths, freqs = [], []
    for speed in (0.8, 1.4):
        spec = PersonSpec("p", Pose2D(0.0, 0.0, 0.0), (Walk(((30.0, 0.0),)),), speed_mps=speed)
        model = make_person(spec, {}, seed=5)
        states = run(model, spec.start, 400)
        feet = np.array([s.gait.feet for s in states])[200:, 0, 0]
        planted = feet[np.r_[True, np.abs(np.diff(feet)) < 1e-12]]
        landings = np.unique(np.round(planted, 6))
        stride = np.median(np.diff(landings)[np.diff(landings) > 0.2])
        lengths.append(stride / 2)
        freqs.append(model.gait.frequency_hz(speed))
        assert stride / 2 == pytest.approx(speed / freqs[-1], rel=0.1)
    assert lengths[0] < lengths[1] and freqs[0] < freqs[1]
    assert 0.45 < lengths[0] < 0.6 and 0.6 < lengths[1] < 0.78


def test_scans_of_a_seated_person_legs_in_front_at_shin_torso_on_the_seat_at_waist():
    import dataclasses

    sc = load_scenario(resolve_scenario("scenario1"))
    sc = dataclasses.replace(sc, robot_start=Pose2D(9.0, 2.2, math.pi / 2))  # facing the chair
    env = SimEnv(sc)
    env.reset(0)
    truth = None
    for _ in range(600):
        obs, truth = env.step(Twist2D())
    assert truth is not None and truth.target.state is HumanState.SITTING
    seat = sc.seats[0]
    hips = seat.sitting_pose()

    def points(frame_id: str) -> np.ndarray:
        scan = next(s for s in obs.scans if s.frame_id == frame_id)
        assert scan.mount is not None
        world = truth.robot.compose(scan.mount).transform_points(scan.points_xy())
        return seat.pose.inverse().transform_points(world)  # seat frame: x toward the seat's front

    def across_seat(p: np.ndarray) -> np.ndarray:
        return p[np.abs(p[:, 1]) < seat.width_m / 2.0 - 0.03]

    shin, waist = across_seat(points("front_shin")), across_seat(points("front_waist"))
    # shin height: the nearest returns across the seat are the shins, in front of the seat
    assert shin[:, 0].max() > seat.depth_m / 2.0 + 0.1
    legs_local = seat.pose.inverse().transform_points(truth.target.legs_xy_m)
    for leg in legs_local:
        d = np.hypot(shin[:, 0] - leg[0], shin[:, 1] - leg[1])
        assert d.min() < 0.07 + 0.03  # on the leg's surface (radius <= 7 cm, noise)
    # waist height: the torso front, within the seat footprint, about a torso half-depth ahead of the hips
    hips_local = seat.pose.inverse().transform_points(np.array([[hips.x_m, hips.y_m]]))[0]
    front = waist[:, 0].max()
    assert abs(front - hips_local[0] - env._models[0].params.torso_half_depth_m) < 0.03
    assert front < seat.depth_m / 2.0
