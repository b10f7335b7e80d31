"""Speed benchmark of a simulator step against IR-SIM doing the same ray casting.

The scene is a shipped scenario file (``scenario2`` by default), loaded at run time: its
map, seats and people, the robot following the target with :class:`GroundTruthFollower`.
IR-SIM (``ir-sim`` on PyPI, an optional peer) gets, built from the same scenario and from
an untimed recording of the same episode (same seed, so the same states):

- the map as the same boundary line segments our ray caster uses (``map_as="lines"``,
  ``linestring`` obstacles) or as the occupied cells merged into rectangles
  (``"rectangles"``), the two equivalent forms, the faster of which is the headline; or as
  its occupancy-image ``obstacle_map`` (``"image"``, another mode);
- the seats' legs as circles, their boards and backrests as polygons;
- each person's two legs (circles) and torso (their 24-gon), moved every step to where
  our simulator had them (IR-SIM's ``step_mode: external``: the caller sets the states);
- the robot with the same rig (one ``lidar2d`` per scanner, at its mount, 1081 beams,
  270 deg, 30 m, 0.01 m noise).

IR-SIM has no heights: every lidar sees every obstacle. Like for like (``split=True``)
there is one IR-SIM world per scanner height, holding the
lidars at that height and the obstacles visible there (legs and chair legs at the
shin, torsos at the waist, as ours), each obstacle switched off (``unobstructed``) while
its height interval misses the scanners; a step is both worlds' steps. One world with
every lidar seeing everything is timed as well, under its own key.
"""

from __future__ import annotations

import contextlib
import importlib.util
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from PIL import Image

from attendant.sim.config import ScannerConfig, SimConfig
from attendant.sim.env import SimEnv
from attendant.sim.gt_follower import FollowerConfig, GroundTruthFollower
from attendant.sim.lidar import grid_boundary_segments
from attendant.sim.shapes import Obstacles, seat_obstacles, walls
from attendant.types import FloatArray, Pose2D
from attendant.world.scenario import Scenario, load_scenario, resolve_scenario

DEFAULT_SCENARIO = "scenario2"
"""The shipped scenario the benchmark runs unless told otherwise."""

WARMUP_STEPS = 20
"""Untimed steps before timing (first calls pay for caches and lazy imports)."""

IRSIM_NOISE_STD_M = 0.01
"""Range noise IR-SIM's lidars add (m): our scanners' default sigma."""


def bench_scenario(name_or_path: str = DEFAULT_SCENARIO) -> Scenario:
    """The scenario file ``name_or_path`` (a shipped name or a path), loaded as it is."""
    return load_scenario(resolve_scenario(name_or_path))


def time_sim_steps(scenario: Scenario, steps: int, seed: int, config: SimConfig | None = None) -> FloatArray:
    """Wall and CPU time (ms) of each of ``steps`` calls of ``SimEnv.step`` ``(2, steps)``, robot following.

    ``WARMUP_STEPS`` untimed steps come first. CPU time is this process's (it excludes
    time spent waiting for the processor on a busy machine).
    """
    cfg = config if config is not None else SimConfig()
    env = SimEnv(scenario, cfg)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=cfg.robot))
    env.reset(seed)
    truth = env.truth()
    out = np.zeros((2, steps))
    for k in range(-WARMUP_STEPS, steps):
        cmd = follower.command(truth)
        t0, c0 = time.perf_counter(), time.process_time()
        _, truth = env.step(cmd)
        if k >= 0:
            out[:, k] = ((time.perf_counter() - t0) * 1e3, (time.process_time() - c0) * 1e3)
    return out


@dataclass(frozen=True)
class Frame:
    """One recorded step: the robot's pose and the people's obstacles as our simulator had them.

    Attributes:
        robot: robot pose (map frame).
        torso_pose: ``(P, 3)`` torso x, y (m) and yaw (rad).
        torso_z_m: ``(P, 2)`` the torso's height interval (m).
        legs_xy_m: ``(2P, 2)`` leg centres (m), left then right per person.
        legs_z_m: ``(2P, 2)`` the legs' height intervals (m).
    """

    robot: Pose2D
    torso_pose: FloatArray
    torso_z_m: FloatArray
    legs_xy_m: FloatArray
    legs_z_m: FloatArray


