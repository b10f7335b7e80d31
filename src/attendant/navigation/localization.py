"""Monte Carlo localisation (MCL) of the omnidirectional base on a given map.

The filter follows Nav2 AMCL's design: a likelihood-field sensor model over every
scanner of the rig (each scan placed on the robot by its mount), an omnidirectional
odometry motion model, KLD-adaptive particle counts, low-variance resampling when the
effective sample size drops, and augmented-MCL recovery (``w_slow`` / ``w_fast``
random-particle injection). It adds a *lost* trigger: when the best particle explains
fewer than ``lost_inlier_fraction`` of the beams, particles are injected too, which
recovers from a wrong initial pose (where ``w_slow`` has nothing good to compare with).

Sensor model: for a particle pose ``x`` and beam end point ``z`` (map frame), with
``d(z)`` the distance from ``z`` to the nearest occupied cell's surface (capped at
``max_obstacle_distance_m``)::

    p(z | x) = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max
    log w(x) += likelihood_exponent * sum_beams log p(z | x)

``likelihood_exponent < 1`` tempers the product of beams that are not independent.
Beams without an echo are skipped. All particles and beams are scored in one compiled
pass over the ``(N, B)`` end points and table look-ups.

The parts live in their own modules: the configuration in
:mod:`~attendant.navigation.mcl_config`, the sensor model in
:mod:`~attendant.navigation.mcl_likelihood`, the motion model in
:mod:`~attendant.navigation.mcl_motion`, resampling in
:mod:`~attendant.navigation.mcl_resampling`, recovery in
:mod:`~attendant.navigation.mcl_recovery` and the scans' end points in
:mod:`~attendant.navigation.scan_geometry`; this module holds the filter
(:class:`MonteCarloLocalizer`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.navigation.errors import LocalizationError, UnknownMountError
from attendant.navigation.mcl_config import MclConfig
from attendant.navigation.mcl_likelihood import LikelihoodField, field_log_likelihoods
from attendant.navigation.mcl_motion import sample_motion
from attendant.navigation.mcl_recovery import injection_fraction, local_particles, recovery_averages, uniform_particles
from attendant.navigation.mcl_resampling import (
    kld_particle_count,
    kld_sample_count,
    logsumexp,
    low_variance_indices,
    z_quantile,
)
from attendant.navigation.scan_geometry import beam_directions, even_subset, scan_endpoints_base
from attendant.types import FloatArray, LaserScan, Odometry, Pose2D, wrap_angle, wrap_angles
from attendant.world.grid import OccupancyGrid

__all__ = [
    "LikelihoodField",
    "LocalizationEstimate",
    "MclConfig",
    "MonteCarloLocalizer",
    "beam_directions",
    "even_subset",
    "kld_sample_count",
    "logsumexp",
    "low_variance_indices",
    "scan_endpoints_base",
]


@dataclass(frozen=True, eq=False)
class LocalizationEstimate:
    """The localiser's output at ``stamp_s``.

    Attributes:
        stamp_s: time of the odometry it was computed with (s).
        pose: robot pose in the map frame.
        covariance: ``(3, 3)`` covariance of ``[x_m, y_m, yaw_rad]``.
        num_particles: particles in the filter.
        updated: whether this call ran a filter update (else the pose is dead-reckoned
            from the last update with odometry).
        inlier_fraction: share of beams the best particle explains at the last update.
    """

    stamp_s: float
    pose: Pose2D
    covariance: FloatArray
    num_particles: int
    updated: bool
    inlier_fraction: float


class MonteCarloLocalizer:
    """Particle filter over ``[x_m, y_m, yaw_rad]`` in the map frame.

    Call :meth:`initialize` (or :meth:`initialize_global`) then :meth:`update` with each
    odometry reading and the scans taken with it.
    """

    def __init__(self, grid: OccupancyGrid, cfg: MclConfig, rng: np.random.Generator) -> None:
        self.grid = grid
        self.cfg = cfg
        self.rng = rng
        self.field = LikelihoodField(grid, cfg)
        free = np.argwhere(grid.data == 0)
        if free.size == 0:
            raise LocalizationError("the map has no free cell to place particles in")
        self._free_xy = grid.cell_to_world(free[:, ::-1])
        self._z = z_quantile(cfg.kld_confidence)
        self.particles = np.zeros((0, 3))
        self.log_weights = np.zeros(0)
        self._w_slow = 0.0
        self._w_fast = 0.0
        self._at_update: tuple[Pose2D, Pose2D] | None = None  # odometry pose and estimate of the last update
        self._cov = np.eye(3)
        self._inliers = 0.0

    @property
    def num_particles(self) -> int:
        """Particles in the filter."""
        return int(self.particles.shape[0])

    def initialize(self, pose: Pose2D, std_xy_m: float | None = None, std_yaw_rad: float | None = None) -> None:
        """Spread ``max_particles`` particles around ``pose`` (Gaussian; config defaults for the spreads)."""
        sxy = self.cfg.initial_std_xy_m if std_xy_m is None else std_xy_m
        syaw = self.cfg.initial_std_yaw_rad if std_yaw_rad is None else std_yaw_rad
        n = self.cfg.max_particles
        p = np.empty((n, 3))
        p[:, 0] = pose.x_m + self.rng.normal(0.0, sxy, n)
        p[:, 1] = pose.y_m + self.rng.normal(0.0, sxy, n)
        p[:, 2] = wrap_angles(pose.yaw_rad + self.rng.normal(0.0, syaw, n))
        self._reset(p)

    def initialize_global(self) -> None:
        """Spread ``max_particles`` particles uniformly over the free space, any heading."""
        self._reset(self._uniform(self.cfg.max_particles))

    def _reset(self, particles: FloatArray) -> None:
        self.particles = particles
        self.log_weights = np.full(particles.shape[0], -math.log(particles.shape[0]))
        self._w_slow = 0.0
        self._w_fast = 0.0
        self._at_update = None

    def _uniform(self, n: int) -> FloatArray:
        return uniform_particles(self._free_xy, self.grid.resolution_m, n, self.rng)

    def motion_update(self, delta: Pose2D) -> None:
        """Move every particle by the odometry increment ``delta`` (base frame), with noise.

        See :func:`~attendant.navigation.mcl_motion.sample_motion` for the noise model.
        """
        self.particles = sample_motion(self.particles, delta, self.cfg, self.rng)

    def beam_log_likelihood(self, points_base: FloatArray) -> tuple[FloatArray, float]:
        """Per-particle summed log-likelihood ``(N,)`` of end points ``(B, 2)`` (base frame).

        Also the share of beams the best particle explains (within ``inlier_distance_m`` of the map).
        """
        return field_log_likelihoods(self.field, self.particles, points_base)

    def measurement_update(self, points_base: FloatArray) -> None:
        """Weight particles by end points ``(B, 2)`` (base frame), then resample if needed.

        Steps 2 to 4 of :meth:`update`; nothing happens without end points.
        """
        c = self.cfg
        b = points_base.shape[0]
        if b == 0:
            return
        ll, self._inliers = self.beam_log_likelihood(points_base)
        self.log_weights = self.log_weights + c.likelihood_exponent * ll
        self.log_weights -= logsumexp(self.log_weights)
        per_beam = float(np.exp(logsumexp(ll / b) - math.log(ll.size)))
        self._w_slow, self._w_fast = recovery_averages(self._w_slow, self._w_fast, per_beam, c)
        w = np.exp(self.log_weights)
        ess = 1.0 / float(np.sum(w**2))
        lost = self._inliers < c.lost_inlier_fraction
        if ess < c.resample_ess_fraction * w.size or lost:
            self._resample(w, lost)

    def _resample(self, w: FloatArray, lost: bool) -> None:
        c = self.cfg
        idx = low_variance_indices(w, c.max_particles, self.rng)
        idx = idx[self.rng.permutation(idx.size)]
        cand = self.particles[idx]
        n = kld_particle_count(cand, c, self._z)
        particles = cand[:n].copy()
        inject = injection_fraction(self._w_slow, self._w_fast, lost, c)
        m = int(self.rng.binomial(n, min(inject, 1.0))) if inject > 0 else 0
        if m:
            centre = self._mean_pose(particles, np.full(n, 1.0 / n))
            n_local = round(m * c.injection_local_fraction)
            fresh = np.vstack([local_particles(centre, n_local, c, self.rng), self._uniform(m - n_local)])
            slots = self.rng.choice(n, m, replace=False)
            particles[slots] = fresh
        if inject > 0 and not lost:
            self._w_fast = self._w_slow
        self.particles = particles
        self.log_weights = np.full(n, -math.log(n))

    @staticmethod
    def _mean_pose(particles: FloatArray, w: FloatArray) -> Pose2D:
        x = float(np.dot(w, particles[:, 0]))
        y = float(np.dot(w, particles[:, 1]))
        yaw = math.atan2(float(np.dot(w, np.sin(particles[:, 2]))), float(np.dot(w, np.cos(particles[:, 2]))))
        return Pose2D(x, y, yaw)

    def estimate(self) -> tuple[Pose2D, FloatArray]:
        """Weighted mean pose and ``(3, 3)`` covariance of the particles."""
        w = np.exp(self.log_weights - logsumexp(self.log_weights))
        mean = self._mean_pose(self.particles, w)
        d = np.column_stack(
            [
                self.particles[:, 0] - mean.x_m,
                self.particles[:, 1] - mean.y_m,
                wrap_angles(self.particles[:, 2] - mean.yaw_rad),
            ]
        )
        cov = (d * w[:, None]).T @ d
        return mean, np.asarray(cov, dtype=np.float64)

    def update(self, odom: Odometry, scans: Sequence[LaserScan]) -> LocalizationEstimate:
        """Run the filter for one odometry reading and the scans taken with it.

        The filter updates on the first call and whenever the odometry moved
        ``update_min_d_m`` or turned ``update_min_a_rad`` since the last update; otherwise
        the estimate of the last update is carried forward by the odometry increment
        ``delta = odom_last^-1 * odom`` and the particles are left alone. An update of the
        ``N`` particles ``x_i`` with normalised weights ``w_i``:

        1. moves every particle by ``delta`` with noise
           (:func:`~attendant.navigation.mcl_motion.sample_motion`; not on the first call);
        2. weighs them by the scans' ``B`` end points ``z_b`` (base frame, at most
           ``max_beams_per_scan`` per scan), with ``p`` the likelihood field
           (:mod:`~attendant.navigation.mcl_likelihood`)::

               ll_i = sum_b log p(z_b | x_i),   log w_i += likelihood_exponent * ll_i   (renormalised)

        3. updates the recovery averages ``w_slow``, ``w_fast``
           (:func:`~attendant.navigation.mcl_recovery.recovery_averages`) with the mean
           per-beam likelihood ``(1 / N) * sum_i exp(ll_i / B)``;
        4. resamples when ``ESS = 1 / sum_i w_i^2 < resample_ess_fraction * N`` or when the
           filter is lost (the best particle explains fewer than ``lost_inlier_fraction`` of
           the beams): ``max_particles`` low-variance draws, shuffled, cut to the KLD count
           ``n`` (:mod:`~attendant.navigation.mcl_resampling`); then ``m ~ Binomial(n, min(q, 1))``
           of them are replaced, ``round(m * injection_local_fraction)`` drawn around the mean
           pose and the rest uniformly over free space, where
           ``q = max(0, 1 - w_fast / w_slow)``, at least ``lost_injection_fraction`` while lost
           (:func:`~attendant.navigation.mcl_recovery.injection_fraction`); after an injection
           while not lost, ``w_fast = w_slow``. Weights are then uniform.

        The estimate is the weighted mean pose (the circular mean in yaw) with the weighted
        covariance of ``[x, y, yaw]`` about it (:meth:`estimate`).

        Raises :class:`UnknownMountError` for a scan whose scanner has no known mount
        (nothing is changed then).
        """
        if self.num_particles == 0:
            raise LocalizationError("call initialize() or initialize_global() before update()")
        for scan in scans:
            if scan.mount is None and scan.frame_id not in self.cfg.mounts:
                raise UnknownMountError(scan.frame_id)
        if self._at_update is not None:
            odom_last, estimate_last = self._at_update
            delta = odom_last.inverse().compose(odom.pose)
            if not (
                math.hypot(delta.x_m, delta.y_m) >= self.cfg.update_min_d_m
                or abs(delta.yaw_rad) >= self.cfg.update_min_a_rad
            ):
                pose = estimate_last.compose(delta)
                pose = Pose2D(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad))
                return LocalizationEstimate(odom.stamp_s, pose, self._cov, self.num_particles, False, self._inliers)
            self.motion_update(delta)
        self.measurement_update(scan_endpoints_base(scans, self.cfg.max_beams_per_scan, self.cfg.mounts))
        pose, cov = self.estimate()
        self._at_update = (odom.pose, pose)
        self._cov = cov
        return LocalizationEstimate(odom.stamp_s, pose, cov, self.num_particles, True, self._inliers)
