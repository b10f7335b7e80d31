"""The simulation environment: ``reset(seed)`` / ``step(command)``.

One step (``dt_s``, 40 Hz by default) moves the robot under the commanded twist, moves
every person, and fires every scanner of the rig. Observations (scans, odometry) and
ground truth (true poses, each person's state, collisions) are returned separately.
Everything random comes from the seed given to :meth:`SimEnv.reset`, split into
independent streams for people, lasers and odometry: the same seed gives the same bytes.
Range noise and dropouts read a window, at a random offset each step, of pools of
``NOISE_POOL_SIZE`` standard-normal and uniform draws made at reset: every reading has
the configured distribution and the beams of a scan are independent, at a fraction of the
cost of fresh draws (windows of different steps may overlap, an unobservable correlation).

Collisions: the robot is a disc (``RobotConfig.footprint_radius_m``). A step that would
push it into a wall or a seat is not executed (the base stops dead, as on a bumper hit)
and the ground truth reports ``robot_collision``; people are scripted and do not yield,
so touching a person is reported but does not stop the motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from attendant.errors import InputFileError
from attendant.sim.body import PersonParams
from attendant.sim.clearance import point_circles_distance, point_polygons_distance, point_segments_distance
from attendant.sim.config import SimConfig
from attendant.sim.humans import (
    BodyState,
    PersonModel,
    Surroundings,
    draw_people,
    episode_streams,
    initial_state,
    step_person,
)
from attendant.sim.lidar import apply_sensor_model, cast_rays, grid_boundary_segments, make_beam_table
from attendant.sim.pedestrians import load_obsmat, pedestrian_path
from attendant.sim.robot import RobotState, draw_odometry_bias, noisy_increments, step_robot
from attendant.sim.shapes import Obstacles, PeopleGeometry, polygon_segments, seat_obstacles, walls
from attendant.sim.social import Neighbours
from attendant.types import FloatArray, HumanState, LaserScan, Odometry, Pose2D, Twist2D
from attendant.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot senses at ``stamp_s``: one scan per scanner (rig order) and odometry."""

    stamp_s: float
    scans: tuple[LaserScan, ...]
    odometry: Odometry


@dataclass(frozen=True, eq=False)
class PersonTruth:
    """A person's true state: torso pose and body yaw (map frame), velocity, state, legs ``(2, 2)``.

    ``seat_id`` names the seat while the person sits on it (state SITTING), else None.
    """

    person_id: str
    is_target: bool
    pose: Pose2D
    velocity_xy_mps: tuple[float, float]
    state: HumanState
    legs_xy_m: FloatArray
    seat_id: str | None


@dataclass(frozen=True, eq=False)
class GroundTruth:
    """The true world at ``stamp_s``.

    ``clearance_*_m``: distance (m) from the robot's footprint to the nearest wall or
    unknown cell, seat footprint, and person (legs or torso); negative means overlap.
    ``robot_collision``: the footprint touched something during the last step.
    """

    stamp_s: float
    robot: Pose2D
    people: tuple[PersonTruth, ...]
    robot_twist: Twist2D = field(default_factory=Twist2D)
    robot_collision: bool = False
    clearance_map_m: float = math.inf
    clearance_seats_m: float = math.inf
    clearance_people_m: float = math.inf

    def person(self, person_id: str) -> PersonTruth:
        """The person named ``person_id``; KeyError if absent."""
        for p in self.people:
            if p.person_id == person_id:
                return p
        raise KeyError(person_id)

    @property
    def target(self) -> PersonTruth:
        """The target person."""
        return next(p for p in self.people if p.is_target)


NOISE_POOL_SIZE = 2**20
"""Standard-normal and uniform draws made per episode; each scan reads a window at a random offset."""


