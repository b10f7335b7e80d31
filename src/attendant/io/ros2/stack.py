"""What the attendant node runs: the :class:`Stack` protocol and how one is found.

The node owns no algorithm. Once per sensor frame it hands the scans, the latest
odometry and the frame's stamp to a :class:`Stack` and publishes what comes back. A
stack is built by a :class:`StackFactory` once the map has arrived, named on the
command line as ``module:callable`` (default :data:`DEFAULT_STACK`, the closed-loop
pipeline of :mod:`attendant.system`). A stack that localises itself may also be
:class:`Localizing`: the node then hands it the initial pose (``--initial-pose``,
``/initialpose``) and publishes its pose estimate and the ``map`` -> ``odom`` transform.
A stack that locks a target may be :class:`Attending`: while it has none, the node logs
why, once a second.
What a stack returns, :class:`~attendant.system.output.StackOutput`, is defined with the
pipeline that produces it and importable from here too.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol, cast, runtime_checkable

from attendant.errors import AttendantError
from attendant.system.output import StackOutput
from attendant.types import FloatArray, LaserScan, Odometry, Pose2D, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

__all__ = [
    "DEFAULT_STACK",
    "Attending",
    "Localizing",
    "Stack",
    "StackFactory",
    "StackOutput",
    "StopStack",
    "load_stack_factory",
    "stop_stack",
]

DEFAULT_STACK = "attendant.system:build_stack"
"""The factory ``attendant ros2 run`` and ``attendant replay`` use unless told otherwise."""


class Stack(Protocol):
    """The closed loop minus the robot: sensors in, command out, once per frame."""

    def step(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> StackOutput:
        """Process one frame.

        Args:
            scans: the newest scan of each live scanner, each with ``frame_id``, ``mount``
                (pose in the base frame) and ``height_m`` set; stamps within one frame period.
            odometry: the newest odometry (``odom`` frame), stamped at or before ``stamp_s``.
            stamp_s: the frame's time (s), the newest scan stamp; non-decreasing across calls.

        Returns:
            The command and what the stack believes; it must not raise on sensor faults.
        """
        ...


@runtime_checkable
class Localizing(Protocol):
    """A stack with its own localiser: it takes an initial pose and reports its uncertainty."""

    def relocalize(self, pose: Pose2D, std_xy_m: float | None, std_yaw_rad: float | None) -> None:
        """Restart localisation around ``pose`` (map frame); spreads (m, rad), None: the localiser's defaults.

        Raises:
            ValueError: the stack cannot take a pose (it is logged, the node goes on).
        """
        ...

    def pose_covariance(self) -> FloatArray | None:
        """``(3, 3)`` covariance of the last pose estimate over ``[x_m, y_m, yaw_rad]`` (None: none yet)."""
        ...


@runtime_checkable
class Attending(Protocol):
    """A stack that locks one person as its target and can say why it has none."""

    def target_problem(self) -> str | None:
        """Why no target is locked after the last step, for a person to read (None: one is locked or coasting)."""
        ...


class StackFactory(Protocol):
    """Builds a stack for a map, its registered seats and an optional configuration file."""

    def __call__(self, grid: OccupancyGrid, seats: Sequence[Seat], config_path: Path | None) -> Stack:
        """A ready stack (raise :class:`~attendant.errors.AttendantError` on a bad configuration)."""
        ...


class StopStack:
    """A stack that always commands zero velocity: checks the transport, or parks the robot."""

    def step(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> StackOutput:
        """Zero command, nothing tracked."""
        return StackOutput(cmd=Twist2D())


def stop_stack(grid: OccupancyGrid, seats: Sequence[Seat], config_path: Path | None) -> Stack:
    """Factory of :class:`StopStack` (``--stack attendant.io.ros2.stack:stop_stack``)."""
    return StopStack()


def load_stack_factory(spec: str) -> StackFactory:
    """The factory named ``module:callable``.

    Raises:
        AttendantError: malformed name, module not importable, or no such callable.
    """
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise AttendantError(f"stack {spec!r} must be given as module:callable")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise AttendantError(f"stack {spec!r}: cannot import {module_name} ({exc})") from exc
    factory: object = getattr(module, attr, None)
    if not callable(factory):
        raise AttendantError(f"stack {spec!r}: {module_name} has no callable {attr!r}")
    return cast("StackFactory", factory)  # a callable by that name: its signature is the caller's word
