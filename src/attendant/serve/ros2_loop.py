"""The served loop beside the attendant's ROS 2 node: the node runs in a thread, the pages read its cycles.

:class:`NodeLoop` is a :class:`~attendant.serve.loop.ServedLoop` over an
:class:`~attendant.io.ros2.attendant_node.AttendantNode` on a DDS graph (the robot's, or the
simulator node's): the node subscribes to the scans, odometry, map and seats and publishes
``cmd_vel`` and the rest as ``attendant ros2 run`` does. Its stack is the attendant wrapped in
a :class:`ServedStack`, which, once per frame, in the node's thread:

1. applies the operator's target choice (:func:`~attendant.serve.loop.retarget`: a new target
   lock asked for that track, locked at this frame's tracker update);
2. runs the attendant's cycle on the frame;
3. replaces its command by the screen's "go away", by zero while paused (a robot cannot be
   frozen: it holds) and by zero while the software stop holds, checked again after the cycle
   (a stop asked for during the cycle is obeyed by the command answering it); the stop is
   recorded once as ``stop_obeyed`` with the milliseconds since the request;
4. makes the frame the pages and the Foxglove view read (:meth:`NodeLoop.latest`); the node
   then publishes the command.

Between frames the loop's thread spins the node for at most :data:`SPIN_S` at a time; after
each spin, a stop asked for and not yet obeyed makes the node publish zero on ``cmd_vel`` at
once (:meth:`~attendant.io.ros2.attendant_node.AttendantNode.stop_robot`), without waiting
for the next frame. A stop is therefore obeyed within one cycle: at most one spin
(:data:`SPIN_S`) or the attendant's cycle in progress after the request. The frames are handed
to the hooks after the spin, so the Foxglove view never delays a command.

The node's stack is built when the map arrives (from ``/map``, or at once from a scenario);
:meth:`NodeLoop.wait_world` waits for it, since the pages need the map. A ROS 2 graph has no
ground truth: the frames carry none.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from attendant.io.ros2.attendant_node import AttendantNode, AttendantNodeConfig
from attendant.io.ros2.attendant_stack import AttendantStack, node_stack
from attendant.io.ros2.node import NodeConfig
from attendant.io.ros2.stack import Attending, Localizing, Stack, StackFactory
from attendant.serve.controls import Controls
from attendant.serve.loop import LoopFrame, RealTimeFactor, Site, World, go_away_command, retarget
from attendant.serve.retreat import RetreatConfig
from attendant.sim.env import Observation
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig, load_config
from attendant.system.output import StackOutput
from attendant.system.report import CycleReport
from attendant.types import FloatArray, LaserScan, Odometry, Pose2D, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

LOG = logging.getLogger("attendant.serve")

SPIN_S = 0.005
"""The loop's thread spins the node this long (wall s) between its checks of the controls."""

FOOTPRINT_M = 0.3
"""The robot's footprint radius drawn in Foxglove (m): the simulated robot's, the paper's base."""


def attendant_factory(adaptive: bool) -> StackFactory:
    """The attendant (configured from the node's ``--config`` file, if any) in the paper's condition ``adaptive``."""

    def build(grid: OccupancyGrid, seats: Sequence[Seat], config_path: Path | None) -> Stack:
        base = load_config(config_path) if config_path is not None else AttendantConfig()
        config = AttendantConfig(**{**base.__dict__, "adaptive": adaptive})
        return build_attendant(grid, seats, config, initial_pose=None)

    return build