class SimEnv:
    """The built-in simulator of a :class:`~attendant.world.scenario.Scenario`.

    Construction prepares the static scene and loads replayed pedestrian tracks (an
    unreadable track raises :class:`~attendant.errors.InputFileError`); call
    :meth:`reset` before :meth:`step`.
    """

    def __init__(self, scenario: Scenario, config: SimConfig | None = None) -> None:
        self.scenario = scenario
        self.config = config if config is not None else SimConfig()
        self.dt_s = self.config.dt_s
        grid = scenario.grid
        origin = (grid.origin.x_m, grid.origin.y_m)
        self._static = Obstacles.concatenate(
            [walls(grid_boundary_segments(grid.occupied, grid.resolution_m, origin))]
            + [seat_obstacles(s) for s in scenario.seats]
        )
        self._blocked_segments = grid_boundary_segments(grid.blocked, grid.resolution_m, origin)
        self._seat_edges = np.array([polygon_segments(s.corners_xy()[::-1]) for s in scenario.seats]).reshape(-1, 4, 4)
        self._seat_inner = np.array([min(s.width_m, s.depth_m) / 2.0 for s in scenario.seats])
        scanners = self.config.rig.scanners
        self._mounts = tuple(s.mount for s in scanners)
        self._heights = np.array([s.height_m for s in scanners])
        lasers = [s.laser for s in scanners]
        self._beams = make_beam_table(
            np.array([c.angle_min_rad for c in lasers]),
            np.array([c.angle_increment_rad for c in lasers]),
            np.array([c.num_beams for c in lasers]),
        )
        counts = self._beams.num_beams
        self._range_min = np.repeat([c.range_min_m for c in lasers], counts)
        self._range_max = np.repeat([c.range_max_m for c in lasers], counts)
        self._sigma = np.repeat([c.noise_sigma_m for c in lasers], counts)
        self._dropout = np.repeat([c.dropout_probability for c in lasers], counts)
        self._static_seg_vis = self._visible(self._static.segment_z_m)
        self._static_circ_vis = self._visible(self._static.circle_z_m)
        self._models: tuple[PersonModel, ...] = ()
        self._geometry = PeopleGeometry.of(())
        self._people: tuple[BodyState, ...] = ()
        self._dynamic = self._geometry.obstacles(())
        self._paths = self._replayed_paths()
        self._robot = RobotState(scenario.robot_start, Twist2D())
        self._odom_pose = Pose2D(0.0, 0.0, 0.0)
        self._odom_twist = Twist2D()
        self._odom_bias = np.zeros(3)
        self._laser_rng = np.random.default_rng(0)
        self._normal_pool = np.zeros(0, dtype=np.float32)
        self._uniform_pool = np.zeros(0, dtype=np.float32)
        self._odom_rng = np.random.default_rng(0)
        self._stamp_s = 0.0
        self._step_count = 0
        self._collision = False
        self._clearances = (math.inf, math.inf, math.inf)
        self._ready = False

    def _replayed_paths(self) -> dict[str, FloatArray]:
        """Each replayed pedestrian's path ``(T, 2)``; it must stay on the map, off occupied cells."""
        sc = self.scenario
        grid = sc.grid
        paths: dict[str, FloatArray] = {}
        named = [("target", sc.target)] + [(f"others[{i}]", p) for i, p in enumerate(sc.others)]
        for name, spec in named:
            ped = spec.pedestrian
            if ped is None:
                continue
            path = pedestrian_path(
                load_obsmat(ped.file), ped.pedestrian_id, ped.transform, ped.start_s, self.dt_s, ped.file
            )
            cells = grid.world_to_cell(path)
            bad = ~grid.inside(path)
            ok = ~bad
            bad[ok] = grid.occupied[cells[ok, 1], cells[ok, 0]]
            if bad.any():
                k = int(np.argmax(bad))
                raise InputFileError(
                    sc.source,
                    f"pedestrian {ped.pedestrian_id} of {ped.file.name}, mapped by this transform, leaves the map "
                    f"or enters an obstacle at ({path[k, 0]:.2f}, {path[k, 1]:.2f}) after {k * self.dt_s:.1f} s",
                    f"{name}.pedestrian.transform",
                )
            paths[spec.person_id] = path
        return paths

    def reset(self, seed: int) -> Observation:
        """Start an episode: people drawn and placed, robot at the scenario's start; the first scans."""
        people_seq, laser_seq, odom_seq = episode_streams(seed)
        people_rng = np.random.default_rng(people_seq)
        self._laser_rng = np.random.default_rng(laser_seq)
        pool = max(NOISE_POOL_SIZE, 4 * self._beams.total)
        self._normal_pool = self._laser_rng.standard_normal(pool, dtype=np.float32)
        self._uniform_pool = self._laser_rng.random(pool, dtype=np.float32)
        self._odom_rng = np.random.default_rng(odom_seq)
        sc = self.scenario
        specs = (sc.target, *sc.others)
        self._models = draw_people(specs, sc.seats, self.config.humans, people_rng, self._paths)
        self._people = tuple(initial_state(m, spec.start) for m, spec in zip(self._models, specs, strict=True))
        self._geometry = PeopleGeometry.of(self._models)
        self._dynamic = self._geometry.obstacles(self._people)
        self._robot = RobotState(sc.robot_start, Twist2D())
        self._odom_pose = Pose2D(0.0, 0.0, 0.0)
        self._odom_twist = Twist2D()
        self._odom_bias = draw_odometry_bias(self.config.odometry, self._odom_rng)
        self._stamp_s = 0.0
        self._step_count = 0
        self._collision = False
        self._ready = True
        self._clearances = self._clearances_at(self._robot.pose)
        return self._observe()

    def step(self, cmd: Twist2D) -> tuple[Observation, GroundTruth]:
        """Advance the world by ``dt_s`` with the robot commanded ``cmd`` (base frame)."""
        if not self._ready:
            raise RuntimeError("call reset(seed) before step()")
        dt = self.dt_s
        around = self._surroundings()
        self._people = tuple(
            step_person(m, s, self.config.humans, dt, around[i] if around else None)
            for i, (m, s) in enumerate(zip(self._models, self._people, strict=True))
        )
        self._dynamic = self._geometry.obstacles(self._people)
        before = self._robot
        moved = step_robot(before, cmd, self.config.robot, dt)
        clear = self._clearances_at(moved.pose)
        hit = min(clear[0], clear[1]) < 0.0
        if hit:
            moved = RobotState(before.pose, Twist2D())
            clear = self._clearances_at(moved.pose)
        self._robot = moved
        self._clearances = clear
        self._collision = hit or clear[2] < 0.0
        self._step_count += 1
        self._stamp_s = self._step_count * dt
        self._advance_odometry(before.pose, moved.pose)
        return self._observe(), self.truth()

    def _surroundings(self) -> list[Surroundings | None]:
        """What each robot-aware person keeps their distance from this step (empty: nobody is aware).

        The robot (its footprint plus ``robot_comfort_m``) and every other person (their torso's
        half width plus ``person_comfort_m``), at their current positions and velocities, and
        the map's walls.
        """
        if not any(m.aware for m in self._models):
            return []
        social = self.config.humans.social
        pose, twist = self._robot.pose, self._robot.twist
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        xy = np.array([[pose.x_m, pose.y_m]] + [[p.x_m, p.y_m] for p in self._people])
        vel = np.array(
            [[c * twist.vx_mps - s * twist.vy_mps, s * twist.vx_mps + c * twist.vy_mps]]
            + [list(p.velocity_xy_mps) for p in self._people]
        )
        reach = np.array(
            [self.config.robot.footprint_radius_m + social.robot_comfort_m]
            + [m.params.torso_half_width_m + social.person_comfort_m for m in self._models]
        )
        grid = self.scenario.grid

        def clearance(x_m: float, y_m: float) -> float:
            return float(grid.clearance_m(np.array([[x_m, y_m]]))[0])

        out: list[Surroundings | None] = []
        for i, model in enumerate(self._models):
            if not model.aware:
                out.append(None)
                continue
            keep = np.arange(xy.shape[0]) != i + 1
            out.append(Surroundings(Neighbours(xy[keep], vel[keep], reach[keep]), clearance))
        return out

    def _advance_odometry(self, before: Pose2D, after: Pose2D) -> None:
        d = before.inverse().compose(after)
        inc = noisy_increments(
            np.array([[d.x_m, d.y_m, d.yaw_rad]]),
            self._odom_bias,
            self.config.odometry,
            self._odom_rng.standard_normal((1, 3)),
        )[0]
        step = Pose2D(float(inc[0]), float(inc[1]), float(inc[2]))
        self._odom_pose = self._odom_pose.compose(step)
        self._odom_twist = Twist2D(step.x_m / self.dt_s, step.y_m / self.dt_s, step.yaw_rad / self.dt_s)

    def _clearances_at(self, pose: Pose2D) -> tuple[float, float, float]:
        """Clearance (m) of the footprint at ``pose`` to blocked map cells, seats and people (now)."""
        r = self.config.robot.footprint_radius_m
        x, y = pose.x_m, pose.y_m
        dyn = self._dynamic
        map_c = seat_c = people_c = math.inf
        if self._blocked_segments.shape[0]:
            grid = self.scenario.grid
            ix = math.floor((x - grid.origin.x_m) / grid.resolution_m)
            iy = math.floor((y - grid.origin.y_m) / grid.resolution_m)
            free = 0 <= ix < grid.width and 0 <= iy < grid.height and not grid.blocked[iy, ix]
            wall = float(point_segments_distance(x, y, self._blocked_segments).min())
            map_c = (wall if free else -wall) - r
        if self._seat_edges.shape[0]:
            seat_c = float(point_polygons_distance(x, y, self._seat_edges, self._seat_inner).min()) - r
        n_people = len(self._models)
        if n_people:
            torso_edges = dyn.segment_xy_m.reshape(n_people, -1, 4)
            torso_d = float(point_polygons_distance(x, y, torso_edges, self._geometry.torso_inner_m).min())
            legs_d = float(point_circles_distance(x, y, dyn.circle_xy_m, dyn.circle_radius_m).min())
            people_c = min(torso_d, legs_d) - r
        return map_c, seat_c, people_c

    def person_params(self, person_id: str) -> PersonParams:
        """The body and gait drawn for ``person_id`` this episode (after :meth:`reset`); KeyError if absent."""
        for model in self._models:
            if model.person_id == person_id:
                return model.params
        raise KeyError(person_id)

    def truth(self) -> GroundTruth:
        """The ground truth of the current state."""
        pose = self._robot.pose
        people = tuple(
            PersonTruth(
                person_id=m.person_id,
                is_target=m.is_target,
                pose=s.pose,
                velocity_xy_mps=s.velocity_xy_mps,
                state=s.state,
                legs_xy_m=np.array(s.gait.feet, dtype=np.float64),
                seat_id=s.seat_id,
            )
            for m, s in zip(self._models, self._people, strict=True)
        )
        return GroundTruth(
            stamp_s=self._stamp_s,
            robot=pose,
            people=people,
            robot_twist=self._robot.twist,
            robot_collision=self._collision,
            clearance_map_m=self._clearances[0],
            clearance_seats_m=self._clearances[1],
            clearance_people_m=self._clearances[2],
        )

    def _observe(self) -> Observation:
        robot = self._robot.pose
        scanner_poses = [robot.compose(m) for m in self._mounts]
        origins = np.array([[p.x_m, p.y_m] for p in scanner_poses])
        yaws = np.array([p.yaw_rad for p in scanner_poses])
        ranges = self._cast(origins, yaws)
        n = ranges.shape[0]
        i, j = self._laser_rng.integers(0, self._normal_pool.shape[0] - n + 1, size=2)
        readings = apply_sensor_model(
            ranges,
            self._range_min,
            self._range_max,
            self._sigma,
            self._dropout,
            self._normal_pool[i : i + n].astype(np.float64),
            self._uniform_pool[j : j + n].astype(np.float64),
        )
        scans = []
        for i, sc in enumerate(self.config.rig.scanners):
            lo = int(self._beams.offsets[i])
            scans.append(
                LaserScan(
                    stamp_s=self._stamp_s,
                    frame_id=sc.name,
                    angle_min_rad=sc.laser.angle_min_rad,
                    angle_increment_rad=sc.laser.angle_increment_rad,
                    range_min_m=sc.laser.range_min_m,
                    range_max_m=sc.laser.range_max_m,
                    ranges_m=readings[lo : lo + sc.laser.num_beams],
                    mount=sc.mount,
                    height_m=sc.height_m,
                )
            )
        odom = Odometry(self._stamp_s, self._odom_pose, self._odom_twist)
        return Observation(self._stamp_s, tuple(scans), odom)

    def _visible(self, z_m: FloatArray) -> NDArray[np.bool_]:
        """``(M, K)``: which scanner sees which of ``K`` obstacles with height intervals ``(K, 2)``."""
        h = self._heights[:, None]
        return np.asarray((z_m[None, :, 0] <= h) & (h <= z_m[None, :, 1]))

    def _cast(self, origins: FloatArray, yaws: FloatArray) -> FloatArray:
        """Exact ranges ``(B,)`` of every beam against the static scene and the people."""
        st, dyn = self._static, self._dynamic
        segments = np.concatenate([st.segment_xy_m, dyn.segment_xy_m])
        seg_vis = np.concatenate([self._static_seg_vis, self._visible(dyn.segment_z_m)], axis=1)
        centres = np.concatenate([st.circle_xy_m, dyn.circle_xy_m])
        radii = np.concatenate([st.circle_radius_m, dyn.circle_radius_m])
        circ_vis = np.concatenate([self._static_circ_vis, self._visible(dyn.circle_z_m)], axis=1)
        return cast_rays(segments, seg_vis, centres, radii, circ_vis, origins, yaws, self._beams)
