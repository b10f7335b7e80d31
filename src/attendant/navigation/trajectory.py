"""Time-parameterised trajectories of the omnidirectional base, in the map frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attendant.types import FloatArray


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Positions and velocities at increasing times, all arrays ``(N,)``.

    ``t_s[0]`` is the moment the plan was made (0 unless stated otherwise); the
    robot is meant to be at ``(x_m[i], y_m[i])`` with velocity ``(vx_mps[i],
    vy_mps[i])`` (map frame) at ``t_s[i]``. Between samples, motion is linear.
    """

    t_s: FloatArray
    x_m: FloatArray
    y_m: FloatArray
    vx_mps: FloatArray
    vy_mps: FloatArray

    def __post_init__(self) -> None:
        n = self.t_s.shape
        if len(n) != 1 or n[0] < 1:
            raise ValueError(f"t_s must be a non-empty 1D array, got shape {n}")
        for name in ("x_m", "y_m", "vx_mps", "vy_mps"):
            if getattr(self, name).shape != n:
                raise ValueError(f"{name} must have shape {n}, got {getattr(self, name).shape}")
        if n[0] > 1 and not np.all(np.diff(self.t_s) > 0):
            raise ValueError("t_s must increase strictly")

    @property
    def positions(self) -> FloatArray:
        """Positions ``(N, 2)`` (m)."""
        return np.stack([self.x_m, self.y_m], axis=1)

    @property
    def velocities(self) -> FloatArray:
        """Velocities ``(N, 2)`` (m/s)."""
        return np.stack([self.vx_mps, self.vy_mps], axis=1)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample (s)."""
        return float(self.t_s[-1] - self.t_s[0])

    @property
    def length_m(self) -> float:
        """Path length (m)."""
        return float(np.sum(np.hypot(np.diff(self.x_m), np.diff(self.y_m))))

    def accelerations(self) -> FloatArray:
        """Finite-difference accelerations ``(N - 1, 2)`` (m/s^2) between samples."""
        dt = np.diff(self.t_s)[:, None]
        return np.asarray(np.diff(self.velocities, axis=0) / dt, dtype=np.float64)

    def sample(self, t_s: float) -> tuple[FloatArray, FloatArray]:
        """Position ``(2,)`` and velocity ``(2,)`` at time ``t_s``.

        Before the start: the first sample. After the end the reference stands at the last
        position with zero velocity: a plan's end is where the robot is to stop (holding the
        last, small, velocity against a fixed position would settle the robot ``v / k_p``
        beyond it under a proportional controller).
        """
        t = float(np.clip(t_s, self.t_s[0], self.t_s[-1]))
        pos = np.array([np.interp(t, self.t_s, self.x_m), np.interp(t, self.t_s, self.y_m)])
        if t_s > self.t_s[-1]:
            vel = np.zeros(2)
        elif t >= self.t_s[-1]:
            vel = np.array([self.vx_mps[-1], self.vy_mps[-1]])
        else:
            vel = np.array([np.interp(t, self.t_s, self.vx_mps), np.interp(t, self.t_s, self.vy_mps)])
        return pos, vel
