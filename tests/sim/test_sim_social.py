"""Robot-aware people: they keep their distance from the robot, each other and the walls."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from attendant.sim.body import sample_params, torso_outline
from attendant.sim.config import HumanConfig
from attendant.sim.env import SimEnv
from attendant.sim.humans import PersonModel, Surroundings, initial_state, step_person
from attendant.sim.social import Neighbours, SocialConfig, arrival_fade, social_velocity
from attendant.sim.tasks import plan_tasks
from attendant.types import Pose2D, Twist2D
from attendant.world.scenario import PersonSpec, Walk, load_scenario, resolve_scenario

DT = 0.025
CFG = HumanConfig()
ROBOT_RADIUS_M = 0.3


def walker(goal_x_m: float, aware: bool, start: Pose2D, person_id: str = "p") -> PersonModel:
    spec = PersonSpec(person_id, start, (Walk(((goal_x_m, start.y_m),)),), speed_mps=1.2)
    params = sample_params(spec, CFG, np.random.default_rng(0))
    return PersonModel(
        person_id,
        True,
        params,
        plan_tasks(spec.script, {}, params, CFG),
        torso_outline(params.torso_half_width_m, params.torso_half_depth_m, CFG.torso_vertices),
        aware=aware,
    )


def robot_at(x_m: float, y_m: float) -> Neighbours:
    reach = ROBOT_RADIUS_M + CFG.social.robot_comfort_m
    return Neighbours(np.array([[x_m, y_m]]), np.zeros((1, 2)), np.array([reach]))


def closest_approach_to_robot(aware: bool) -> tuple[float, float]:
    """A person walks 8 m along y = 0 past a robot standing on their line at x = 4: closest centres, final x."""
    model = walker(8.0, aware, Pose2D(0.0, 0.0, 0.0))
    s = initial_state(model, Pose2D(0.0, 0.0, 0.0))
    around = Surroundings(robot_at(4.0, 0.0), None)
    closest = math.inf
    for _ in range(int(12.0 / DT)):
        s = step_person(model, s, CFG, DT, around)
        closest = min(closest, math.hypot(s.x_m - 4.0, s.y_m))
    return closest, s.x_m


def test_a_robot_aware_person_walks_round_a_robot_in_their_way() -> None:
    aware, end_aware = closest_approach_to_robot(True)
    blind, _ = closest_approach_to_robot(False)
    assert blind < 0.05  # straight through the robot's centre
    # the robot's footprint + the torso: contact at about 0.53 m; the aware walker keeps clear of it
    assert aware > ROBOT_RADIUS_M + 0.3
    assert end_aware == pytest.approx(8.0, abs=0.05)  # and still gets where they were going


def test_a_blind_person_ignores_the_surroundings_given() -> None:
    model = walker(8.0, False, Pose2D(0.0, 0.0, 0.0))
    s0 = initial_state(model, Pose2D(0.0, 0.0, 0.0))
    with_around = step_person(model, s0, CFG, DT, Surroundings(robot_at(0.6, 0.0), None))
    without = step_person(model, s0, CFG, DT)
    assert (with_around.x_m, with_around.y_m, with_around.yaw_rad) == (without.x_m, without.y_m, without.yaw_rad)


def test_two_aware_people_walking_at_each_other_pass_without_touching() -> None:
    a = walker(8.0, True, Pose2D(0.0, 0.0, 0.0), "a")
    b = walker(0.0, True, Pose2D(8.0, 0.05, math.pi), "b")
    sa, sb = initial_state(a, Pose2D(0.0, 0.0, 0.0)), initial_state(b, Pose2D(8.0, 0.05, math.pi))
    closest = math.inf
    for _ in range(int(12.0 / DT)):
        reach_a = a.params.torso_half_width_m + CFG.social.person_comfort_m
        reach_b = b.params.torso_half_width_m + CFG.social.person_comfort_m
        na = Neighbours(np.array([[sb.x_m, sb.y_m]]), np.array([sb.velocity_xy_mps]), np.array([reach_b]))
        nb = Neighbours(np.array([[sa.x_m, sa.y_m]]), np.array([sa.velocity_xy_mps]), np.array([reach_a]))
        sa, sb = (
            step_person(a, sa, CFG, DT, Surroundings(na, None)),
            step_person(b, sb, CFG, DT, Surroundings(nb, None)),
        )
        closest = min(closest, math.hypot(sa.x_m - sb.x_m, sa.y_m - sb.y_m))
    touching = a.params.torso_half_width_m + b.params.torso_half_width_m
    assert closest > touching + 0.1
    assert sa.x_m == pytest.approx(8.0, abs=0.1) and sb.x_m == pytest.approx(0.0, abs=0.1)


def test_the_walls_push_back() -> None:
    """A wall at y = 0.4 (clearance 0.4 - y): the wanted velocity turns away from it, never into it."""
    cfg = SocialConfig()

    def clearance(x_m: float, y_m: float) -> float:
        return max(0.4 - y_m, 0.0)

    vx, vy = social_velocity(0.0, 0.15, 0.0, (1.0, 0.0), (1.0, 0.0), 0.2, robot_at(50.0, 50.0), clearance, cfg)
    assert vy < -0.05 and vx > 0.0
    far = social_velocity(0.0, -3.0, 0.0, (1.0, 0.0), (1.0, 0.0), 0.2, robot_at(50.0, 50.0), clearance, cfg)
    assert far == pytest.approx((1.0, 0.0))


def test_the_wanted_speed_never_exceeds_the_preferred_one() -> None:
    cfg = SocialConfig()
    behind = Neighbours(np.array([[-0.5, 0.0]]), np.array([[1.5, 0.0]]), np.array([0.8]))
    vx, vy = social_velocity(0.0, 0.0, 0.0, (1.0, 0.0), (1.0, 0.0), 0.2, behind, None, cfg)
    assert math.hypot(vx, vy) <= 1.0 + 1e-12
    assert social_velocity(0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0), 0.2, behind, None, cfg) == (0.0, 0.0)


@pytest.mark.parametrize(
    "field, value",
    [("strength_mps2", 0.0), ("range_m", math.nan), ("anisotropy", 1.5), ("robot_comfort_m", -0.1)],
)
def test_bad_constants_are_refused(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        SocialConfig(**{field: value})


def test_an_aware_target_steps_round_a_robot_parked_on_their_path_in_the_simulator() -> None:
    """Scenario 1's target walks the corridor; the robot waits on their line 3 m ahead of them."""
    base = load_scenario(resolve_scenario("scenario1"))
    target = base.target
    ahead = target.start.compose(Pose2D(3.0, 0.0, math.pi))
    closest = {}
    for aware in (False, True):
        scenario = dataclasses.replace(base, target=dataclasses.replace(target, aware=aware), robot_start=ahead)
        env = SimEnv(scenario)
        env.reset(0)
        gap = math.inf
        for _ in range(int(8.0 / env.dt_s)):
            _, truth = env.step(Twist2D())
            gap = min(gap, truth.robot.distance_to(truth.target.pose))
        closest[aware] = gap
    assert closest[False] < 0.45  # a robot-blind target walks into the robot
    assert closest[True] > 0.65  # a robot-aware one keeps its distance


