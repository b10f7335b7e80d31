"""Configuration of Monte Carlo localisation (:class:`MclConfig`), with Nav2 AMCL's counterparts.

Lengths in metres, angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from attendant.types import Pose2D


@dataclass(frozen=True)
class MclConfig:
    """Parameters of :class:`~attendant.navigation.localization.MonteCarloLocalizer` (SI units).

    Nav2 AMCL's name and default are in brackets.

    Attributes:
        min_particles: lower bound of the adaptive count [min_particles 500].
        max_particles: upper bound, also the count after (re)initialisation [max_particles 2000].
        kld_error: KLD bound on the sampling error [pf_err 0.05].
        kld_confidence: probability ``1 - delta`` that the KLD error stays below ``kld_error``;
            the bound uses its standard-normal quantile ``z`` (2.33 for 0.99) [pf_z 0.99, which
            AMCL's code uses as ``z`` itself].
        kld_bin_xy_m: histogram bin size in x and y (m) [0.5 in AMCL's pf kd-tree].
        kld_bin_yaw_rad: histogram bin size in yaw (rad) [10 deg].
        max_beams_per_scan: beams used per scan, evenly spread [laser_max_beams 60].
        sigma_hit_m: standard deviation of the hit model (m) [sigma_hit 0.2].
        z_hit: weight of the hit model [z_hit 0.5].
        z_rand: weight of the random model [z_rand 0.5].
        max_obstacle_distance_m: distance cap of the likelihood field (m) [laser_likelihood_max_dist 2.0].
        likelihood_exponent: tempering of the beam product (AMCL sums cubed beam
            likelihoods instead; no direct counterpart).
        field_upsample: the likelihood field is sampled this many times finer than the map.
        alpha_trans_trans: translation noise per metre travelled (std, m/m) [alpha3 0.2, a variance factor].
        alpha_trans_rot: translation noise per radian turned (std, m/rad) [alpha4 0.2].
        alpha_rot_rot: rotation noise per radian turned (std, rad/rad) [alpha1 0.2].
        alpha_rot_trans: rotation noise per metre travelled (std, rad/m) [alpha2 0.2].
        alpha_strafe: extra sideways noise per metre travelled (std, m/m) [alpha5 0.2].
        update_min_d_m: translation that triggers a filter update (m) [update_min_d 0.25].
        update_min_a_rad: rotation that triggers a filter update (rad) [update_min_a 0.2].
        resample_ess_fraction: resample when ESS < this fraction of the particle count
            [resample_interval 1: AMCL resamples every update].
        recovery_alpha_slow: slow average of the measurement likelihood [recovery_alpha_slow 0.0 = off].
        recovery_alpha_fast: fast average [recovery_alpha_fast 0.0 = off].
        lost_inlier_fraction: inject particles when the best particle explains fewer beams than this.
        lost_injection_fraction: share of particles injected per update while lost.
        inlier_distance_m: a beam is explained when its end point is this close to the map (m).
        injection_local_fraction: share of injected particles drawn around the current
            estimate (the rest uniformly over free space).
        injection_local_std_xy_m: spread of the local injection in x and y (m).
        injection_local_std_yaw_rad: spread of the local injection in yaw (rad).
        initial_std_xy_m: default spread of
            :meth:`~attendant.navigation.localization.MonteCarloLocalizer.initialize` (m)
            [initial_pose covariance 0.5^2].
        initial_std_yaw_rad: default yaw spread (rad) [(pi / 12)^2].
        mounts: scanner poses on the base by frame id, used when a scan has no mount.
    """

    min_particles: int = 500
    max_particles: int = 2000
    kld_error: float = 0.05
    kld_confidence: float = 0.99
    kld_bin_xy_m: float = 0.5
    kld_bin_yaw_rad: float = math.radians(10.0)
    max_beams_per_scan: int = 30
    sigma_hit_m: float = 0.10
    z_hit: float = 0.9
    z_rand: float = 0.1
    max_obstacle_distance_m: float = 2.0
    likelihood_exponent: float = 0.5
    field_upsample: int = 2
    alpha_trans_trans: float = 0.10
    alpha_trans_rot: float = 0.02
    alpha_rot_rot: float = 0.10
    alpha_rot_trans: float = 0.05
    alpha_strafe: float = 0.05
    update_min_d_m: float = 0.1
    update_min_a_rad: float = 0.1
    resample_ess_fraction: float = 0.5
    recovery_alpha_slow: float = 0.001
    recovery_alpha_fast: float = 0.1
    lost_inlier_fraction: float = 0.75
    lost_injection_fraction: float = 0.1
    inlier_distance_m: float = 0.15
    injection_local_fraction: float = 0.9
    injection_local_std_xy_m: float = 0.7
    injection_local_std_yaw_rad: float = 0.5
    initial_std_xy_m: float = 0.5
    initial_std_yaw_rad: float = math.pi / 12.0
    mounts: Mapping[str, Pose2D] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not 1 <= self.min_particles <= self.max_particles:
            raise ValueError("need 1 <= min_particles <= max_particles")
        if self.max_beams_per_scan < 1 or self.field_upsample < 1:
            raise ValueError("max_beams_per_scan and field_upsample must be >= 1")
        positive = (
            "kld_error",
            "kld_bin_xy_m",
            "kld_bin_yaw_rad",
            "sigma_hit_m",
            "max_obstacle_distance_m",
            "likelihood_exponent",
            "inlier_distance_m",
            "injection_local_std_xy_m",
            "injection_local_std_yaw_rad",
        )
        for name in positive:
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be positive, got {value}")
        non_negative = (
            "alpha_trans_trans",
            "alpha_trans_rot",
            "alpha_rot_rot",
            "alpha_rot_trans",
            "alpha_strafe",
            "update_min_d_m",
            "update_min_a_rad",
            "initial_std_xy_m",
            "initial_std_yaw_rad",
            "recovery_alpha_slow",
            "recovery_alpha_fast",
        )
        for name in non_negative:
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(f"{name} must be >= 0, got {value}")
        fractions = (
            "z_hit",
            "resample_ess_fraction",
            "lost_inlier_fraction",
            "lost_injection_fraction",
            "injection_local_fraction",
        )
        for name in fractions:
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if not 0.5 <= self.kld_confidence < 1:
            raise ValueError(f"kld_confidence must be in [0.5, 1), got {self.kld_confidence}")
        if not 0 < self.z_rand <= 1:
            raise ValueError(f"z_rand must be in (0, 1], got {self.z_rand}")
        if not self.recovery_alpha_slow <= self.recovery_alpha_fast <= 1:
            raise ValueError("need recovery_alpha_slow <= recovery_alpha_fast <= 1")
