"""The closed loop in a thread: the simulator and the attendant, at real time or faster, obeying the controls.

Each cycle, in this order: read the controls (:class:`~attendant.serve.controls.Controls`);
while paused or finished, wait; apply an operator's target choice (a new
:class:`~attendant.tracking.lock.TargetLock` asked for that track, so the next tracker
update locks it by rule 1); run one attendant cycle on the newest scans and odometry; replace
its command by the screen's "go away" (:mod:`attendant.serve.retreat`) while that is asked
for, and by zero while the software stop holds (recorded once per stop as ``stop_obeyed``,
with the milliseconds since the request); step the simulator with that command; publish the
frame (:meth:`LoopRunner.latest`) and hand it to the hooks (the Foxglove view). While the stop
holds, the zero step comes first and the attendant's cycle on the same frame after it; a stop
asked for during a cycle is checked again before that cycle's step; and a stop wakes a paced
loop from its wait. A stop is therefore obeyed by the first simulator step after the request:
within one cycle.

``speed``: simulated seconds per wall second (1: real time); 0 runs as fast as the machine
can. The real-time factor over the last :data:`RTF_WINDOW_S` is in every frame.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable

from attendant.experiments.trial import sim_config_for
from attendant.serve.controls import Controls, ControlView
from attendant.serve.loop import RTF_WINDOW_S, LoopFrame, RealTimeFactor, go_away_command, retarget
from attendant.serve.retreat import RetreatConfig
from attendant.sim.env import GroundTruth, Observation, SimEnv
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
from attendant.system.pipeline import Attendant
from attendant.system.report import CycleReport
from attendant.types import Twist2D
from attendant.world.scenario import Scenario

__all__ = ["PHASES", "RTF_WINDOW_S", "LoopFrame", "LoopRunner"]

LOG = logging.getLogger("attendant.serve")

RESYNC_S = 0.5
"""A paced loop this far behind its schedule (s) starts a new schedule instead of hurrying."""

PHASES = ("starting", "running", "paused", "finished", "failed")
"""What :attr:`LoopRunner.phase` can say."""


class LoopRunner:
    """Runs the closed loop in a daemon thread (see the module docstring).

    Args:
        scenario: the world and its people.
        adaptive: the paper's "with" condition (False: follow only).
        controls: the requests it obeys.
        seed: the first trial's seed (each restart adds one).
        speed: simulated seconds per wall second (0: as fast as possible).
        repeat: start a new trial when one ends (else wait as ``finished``).
        retreat: the screen's "go away" parameters.
        attendant_config: the attendant's configuration (its ``adaptive`` is replaced).
    """

    def __init__(
        self,
        scenario: Scenario,
        adaptive: bool,
        controls: Controls,
        seed: int = 0,
        speed: float = 1.0,
        repeat: bool = False,
        retreat: RetreatConfig | None = None,
        attendant_config: AttendantConfig | None = None,
    ) -> None:
        if not (speed >= 0.0 and math.isfinite(speed)):
            raise ValueError(f"speed must be >= 0 (0: as fast as possible), got {speed}")
        self.scenario = scenario
        self.adaptive = adaptive
        self.controls = controls
        self.speed = speed
        self.repeat = repeat
        self.retreat = retreat or RetreatConfig()
        base = attendant_config or AttendantConfig()
        self.config = AttendantConfig(**{**base.__dict__, "adaptive": adaptive})
        self._seed = seed
        self._trial = -1
        self._hooks: list[Callable[[LoopFrame], None]] = []
        self._lock = threading.Lock()
        self._latest: LoopFrame | None = None
        self._phase = "starting"
        self._error = ""
        self._quit = threading.Event()
        self._thread = threading.Thread(target=self._run, name="attendant-loop", daemon=True)
        self._env: SimEnv | None = None
        self._attendant: Attendant | None = None
        self._obs: Observation | None = None
        self._steps_left = 0
        self._rates = RealTimeFactor()
        self._schedule: tuple[float, float] | None = None  # (wall_s, stamp_s) the pacing counts from

    # ---- what the web side reads

    @property
    def scanners(self) -> tuple[str, ...]:
        """The simulated rig's scanners, in the order of the frames' scans."""
        return tuple(s.name for s in sim_config_for(self.config).rig.scanners)

    @property
    def footprint_m(self) -> float:
        """The simulated robot's footprint radius (m)."""
        return sim_config_for(self.config).robot.footprint_radius_m

    @property
    def phase(self) -> str:
        """One of :data:`PHASES`."""
        with self._lock:
            return self._phase

    @property
    def error(self) -> str:
        """Why the loop failed ("" unless ``phase`` is ``failed``)."""
        with self._lock:
            return self._error

    def latest(self) -> LoopFrame | None:
        """The newest frame (None before the first cycle)."""
        with self._lock:
            return self._latest

    def add_hook(self, hook: Callable[[LoopFrame], None]) -> None:
        """Call ``hook`` with every frame, in the loop's thread (it must be quick; its errors are logged)."""
        self._hooks.append(hook)

    # ---- life cycle

    def start(self) -> None:
        """Start the thread (the first trial is built there: the numerical kernels may compile once)."""
        self._thread.start()

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the thread and wait for it up to ``timeout_s`` (s)."""
        self._quit.set()
        self.controls.wake()
        if self._thread.is_alive():
            self._thread.join(timeout_s)

    def wait_running(self, timeout_s: float) -> bool:
        """Wait until the first frame exists (or the loop failed); whether it runs."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.latest() is not None or self.phase == "failed":
                return self.phase != "failed"
            time.sleep(0.01)
        return False

    # ---- the loop

    def _set_phase(self, phase: str, error: str = "") -> None:
        with self._lock:
            self._phase, self._error = phase, error

    def _new_trial(self) -> None:
        self._trial += 1
        seed = self._seed + self._trial
        env = SimEnv(self.scenario, sim_config_for(self.config))
        self._obs = env.reset(seed)
        self._attendant = build_attendant(
            self.scenario.grid, self.scenario.seats, self.config, initial_pose=self.scenario.robot_start, seed=seed
        )
        self._env = env
        self._steps_left = round(self.scenario.duration_s / env.dt_s)
        self._schedule = None
        self._rates.clear()
        LOG.info("trial %d of %s (seed %d) started", self._trial, self.scenario.name, seed)

    def _run(self) -> None:
        try:
            self._new_trial()
            self._set_phase("running")
            while not self._quit.is_set():
                self._once()
        except Exception as exc:  # the loop reports what broke it; the server stays up
            LOG.exception("the closed loop stopped")
            self._set_phase("failed", f"{type(exc).__name__}: {exc}")

    def _once(self) -> None:
        view = self.controls.view()
        if view.restart:
            self.controls.consumed(restart=True)
            self.controls.record("restart", "loop", trial=self._trial + 1)
            self._new_trial()
            self._set_phase("running")
        if self.phase == "finished" or view.paused:
            if view.paused and self.phase == "running":
                self._set_phase("paused")
            self._schedule = None
            time.sleep(0.01)
            return
        if self.phase == "paused":
            self._set_phase("running")
        self._step(view)

    def _step(self, view: ControlView) -> None:
        env, attendant, obs = self._env, self._attendant, self._obs
        assert env is not None and attendant is not None and obs is not None
        if view.target_request is not None:
            self.controls.consumed(target=True)
            retarget(attendant, view.target_request, self.controls)
        if view.software_stop:  # the base gets zero first; the attendant then decides on the same frame as always
            new_obs, truth = self._step_stopped(env, obs.stamp_s)
            report = attendant.cycle(obs.scans, obs.odometry, obs.stamp_s)
            cmd, override = Twist2D(), "software stop"
        else:
            report = attendant.cycle(obs.scans, obs.odometry, obs.stamp_s)
            cmd, override = report.cmd, ""
            if view.go_away:
                cmd, override = self._go_away(report, cmd)
            if self.controls.view().software_stop:  # asked for during the cycle: obeyed by this step
                cmd, override = Twist2D(), "software stop"
                new_obs, truth = self._step_stopped(env, obs.stamp_s)
            else:
                new_obs, truth = env.step(cmd)
        self._obs = new_obs
        self._steps_left -= 1
        wall = time.time()
        frame = LoopFrame(wall, obs, truth, report, cmd, override, self._rtf(wall, truth.stamp_s), self._trial)
        with self._lock:
            self._latest = frame
        for hook in self._hooks:
            try:
                hook(frame)
            except Exception:  # a view must never stop the robot's loop
                LOG.exception("a frame hook failed")
        if self._steps_left <= 0:
            self.controls.record("finished", "loop", trial=self._trial, stamp_s=truth.stamp_s)
            if self.repeat:
                self._new_trial()
            else:
                self._set_phase("finished")
            return
        self._pace(truth.stamp_s)

    def _step_stopped(self, env: SimEnv, stamp_s: float) -> tuple[Observation, GroundTruth]:
        """Step the simulator with zero velocity for the software stop (recorded once per stop)."""
        out = env.step(Twist2D())
        self.controls.stop_obeyed(stamp_s)
        return out

    def _go_away(self, report: CycleReport, cmd: Twist2D) -> tuple[Twist2D, str]:
        """The screen's "go away" command instead of ``cmd``, until the person walks on."""
        return go_away_command(self.controls, self.scenario.grid, report, cmd, self.retreat)

    def _rtf(self, wall_s: float, stamp_s: float) -> float:
        return self._rates.add(wall_s, stamp_s)

    def _pace(self, stamp_s: float) -> None:
        if self.speed == 0.0:
            return
        now = time.monotonic()
        if self._schedule is None:
            self._schedule = (now, stamp_s)
            return
        w0, s0 = self._schedule
        due = w0 + (stamp_s - s0) / self.speed
        if due - now > 0.0:
            self.controls.sleep(due - now)  # a stop wakes it: the zero step need not wait for the schedule
        elif now - due > RESYNC_S:
            self._schedule = (now, stamp_s)
