"""Configuration of the built-in simulator: laser rig, robot base, odometry noise, people.

Every dataclass is frozen, carries its units in the field names and validates itself
(``ValueError`` in ``__post_init__``). :class:`SimConfig` bundles them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from attendant.sim.social import SocialConfig
from attendant.types import Pose2D
from attendant.validation import require_non_negative, require_positive


def _interval(name: str, lo_hi: tuple[float, float]) -> None:
    lo, hi = lo_hi
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
        raise ValueError(f"{name} must be (low, high) with 0 < low <= high, got {lo_hi}")


@dataclass(frozen=True)
class LaserConfig:
    """One 2D laser scanner; defaults are the Hokuyo UTM-30LX.

    Beam ``i`` of ``num_beams`` points at ``-fov_rad / 2 + i * fov_rad / (num_beams - 1)``
    in the scanner frame. A beam without an echo (nothing within ``range_max_m``, or a
    random dropout with probability ``dropout_probability``) reads ``+inf``, as ROS
    REP 117 prescribes; a hit closer than ``range_min_m`` reads ``-inf``. Valid ranges get
    zero-mean Gaussian noise of standard deviation ``noise_sigma_m``. The scan rate is the
    simulation rate (:attr:`SimConfig.rate_hz`, 40 Hz as the UTM-30LX).
    """

    fov_rad: float = math.radians(270.0)
    num_beams: int = 1081
    range_min_m: float = 0.1
    range_max_m: float = 30.0
    noise_sigma_m: float = 0.01
    dropout_probability: float = 0.002

    def __post_init__(self) -> None:
        if not (0 < self.fov_rad <= 2 * math.pi):
            raise ValueError(f"fov_rad must be in (0, 2 pi], got {self.fov_rad}")
        if self.num_beams < 2:
            raise ValueError(f"num_beams must be >= 2, got {self.num_beams}")
        require_positive(self, "range_min_m", "range_max_m")
        if self.range_max_m <= self.range_min_m:
            raise ValueError("range_max_m must exceed range_min_m")
        require_non_negative(self, "noise_sigma_m")
        if not 0.0 <= self.dropout_probability < 1.0:
            raise ValueError(f"dropout_probability must be in [0, 1), got {self.dropout_probability}")

    @property
    def angle_min_rad(self) -> float:
        """Angle of the first beam in the scanner frame (rad)."""
        return -self.fov_rad / 2.0

    @property
    def angle_increment_rad(self) -> float:
        """Angle between neighbouring beams (rad)."""
        return self.fov_rad / (self.num_beams - 1)


@dataclass(frozen=True)
class ScannerConfig:
    """One scanner of the rig: its ``frame_id``, pose in the base frame, height above the floor."""

    name: str
    mount: Pose2D
    height_m: float
    laser: LaserConfig = field(default_factory=LaserConfig)

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("scanner name must be non-empty")
        require_positive(self, "height_m")


def default_scanners() -> tuple[ScannerConfig, ...]:
    """The paper's rig: UTM-30LX front and rear, at shin (0.30 m) and waist (0.95 m) height."""
    front = Pose2D(0.25, 0.0, 0.0)
    rear = Pose2D(-0.25, 0.0, math.pi)
    return (
        ScannerConfig("front_shin", front, 0.30),
        ScannerConfig("rear_shin", rear, 0.30),
        ScannerConfig("front_waist", front, 0.95),
        ScannerConfig("rear_waist", rear, 0.95),
    )


@dataclass(frozen=True)
class RigConfig:
    """The laser rig: scanners sampled at every step, in this order."""

    scanners: tuple[ScannerConfig, ...] = field(default_factory=default_scanners)

    def __post_init__(self) -> None:
        if not self.scanners:
            raise ValueError("a rig needs at least one scanner")
        names = [s.name for s in self.scanners]
        if len(set(names)) != len(names):
            raise ValueError(f"scanner names must be unique, got {names}")


@dataclass(frozen=True)
class RobotConfig:
    """An omnidirectional base: velocity and acceleration limits, circular footprint.

    ``max_speed_mps`` bounds the norm of ``(vx, vy)``; ``max_accel_mps2`` the norm of its
    change per second, except the part of the change that slows the base along its current
    motion, which ``max_decel_mps2`` bounds (bases brake harder than they speed up: Nav2's
    velocity smoother allows 2.5 m/s^2 by default); ``max_yaw_rate_radps`` /
    ``max_yaw_accel_radps2`` bound ``wz``.
    """

    max_speed_mps: float = 1.2
    max_accel_mps2: float = 1.0
    max_decel_mps2: float = 2.0
    max_yaw_rate_radps: float = 1.5
    max_yaw_accel_radps2: float = 2.0
    footprint_radius_m: float = 0.3

    def __post_init__(self) -> None:
        require_positive(
            self,
            "max_speed_mps",
            "max_accel_mps2",
            "max_decel_mps2",
            "max_yaw_rate_radps",
            "max_yaw_accel_radps2",
            "footprint_radius_m",
        )