class ServedStack:
    """The node's stack with the controls applied (see the module docstring); localising and attending as the inner one.

    Args:
        inner: the attendant as the node runs it (an :class:`AttendantStack` gives the frames
            their cycle report; any other stack is obeyed but shows nothing on the pages).
        loop: where the frames go and the controls come from.
    """

    def __init__(self, inner: Stack, loop: NodeLoop) -> None:
        self.inner = inner
        self.loop = loop

    def step(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> StackOutput:
        """One frame of the attendant, its command replaced as the controls say (base frame, m/s, rad/s)."""
        controls = self.loop.controls
        view = controls.view()
        attendant = self.inner.attendant if isinstance(self.inner, AttendantStack) else None
        if view.target_request is not None:
            controls.consumed(target=True)
            if attendant is not None:
                retarget(attendant, view.target_request, controls)
            else:
                controls.record("refused", "loop", reason="the node's stack is not the attendant: no target lock")
        out = self.inner.step(scans, odometry, stamp_s)
        report = self.inner.last if isinstance(self.inner, AttendantStack) else None
        cmd, override = out.cmd, ""
        if view.go_away and report is not None:
            cmd, override = go_away_command(controls, self.loop.scenario.grid, report, cmd, self.loop.retreat)
        if view.paused:
            cmd, override = Twist2D(), "paused"
        if controls.view().software_stop:  # held, or asked for during the cycle: this frame's answer is zero
            cmd, override = Twist2D(), "software stop"
            controls.stop_obeyed(stamp_s)
        if report is not None:
            self.loop.add_frame(Observation(stamp_s, tuple(scans), odometry), report, cmd, override)
        return StackOutput(cmd, out.tracks, out.target_state, out.goal, out.frame_id, out.robot_pose)

    def relocalize(self, pose: Pose2D, std_xy_m: float | None, std_yaw_rad: float | None) -> None:
        """The inner stack's (ValueError when it does not localise)."""
        if not isinstance(self.inner, Localizing):
            raise ValueError("the stack does not localise itself")
        self.inner.relocalize(pose, std_xy_m, std_yaw_rad)

    def pose_covariance(self) -> FloatArray | None:
        """The inner stack's (None when it does not localise)."""
        return self.inner.pose_covariance() if isinstance(self.inner, Localizing) else None

    def target_problem(self) -> str | None:
        """The inner stack's (None when it does not say)."""
        return self.inner.target_problem() if isinstance(self.inner, Attending) else None


class NodeLoop:
    """The attendant's ROS 2 node in a daemon thread, served (see the module docstring).

    Args:
        node_config: where the node lives on the DDS graph (domain, remaps).
        controls: the requests it obeys.
        adaptive: the paper's "with" condition (False: follow only).
        scenario: a world giving the map and the registered seats now (None: ``/map`` and
            ``/seats`` from the graph, as ``attendant ros2 run`` takes them).
        config: the node's topics, frames, timeouts and initial pose.
        stack_config: the attendant's configuration file (None: the defaults).
        retreat: the screen's "go away" parameters.
        factory: the attendant's factory (default :func:`attendant_factory` of ``adaptive``).
    """

    def __init__(
        self,
        node_config: NodeConfig,
        controls: Controls,
        adaptive: bool = True,
        scenario: World | None = None,
        config: AttendantNodeConfig | None = None,
        stack_config: Path | None = None,
        retreat: RetreatConfig | None = None,
        factory: StackFactory | None = None,
    ) -> None:
        self.controls = controls
        self.adaptive = adaptive
        self.retreat = retreat or RetreatConfig()
        self._given = scenario
        inner = factory or attendant_factory(adaptive)

        def served(grid: OccupancyGrid, seats: Sequence[Seat], config_path: Path | None) -> Stack:
            return ServedStack(node_stack(inner(grid, seats, config_path)), self)

        self.node = AttendantNode(
            node_config,
            served,
            seats=tuple(scenario.seats) if scenario is not None else None,
            stack_config=stack_config,
            config=config,
        )
        self.scanners = tuple(t.rsplit("/", 1)[-1] for t in self.node.config.scan_topics)
        """The scanners' names for the Foxglove channels: the last part of each scan topic."""
        self.footprint_m = FOOTPRINT_M
        self._hooks: list[Callable[[LoopFrame], None]] = []
        self._lock = threading.Lock()
        self._latest: LoopFrame | None = None
        self._fresh: list[LoopFrame] = []
        self._phase = "starting"
        self._error = ""
        self._quit = threading.Event()
        self._started = False
        self._thread = threading.Thread(target=self._run, name="attendant-node", daemon=True)
        self._rates = RealTimeFactor()

    # ---- what the web side reads

    @property
    def scenario(self) -> World:
        """The given world, else the map and seats the node's stack was built for (RuntimeError before the map)."""
        if self._given is not None:
            return self._given
        grid = self.node.slot.grid
        if grid is None:
            raise RuntimeError(f"no map on /{self.node.node.resolve(self.node.config.map_topic)} yet")
        return Site(f"ROS 2 domain {self.node.node.config.domain_id}", grid, self.node.slot.seats)

    @property
    def phase(self) -> str:
        """``starting`` until the stack ran a frame, then ``running`` (``paused`` while the robot holds), or ``failed``."""
        with self._lock:
            phase = self._phase
        if phase == "running" and self.controls.view().paused:
            return "paused"
        return phase

    @property
    def error(self) -> str:
        """Why the loop failed ("" unless ``phase`` is ``failed``)."""
        with self._lock:
            return self._error

    def latest(self) -> LoopFrame | None:
        """The newest frame (None before the stack ran one)."""
        with self._lock:
            return self._latest

    def add_hook(self, hook: Callable[[LoopFrame], None]) -> None:
        """Call ``hook`` with every frame, in the loop's thread after the frame's command went out."""
        self._hooks.append(hook)

    def add_frame(self, observation: Observation, report: CycleReport, cmd: Twist2D, override: str) -> None:
        """Called by :class:`ServedStack` in the node's thread with each cycle's report."""
        wall = time.time()
        frame = LoopFrame(wall, observation, None, report, cmd, override, self._rates.add(wall, report.stamp_s), 0)
        with self._lock:
            self._latest = frame
            self._phase = "running" if self._phase == "starting" else self._phase
            self._fresh.append(frame)

    # ---- life cycle

    def start(self) -> None:
        """Start the node's thread (with a scenario, the stack is built there first); again: nothing."""
        with self._lock:
            if self._started:
                return
            self._started = True
        self._thread.start()

    def wait_world(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` (s) for the map the pages need; whether it is there."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self._given is not None or self.node.slot.grid is not None:
                return True
            if self.phase == "failed":
                return False
            time.sleep(0.02)
        return self._given is not None or self.node.slot.grid is not None

    def wait_running(self, timeout_s: float) -> bool:
        """Wait up to ``timeout_s`` (s) for the stack's first frame (or the loop failing); whether it runs."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.latest() is not None or self.phase == "failed":
                return self.phase != "failed"
            time.sleep(0.01)
        return False

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the thread (the robot commanded zero on the way out) and leave the DDS graph."""
        self._quit.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)
        self.node.close()

    # ---- the loop

    def _run(self) -> None:
        try:
            if self._given is not None:
                self.node.set_map(self._given.grid)
            while not self._quit.is_set():
                self.node.spin(SPIN_S)
                self._between_frames()
        except Exception as exc:  # the loop reports what broke it; the server stays up
            LOG.exception("the attendant node stopped")
            with self._lock:
                self._phase, self._error = "failed", f"{type(exc).__name__}: {exc}"
        finally:
            self.node.stop_robot()

    def _between_frames(self) -> None:
        view = self.controls.view()
        if view.restart:
            self.controls.consumed(restart=True)  # a robot's run has no trials to start again
        if view.stop_requested_wall_s is not None:  # asked for between frames: zero now, not at the next frame
            self.node.stop_robot()
            last = self.latest()
            self.controls.stop_obeyed(last.report.stamp_s if last is not None else 0.0)  # 0 before any frame
        with self._lock:
            fresh, self._fresh = self._fresh, []
        for frame in fresh:
            for hook in self._hooks:
                try:
                    hook(frame)
                except Exception:  # a view must never stop the robot's loop
                    LOG.exception("a frame hook failed")