@dataclass(frozen=True)
class Recording:
    """An untimed episode: its frames, the people's torso outlines ``(P, V, 2)`` and leg radii ``(2P,)``."""

    frames: tuple[Frame, ...]
    torso_local_xy_m: FloatArray
    leg_radius_m: FloatArray


def record_episode(scenario: Scenario, steps: int, seed: int, config: SimConfig) -> Recording:
    """The states of the timed steps of :func:`time_sim_steps` (same seed, same policy), untimed."""
    env = SimEnv(scenario, config)
    follower = GroundTruthFollower(scenario, FollowerConfig(robot=config.robot))
    env.reset(seed)
    truth = env.truth()
    frames = []
    n_vert = 0
    for k in range(-WARMUP_STEPS, steps):
        _, truth = env.step(follower.command(truth))
        if k < 0:
            continue
        dyn = env._dynamic  # the people's obstacles this step, as the ray caster sees them
        n_vert = max(1, dyn.segment_z_m.shape[0] // max(1, len(truth.people)))
        frames.append(
            Frame(
                truth.robot,
                np.array([[p.pose.x_m, p.pose.y_m, p.pose.yaw_rad] for p in truth.people]).reshape(-1, 3),
                dyn.segment_z_m[::n_vert].copy(),
                dyn.circle_xy_m.copy(),
                dyn.circle_z_m.copy(),
            )
        )
    geometry = env._geometry
    return Recording(tuple(frames), geometry.torso_local_xy_m.copy(), geometry.leg_radius_m.copy())


def static_obstacles(scenario: Scenario) -> Obstacles:
    """The scenario's walls (exact cell outlines) and seats, as our ray caster has them."""
    grid = scenario.grid
    segments = grid_boundary_segments(grid.occupied, grid.resolution_m, (grid.origin.x_m, grid.origin.y_m))
    return Obstacles.concatenate([walls(segments)] + [seat_obstacles(s) for s in scenario.seats])


def occupied_rectangles(mask: NDArray[np.bool_], resolution_m: float, origin: Pose2D) -> list[FloatArray]:
    """The ``True`` cells of ``mask`` ``(H, W)`` as axis-aligned rectangles, each ``(4, 2)`` corners (m).

    Runs of cells along each row are merged with identical runs of the rows above.
    """
    rects: list[tuple[int, int, int, int]] = []  # (row0, row1, col0, col1), inclusive rows, exclusive col1
    open_runs: dict[tuple[int, int], int] = {}
    for iy in range(mask.shape[0] + 1):
        runs: set[tuple[int, int]] = set()
        if iy < mask.shape[0]:
            row = np.concatenate([[False], mask[iy], [False]]).astype(np.int8)
            d = np.diff(row)
            runs = set(zip(np.nonzero(d == 1)[0].tolist(), np.nonzero(d == -1)[0].tolist(), strict=True))
        for run in list(open_runs):
            if run not in runs:
                rects.append((open_runs.pop(run), iy - 1, run[0], run[1]))
        for run in runs:
            open_runs.setdefault(run, iy)
    out = []
    for r0, r1, c0, c1 in sorted(rects):
        x0, x1 = origin.x_m + c0 * resolution_m, origin.x_m + c1 * resolution_m
        y0, y1 = origin.y_m + r0 * resolution_m, origin.y_m + (r1 + 1) * resolution_m
        out.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
    return out


def _sees(z_m: FloatArray, heights: Sequence[float]) -> NDArray[np.bool_]:
    """Which obstacles with height intervals ``(K, 2)`` a scanner at one of ``heights`` (m) sees, ``(K,)``."""
    h = np.asarray(heights, dtype=np.float64)[None, :]
    return np.asarray(np.any((z_m[:, :1] <= h) & (h <= z_m[:, 1:]), axis=1))


def _static(vertices: list[list[float]] | None = None, **shape: Any) -> dict[str, Any]:
    """An IR-SIM obstacle entry that never moves by itself (its state is set from outside)."""
    if vertices is not None:
        shape["vertices"] = vertices
    return {"shape": shape, "state": [0.0, 0.0, 0.0], "kinematics": None}


def irsim_world_doc(
    scenario: Scenario,
    recording: Recording,
    scanners: Sequence[ScannerConfig],
    map_as: str,
    folder: Path,
    step_s: float,
    heights: Sequence[float] | None,
    noise: bool = True,
) -> dict[str, Any]:
    """An IR-SIM world (YAML document) for ``scenario`` with a robot carrying ``scanners``.

    ``map_as``: 'lines', 'rectangles' or 'image' (a PNG written to ``folder``).
    ``heights``: keep only the static obstacles a scanner at one of these heights (m) sees
    (None: all). The people's legs and torsos come last (two circles and a polygon per
    person, in the order of the recording); :func:`set_frame` moves them. ``noise``: the
    lidars add ``IRSIM_NOISE_STD_M`` of range noise (False: exact ranges).
    """
    grid = scenario.grid
    x0, x1, y0, y1 = grid.extent_m
    world: dict[str, Any] = {
        "height": float(y1 - y0),
        "width": float(x1 - x0),
        "offset": [float(x0), float(y0)],
        "step_time": step_s,
        "sample_time": step_s,
        "collision_mode": "unobstructed",
        "step_mode": "external",
    }
    static = static_obstacles(scenario)
    n_walls = grid_boundary_segments(grid.occupied, grid.resolution_m, (grid.origin.x_m, grid.origin.y_m)).shape[0]
    obstacles: list[dict[str, Any]] = []
    if map_as == "lines":
        obstacles += [
            _static([s[:2].tolist(), s[2:].tolist()], name="linestring") for s in static.segment_xy_m[:n_walls]
        ]
    elif map_as == "rectangles":
        rects = occupied_rectangles(grid.occupied, grid.resolution_m, grid.origin)
        obstacles += [_static(r.tolist(), name="polygon") for r in rects]
    elif map_as == "image":
        png = folder / "map.png"
        Image.fromarray(np.where(grid.occupied, 0, 255).astype(np.uint8)[::-1]).save(png)
        world["obstacle_map"] = str(png)
    else:
        raise ValueError(f"map_as must be 'lines', 'rectangles' or 'image', got {map_as!r}")
    seat_segments, seat_z = static.segment_xy_m[n_walls:], static.segment_z_m[n_walls:]
    polygon_visible = _sees(seat_z[::4], heights) if heights is not None else np.ones(seat_z.shape[0] // 4, bool)
    for k in np.flatnonzero(polygon_visible):
        obstacles.append(_static(seat_segments[4 * k : 4 * k + 4, :2].tolist(), name="polygon"))
    circle_visible = _sees(static.circle_z_m, heights) if heights is not None else np.ones(len(static.circle_z_m), bool)
    for c, r in zip(static.circle_xy_m[circle_visible], static.circle_radius_m[circle_visible], strict=True):
        obstacles.append(
            {
                "shape": {"name": "circle", "radius": float(r)},
                "state": [float(c[0]), float(c[1]), 0.0],
                "kinematics": None,
            }
        )
    for i, outline in enumerate(recording.torso_local_xy_m):
        obstacles.append(_static(name="circle", radius=float(recording.leg_radius_m[2 * i])))
        obstacles.append(_static(name="circle", radius=float(recording.leg_radius_m[2 * i + 1])))
        obstacles.append(_static(outline.tolist(), name="polygon"))
    start = scenario.robot_start
    robot = {
        "kinematics": {"name": "omni"},
        "shape": {"name": "circle", "radius": 0.3},
        "state": [start.x_m, start.y_m, start.yaw_rad],
        "sensors": [
            {
                "name": "lidar2d",
                "range_min": float(sc.laser.range_min_m),
                "range_max": float(sc.laser.range_max_m),
                "angle_range": float(sc.laser.fov_rad),
                "number": int(sc.laser.num_beams),
                "offset": [sc.mount.x_m, sc.mount.y_m, sc.mount.yaw_rad],
                "noise": noise,
                "std": IRSIM_NOISE_STD_M,
            }
            for sc in scanners
        ],
    }
    return {"world": world, "robot": [robot], "obstacle": obstacles}


@dataclass
class IrsimWorld:
    """One IR-SIM environment and what it needs to replay frames.

    Attributes:
        env: the IR-SIM environment.
        people: per person, its IR-SIM objects (left leg, right leg, torso).
        heights: the scanners' heights (m) in this world; None: every obstacle always seen.
    """

    env: Any
    people: list[tuple[Any, Any, Any]]
    heights: tuple[float, ...] | None


def make_irsim_world(
    scenario: Scenario,
    recording: Recording,
    scanners: Sequence[ScannerConfig],
    map_as: str,
    folder: Path,
    step_s: float,
    split: bool,
    noise: bool = True,
) -> IrsimWorld:
    """Build one IR-SIM world (see :func:`irsim_world_doc`); IR-SIM's console chatter goes to stderr."""
    with contextlib.redirect_stdout(sys.stderr):  # its import probes matplotlib backends on stdout
        import irsim

    heights = tuple(sorted({s.height_m for s in scanners})) if split else None
    doc = irsim_world_doc(scenario, recording, scanners, map_as, folder, step_s, heights, noise)
    path = folder / f"world_{map_as}_{'_'.join(s.name for s in scanners)}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with contextlib.redirect_stdout(sys.stderr):
        env = irsim.make(str(path), display=False, log_level="ERROR")
    parts = env.obstacle_list[-3 * recording.torso_local_xy_m.shape[0] :] if recording.torso_local_xy_m.size else []
    people = [(parts[3 * i], parts[3 * i + 1], parts[3 * i + 2]) for i in range(len(parts) // 3)]
    return IrsimWorld(env, people, heights)


def set_frame(world: IrsimWorld, frame: Frame) -> None:
    """Move the robot and every person's legs and torso of ``world`` to ``frame``; hide what its height misses."""
    r = frame.robot
    world.env.robot.set_state([r.x_m, r.y_m, r.yaw_rad])
    legs_seen = _sees(frame.legs_z_m, world.heights) if world.heights is not None else None
    torso_seen = _sees(frame.torso_z_m, world.heights) if world.heights is not None else None
    for i, (left, right, torso) in enumerate(world.people):
        for j, leg in enumerate((left, right)):
            x, y = frame.legs_xy_m[2 * i + j]
            leg.set_state([float(x), float(y), 0.0])
            if legs_seen is not None:
                leg.unobstructed = not bool(legs_seen[2 * i + j])
        torso.set_state(frame.torso_pose[i].tolist())
        if torso_seen is not None:
            torso.unobstructed = not bool(torso_seen[i])


def irsim_scans(world: IrsimWorld) -> list[FloatArray]:
    """The current ranges (m) of each lidar of ``world``'s robot (IR-SIM reads ``range_max`` for no hit)."""
    return [np.array(s.range_data, dtype=np.float64) for s in world.env.robot.sensors]


class IrsimReplay:
    """IR-SIM replaying a :class:`Recording`: one world, or one per scanner height (``split``)."""

    def __init__(
        self,
        scenario: Scenario,
        recording: Recording,
        config: SimConfig,
        map_as: str,
        split: bool,
        folder: Path,
        noise: bool = True,
    ) -> None:
        scanners = config.rig.scanners
        groups = [[s for s in scanners if s.height_m == h] for h in sorted({s.height_m for s in scanners})]
        self.worlds = [
            make_irsim_world(scenario, recording, g, map_as, folder, config.dt_s, split, noise)
            for g in (groups if split else [list(scanners)])
        ]
        self.recording = recording

    def step(self, k: int) -> None:
        """Set frame ``k`` (cycling through the recording) in every world and step each once."""
        frame = self.recording.frames[k % len(self.recording.frames)]
        for w in self.worlds:
            set_frame(w, frame)
            w.env.step()

    def time_steps(self, steps: int) -> FloatArray:
        """Wall and CPU time (ms) of ``steps`` replayed steps ``(2, steps)``, one untimed first.

        The frames are spread evenly over the recording, so that they sample the same
        stretch of the episode as our timed steps.
        """
        n = len(self.recording.frames)
        self.step(0)
        out = np.zeros((2, steps))
        for k in range(steps):
            frame = (k * n) // steps
            t0, c0 = time.perf_counter(), time.process_time()
            self.step(frame)
            out[:, k] = ((time.perf_counter() - t0) * 1e3, (time.process_time() - c0) * 1e3)
        return out

    def close(self) -> None:
        """End every IR-SIM environment."""
        with contextlib.redirect_stdout(sys.stderr):
            for w in self.worlds:
                w.env.end(0)


def irsim_available() -> bool:
    """Whether the optional peer ``irsim`` is importable."""
    return importlib.util.find_spec("irsim") is not None


def _ms(value: float | np.floating[Any]) -> float:
    """A duration (ms) rounded for the report."""
    return round(float(value), 4)


def _spread(medians: Sequence[float]) -> float:
    """``max / min - 1`` of per-repeat medians: 0.1 means the repeats differ by 10 %."""
    return round(max(medians) / min(medians) - 1.0, 4)


LIKE_FOR_LIKE_FORMS = ("lines", "rectangles")
"""The map forms equivalent to ours (the same occupied cells); the faster one is the headline."""

OTHER_MODES: dict[str, tuple[str, bool]] = {
    "irsim_one_world": ("lines", False),
    "irsim_image_map": ("image", True),
}
"""Other IR-SIM forms, timed once each: key prefix -> (map_as, one world per scanner height)."""


@contextlib.contextmanager
def single_threaded() -> Any:
    """BLAS limited to one thread while timing (IR-SIM's ray casts are matrix products; ours are not).

    On the shared 2-core machine, with a second BLAS thread IR-SIM took 48-75 ms of CPU and
    28-109 ms of wall time per step against 30-32 ms and 39-45 ms on one (docs/simulator.md).
    Without ``threadpoolctl`` nothing is limited.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def _timing(times: Sequence[FloatArray], sims: Sequence[FloatArray], prefix: str) -> dict[str, Any]:
    """Median, p95, CPU median, per-repeat medians, their spread and the speed-ups for one IR-SIM form.

    Speed-ups are over our pooled medians; per repeat (when both ran as often) over that repeat's.
    """
    both = np.concatenate(times, axis=1)
    sim = np.concatenate(sims, axis=1)
    out: dict[str, Any] = {
        f"{prefix}_step_ms_median": _ms(np.median(both[0])),
        f"{prefix}_step_ms_p95": _ms(np.percentile(both[0], 95)),
        f"{prefix}_step_cpu_ms_median": _ms(np.median(both[1])),
        f"{prefix}_step_ms_median_per_repeat": [_ms(np.median(t[0])) for t in times],
        f"{prefix}_repeat_spread": _spread([float(np.median(t[0])) for t in times]),
        f"speedup_vs_{prefix}": round(float(np.median(both[0]) / np.median(sim[0])), 2),
        f"speedup_vs_{prefix}_cpu": round(float(np.median(both[1]) / np.median(sim[1])), 2),
    }
    if len(times) == len(sims) > 1:
        out[f"speedup_vs_{prefix}_per_repeat"] = [
            round(float(np.median(t[0]) / np.median(m[0])), 2) for t, m in zip(times, sims, strict=True)
        ]
    return out


def run_benchmark(
    sim_steps: int,
    irsim_steps: int,
    seed: int,
    repeats: int = 3,
    other_steps: int = 40,
    scenario_name: str = DEFAULT_SCENARIO,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Time both simulators on the scenario; the figures as a JSON-ready dict.

    ``repeats`` rounds, each ``sim_steps`` of ours then ``irsim_steps`` of IR-SIM like for
    like with the map as lines and as rectangles, interleaved so that a change of machine
    load hits all; the faster map form is the headline (``irsim_step_*``, named by
    ``irsim_map_form``). The other IR-SIM forms get ``other_steps`` once each.
    ``*_ms_*``: wall time per step; ``*_cpu_ms_*``: this process's CPU time. BLAS runs on
    one thread throughout (:func:`single_threaded`).
    """
    say = progress if progress is not None else (lambda _msg: None)
    scenario = bench_scenario(scenario_name)
    cfg = SimConfig()
    beams = [s.laser.num_beams for s in cfg.rig.scanners]
    result: dict[str, Any] = {
        "scene": {
            "scenario": scenario.name,
            "scenario_file": str(scenario.source),
            "map": scenario.map_path.name,
            "map_cells": [scenario.grid.width, scenario.grid.height],
            "resolution_m": scenario.grid.resolution_m,
            "people": 1 + len(scenario.others),
            "seats": [s.seat_id for s in scenario.seats],
            "scanners": [s.name for s in cfg.rig.scanners],
            "beams_per_step": int(sum(beams)),
            "robot_policy": "ground-truth follower",
            "sim_steps_timed": sim_steps,
            "repeats": repeats,
        }
    }
    have_irsim = irsim_available()
    sims: list[FloatArray] = []
    irsim: dict[str, list[FloatArray]] = {form: [] for form in LIKE_FOR_LIKE_FORMS}
    with tempfile.TemporaryDirectory() as tmp, single_threaded():
        replays: dict[str, IrsimReplay] = {}
        recording = None
        if have_irsim:
            recording = record_episode(scenario, sim_steps, seed, cfg)
            replays = {f: IrsimReplay(scenario, recording, cfg, f, True, Path(tmp)) for f in LIKE_FOR_LIKE_FORMS}
        for r in range(repeats):
            say(f"repeat {r + 1}/{repeats}: this simulator, {sim_steps} steps")
            sims.append(time_sim_steps(scenario, sim_steps, seed, cfg))
            for form, replay in replays.items():
                say(f"repeat {r + 1}/{repeats}: IR-SIM like for like, map as {form}, {irsim_steps} steps")
                irsim[form].append(replay.time_steps(irsim_steps))
        for replay in replays.values():
            replay.close()
        sim = np.concatenate(sims, axis=1)
        result.update(
            {
                "sim_step_ms_median": _ms(np.median(sim[0])),
                "sim_step_ms_p95": _ms(np.percentile(sim[0], 95)),
                "sim_step_cpu_ms_median": _ms(np.median(sim[1])),
                "sim_step_ms_median_per_repeat": [_ms(np.median(s[0])) for s in sims],
                "sim_repeat_spread": _spread([float(np.median(s[0])) for s in sims]),
            }
        )
        if recording is None:
            result.update(
                {
                    "irsim_step_ms_median": None,
                    "speedup_vs_irsim": None,
                    "irsim_reason": "ir-sim is not installed (pip install ir-sim==2.12.0, the peers extra)",
                }
            )
            return result
        from importlib.metadata import version

        fastest = min(LIKE_FOR_LIKE_FORMS, key=lambda f: float(np.median(np.concatenate(irsim[f], axis=1)[0])))
        result.update(
            {
                "irsim_version": version("ir-sim"),
                "irsim_scene": (
                    "like for like (irsim_step_*): the map as the same boundary line segments as ours (linestrings) "
                    "or as its occupied cells merged into rectangles, whichever was faster (irsim_map_form; both "
                    "under irsim_lines_* and irsim_rectangles_*), the seats' legs (circles), boards and backrests "
                    "(polygons), each person's two legs (circles) and torso (24-gon) set every step to our recorded "
                    "episode (step_mode external), the same rig (one lidar2d per scanner, same mounts, 1081 beams, "
                    "270 deg, 0.01 m noise); IR-SIM has no heights, so one world per scanner height holds what "
                    "that height sees, and a step is both worlds' env.step(). IR-SIM does not move the people, "
                    "drive the robot, integrate odometry or compute clearances in its step (our step does)"
                ),
                "irsim_steps_timed": irsim_steps,
                "irsim_map_form": fastest,
            }
        )
        result.update(
            {
                k.replace(f"irsim_{fastest}", "irsim"): v
                for k, v in _timing(irsim[fastest], sims, f"irsim_{fastest}").items()
            }
        )
        for form in LIKE_FOR_LIKE_FORMS:
            result.update(_timing(irsim[form], sims, f"irsim_{form}"))
        for key, (map_as, split) in OTHER_MODES.items():
            say(f"IR-SIM {key}, {other_steps} steps")
            other = IrsimReplay(scenario, recording, cfg, map_as, split, Path(tmp))
            result.update(_timing([other.time_steps(other_steps)], sims, key))
            other.close()
        result["irsim_other_modes"] = {
            "irsim_one_world": "one world, all four lidars, every obstacle seen by every lidar (legs behind torsos)",
            "irsim_image_map": "one world per height, the map as IR-SIM's occupancy-image obstacle_map",
            "steps_timed": other_steps,
        }
    return result