@dataclass(frozen=True)
class OdometryNoiseConfig:
    """Odometry error: a per-episode scale bias plus a random walk growing with motion.

    Per step, with true increment ``(dx, dy, dyaw)`` in the base frame and travelled
    distance ``d = hypot(dx, dy)``, the reported increment is
    ``dx (1 + bx) + n_x``, ``dy (1 + by) + n_y``, ``dyaw (1 + byaw) + n_yaw`` with
    ``n_x, n_y ~ N(0, translation_noise_m2_per_m * d)`` and
    ``n_yaw ~ N(0, rotation_noise_rad2_per_rad * |dyaw| + rotation_noise_rad2_per_m * d)``
    (variances, so the error after distance ``D`` has variance proportional to ``D``
    whatever the step). The biases ``bx, by, byaw ~ N(0, scale_bias_sigma)`` are drawn
    once per episode: the drift of mis-calibrated wheels. All zero: perfect odometry.
    """

    translation_noise_m2_per_m: float = 0.02**2
    rotation_noise_rad2_per_rad: float = 0.02**2
    rotation_noise_rad2_per_m: float = 0.01**2
    scale_bias_sigma: float = 0.01

    def __post_init__(self) -> None:
        require_non_negative(
            self,
            "translation_noise_m2_per_m",
            "rotation_noise_rad2_per_rad",
            "rotation_noise_rad2_per_m",
            "scale_bias_sigma",
        )


@dataclass(frozen=True)
class HumanConfig:
    """How simulated people vary and move (ranges are drawn uniformly per person).

    Body dimensions scale with ``body_scale``: torso ellipse of ``torso_width_m x
    torso_depth_m`` (full axes), legs of radius ``leg_radius_m`` at ``leg_spacing_m``
    apart, knees ``knee_forward_m`` ahead of the hips when seated.
    """

    speed_range_mps: tuple[float, float] = (0.8, 1.4)
    body_scale_range: tuple[float, float] = (0.9, 1.1)
    step_frequency_range_hz: tuple[float, float] = (1.8, 2.0)
    leg_radius_range_m: tuple[float, float] = (0.05, 0.07)
    torso_width_m: float = 0.45
    torso_depth_m: float = 0.26
    leg_spacing_m: float = 0.20
    knee_forward_m: float = 0.45
    max_turn_rate_radps: float = 3.0
    accel_mps2: float = 1.0
    sit_down_s: float = 1.8
    stand_up_s: float = 1.6
    turn_in_place_radps: float = 2.0
    shuffle_speed_mps: float = 0.3
    waypoint_tolerance_m: float = 0.3
    torso_vertices: int = 24
    social: SocialConfig = field(default_factory=SocialConfig)

    def __post_init__(self) -> None:
        for name in ("speed_range_mps", "body_scale_range", "step_frequency_range_hz", "leg_radius_range_m"):
            _interval(name, getattr(self, name))
        require_positive(
            self,
            "torso_width_m",
            "torso_depth_m",
            "leg_spacing_m",
            "knee_forward_m",
            "max_turn_rate_radps",
            "accel_mps2",
            "sit_down_s",
            "stand_up_s",
            "turn_in_place_radps",
            "shuffle_speed_mps",
            "waypoint_tolerance_m",
        )
        if self.torso_vertices < 8:
            raise ValueError(f"torso_vertices must be >= 8, got {self.torso_vertices}")


@dataclass(frozen=True)
class SimConfig:
    """The whole simulator: step rate, rig, robot, odometry noise, people.

    Every scanner fires once per step, so ``rate_hz`` is also the scan rate (40 Hz: the
    UTM-30LX's).
    """

    rate_hz: float = 40.0
    rig: RigConfig = field(default_factory=RigConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    odometry: OdometryNoiseConfig = field(default_factory=OdometryNoiseConfig)
    humans: HumanConfig = field(default_factory=HumanConfig)

    def __post_init__(self) -> None:
        require_positive(self, "rate_hz")

    @property
    def dt_s(self) -> float:
        """Length of one step (s)."""
        return 1.0 / self.rate_hz