def test_an_aware_walker_steps_onto_the_end_of_their_walk_beside_a_robot_standing_by() -> None:
    """The walk ends 0.95 m from a standing robot, just beyond the comfort distance: they get there."""
    goal = 4.0
    model = walker(goal, True, Pose2D(0.0, 0.0, 0.0))
    around = Surroundings(robot_at(goal + 0.55, 0.78), None)  # 0.95 m from the end, ahead and to the left
    ended = {}
    for fade in (0.0, CFG.social.arrival_fade_m):
        cfg = dataclasses.replace(CFG, social=dataclasses.replace(CFG.social, arrival_fade_m=fade))
        s = initial_state(model, Pose2D(0.0, 0.0, 0.0))
        for _ in range(int(10.0 / DT)):
            s = step_person(model, s, cfg, DT, around)
        ended[fade] = (math.hypot(s.x_m - goal, s.y_m), s.task)
    stuck_gap, stuck_task = ended[0.0]
    gap, task = ended[CFG.social.arrival_fade_m]
    assert gap < 0.02 and task > 0  # with the push fading near the end: there, and the walk done
    assert stuck_gap > 0.05 and stuck_task == 0  # the full push held them off the spot, the walk never done


def test_the_push_fades_linearly_near_the_end_only() -> None:
    cfg = SocialConfig(arrival_fade_m=0.6)
    assert arrival_fade(0.0, cfg) == 0.0
    assert arrival_fade(0.3, cfg) == pytest.approx(0.5)
    assert arrival_fade(2.0, cfg) == 1.0
    assert arrival_fade(0.1, SocialConfig(arrival_fade_m=0.0)) == 1.0
