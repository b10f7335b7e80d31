"""IR-SIM replaying the simulator benchmark's recorded episode: its worlds, frames and scans.

Every step sets the robot and each person's legs and torso to where our simulator had
them, and switches off (``unobstructed``) each person's obstacle while its height
interval misses the world's scanners; then the world steps, its lidars casting rays.
"""

from __future__ import annotations

import contextlib
import importlib.util
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from attendant.evaluation.sim.episode import Frame, Recording
from attendant.evaluation.sim.irsim_scene import irsim_world_doc, sees
from attendant.sim.config import ScannerConfig, SimConfig
from attendant.types import FloatArray
from attendant.world.scenario import Scenario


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


def _import_irsim() -> Any:
    """Import IR-SIM with matplotlib's headless backend, ``Agg``.

    IR-SIM's import calls ``matplotlib.use`` for TkAgg, then Qt5Agg, then Agg, and prints
    each failure ("Failed to use 'TkAgg' backend ...") on a machine without a display. It
    draws nothing here (``display=False``), so every backend it asks for during its import
    is answered with ``Agg``, selected first; its other console output goes to stderr.
    """
    import matplotlib

    use = matplotlib.use
    use("Agg")

    def headless(backend: str, force: bool = True) -> None:
        use("Agg", force=force)

    matplotlib.use = headless  # only while IR-SIM is imported
    try:
        with contextlib.redirect_stdout(sys.stderr):
            import irsim
    finally:
        matplotlib.use = use
    return irsim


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
    irsim = _import_irsim()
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
    legs_seen = sees(frame.legs_z_m, world.heights) if world.heights is not None else None
    torso_seen = sees(frame.torso_z_m, world.heights) if world.heights is not None else None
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
