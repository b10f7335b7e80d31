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
Beams without an echo are skipped. All particles and beams are scored in one numpy
expression (``(N, B)`` end points and look-ups).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from attendant.navigation.errors import LocalizationError, UnknownMountError
from attendant.types import FloatArray, LaserScan, Odometry, Pose2D, wrap_angle, wrap_angles
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class MclConfig:
    """Parameters of :class:`MonteCarloLocalizer`; Nav2 AMCL's name and default in brackets.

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
        initial_std_xy_m: default spread of :meth:`MonteCarloLocalizer.initialize` (m)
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


def kld_sample_count(num_bins: NDArray[np.int64], error: float, z: float) -> NDArray[np.float64]:
    """Fox's KLD bound: particles needed for ``k`` occupied bins, any shape (Wilson-Hilferty)."""
    k = np.maximum(np.asarray(num_bins, dtype=np.float64), 2.0)
    a = 2.0 / (9.0 * (k - 1.0))
    return np.asarray((k - 1.0) / (2.0 * error) * (1.0 - a + np.sqrt(a) * z) ** 3, dtype=np.float64)


def low_variance_indices(weights: FloatArray, count: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """Systematic (low-variance) resampling: ``count`` indices drawn from normalised ``weights`` ``(N,)``."""
    cum = np.cumsum(weights)
    cum[-1] = 1.0
    u = (rng.random() + np.arange(count)) / count
    return np.asarray(np.searchsorted(cum, u, side="right"), dtype=np.int64).clip(0, weights.size - 1)


def logsumexp(values: FloatArray) -> float:
    """``log(sum(exp(values)))`` of a 1D array, computed stably."""
    m = float(np.max(values))
    return m + math.log(float(np.sum(np.exp(values - m))))


def _z_quantile(p: float) -> float:
    """Upper standard-normal quantile: ``z`` with ``P(Z <= z) = p``."""
    from scipy.stats import norm

    return float(norm.ppf(p))


class LikelihoodField:
    """Log-likelihood look-up of beam end points on a map (the sensor model's table).

    ``table`` is ``(H * f + 2, W * f + 2)`` with ``f = cfg.field_upsample``; its outer
    ring holds the random-only likelihood used for end points off the map.
    """

    def __init__(self, grid: OccupancyGrid, cfg: MclConfig) -> None:
        if not grid.occupied.any():
            raise LocalizationError("the map has no occupied cell: there is nothing to localise against")
        f = cfg.field_upsample
        occ = np.kron(grid.occupied.astype(np.uint8), np.ones((f, f), dtype=np.uint8)).astype(bool)
        sub = grid.resolution_m / f
        dist = np.asarray(ndimage.distance_transform_edt(~occ), dtype=np.float64) * sub
        surface = np.where(occ, 0.0, np.maximum(dist - 0.5 * sub, 0.0))
        surface = np.minimum(surface, cfg.max_obstacle_distance_m)
        range_max = 30.0
        floor = cfg.z_rand / range_max
        logp = np.log(cfg.z_hit * np.exp(-(surface**2) / (2.0 * cfg.sigma_hit_m**2)) + floor)
        self.table = np.pad(logp, 1, constant_values=math.log(floor))
        self.inlier = np.pad(surface <= cfg.inlier_distance_m, 1, constant_values=False)
        self.origin_x_m = grid.origin.x_m
        self.origin_y_m = grid.origin.y_m
        self.inv_cell = 1.0 / sub


@numba.njit(cache=True)
def _table_cell(
    x: float, y: float, x0_m: float, y0_m: float, inv_cell: float, max_iy: int, max_ix: int
) -> tuple[int, int]:
    """The padded table's cell ``(iy, ix)`` of the map point ``(x, y)``; off the map (or nan): the ring."""
    fx = np.floor((x - x0_m) * inv_cell) + 1.0
    fy = np.floor((y - y0_m) * inv_cell) + 1.0
    ix = int(min(fx, max_ix)) if fx >= 0.0 else 0  # nan fails the test
    iy = int(min(fy, max_iy)) if fy >= 0.0 else 0
    return iy, ix


@numba.njit(cache=True)
def _field_log_likelihoods(
    particles: FloatArray,
    points: FloatArray,
    table: FloatArray,
    inlier: NDArray[np.bool_],
    x0_m: float,
    y0_m: float,
    inv_cell: float,
) -> tuple[FloatArray, float]:
    """Summed log-likelihood ``(N,)`` of end points ``(B, 2)`` (base frame) seen from each particle ``(N, 3)``.

    ``table`` ``(H, W)`` is the padded field (see :class:`LikelihoodField`): an end point off
    the map (or not a number) reads its ring. Also the inlier share of the best particle.
    """
    max_iy, max_ix = table.shape[0] - 1, table.shape[1] - 1
    n, b = particles.shape[0], points.shape[0]
    ll = np.zeros(n)
    best, best_ll = 0, -math.inf
    for k in range(n):
        x, y, c, s = particles[k, 0], particles[k, 1], math.cos(particles[k, 2]), math.sin(particles[k, 2])
        total = 0.0
        for j in range(b):
            iy, ix = _table_cell(
                x + c * points[j, 0] - s * points[j, 1],
                y + s * points[j, 0] + c * points[j, 1],
                x0_m,
                y0_m,
                inv_cell,
                max_iy,
                max_ix,
            )
            total += table[iy, ix]
        ll[k] = total
        if total > best_ll:
            best, best_ll = k, total
    if b == 0:
        return ll, 0.0
    x, y, c, s = particles[best, 0], particles[best, 1], math.cos(particles[best, 2]), math.sin(particles[best, 2])
    hits = 0
    for j in range(b):
        iy, ix = _table_cell(
            x + c * points[j, 0] - s * points[j, 1],
            y + s * points[j, 0] + c * points[j, 1],
            x0_m,
            y0_m,
            inv_cell,
            max_iy,
            max_ix,
        )
        hits += inlier[iy, ix]
    return ll, hits / b


@functools.lru_cache(maxsize=32)
def beam_directions(num_beams: int, angle_min_rad: float, angle_increment_rad: float) -> tuple[FloatArray, FloatArray]:
    """Cosines and sines ``(N,)`` of a scanner's beam angles (a scanner's layout never changes)."""
    a = angle_min_rad + angle_increment_rad * np.arange(num_beams, dtype=np.float64)
    return np.cos(a), np.sin(a)


def even_subset(count: int, keep: int) -> NDArray[np.int64]:
    """``keep`` indices spread evenly over ``range(count)`` (first and last included), ``(keep,)``."""
    if keep <= 1:
        return np.zeros(min(keep, count), dtype=np.int64)
    i = np.arange(keep, dtype=np.int64)
    return (2 * i * (count - 1) + (keep - 1)) // (2 * (keep - 1))


def scan_endpoints_base(
    scans: Sequence[LaserScan], max_beams_per_scan: int, mounts: Mapping[str, Pose2D]
) -> FloatArray:
    """End points ``(B, 2)`` of the valid beams of ``scans`` in the base frame, subsampled per scan.

    Of each scan's valid beams at most ``max_beams_per_scan``, spread evenly, are kept.
    Raises :class:`UnknownMountError` for a scan whose mount is neither on the scan
    nor in ``mounts``.
    """
    chunks = []
    for scan in scans:
        mount = scan.mount if scan.mount is not None else mounts.get(scan.frame_id)
        if mount is None:
            raise UnknownMountError(scan.frame_id)
        valid = np.flatnonzero(scan.valid_mask())
        if valid.size == 0:
            continue
        if valid.size > max_beams_per_scan:
            valid = valid[even_subset(valid.size, max_beams_per_scan)]
        cos_a, sin_a = beam_directions(scan.num_beams, scan.angle_min_rad, scan.angle_increment_rad)
        r = scan.ranges_m[valid]
        x, y = r * cos_a[valid], r * sin_a[valid]
        c, s = math.cos(mount.yaw_rad), math.sin(mount.yaw_rad)
        out = np.empty((valid.size, 2))
        out[:, 0] = mount.x_m + c * x - s * y
        out[:, 1] = mount.y_m + s * x + c * y
        chunks.append(out)
    if not chunks:
        return np.zeros((0, 2))
    return np.vstack(chunks) if len(chunks) > 1 else chunks[0]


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
        self._z = _z_quantile(cfg.kld_confidence)
        self.particles = np.zeros((0, 3))
        self.log_weights = np.zeros(0)
        self._w_slow = 0.0
        self._w_fast = 0.0
        self._odom_at_update: Pose2D | None = None
        self._estimate_at_update: Pose2D | None = None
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
        self._odom_at_update = None
        self._estimate_at_update = None

    def _uniform(self, n: int) -> FloatArray:
        idx = self.rng.integers(0, self._free_xy.shape[0], n)
        jitter = self.rng.uniform(-0.5, 0.5, (n, 2)) * self.grid.resolution_m
        yaw = self.rng.uniform(-math.pi, math.pi, n)
        return np.column_stack([self._free_xy[idx] + jitter, yaw])

    def _local(self, n: int, centre: Pose2D) -> FloatArray:
        c = self.cfg
        x = centre.x_m + self.rng.normal(0.0, c.injection_local_std_xy_m, n)
        y = centre.y_m + self.rng.normal(0.0, c.injection_local_std_xy_m, n)
        yaw = wrap_angles(centre.yaw_rad + self.rng.normal(0.0, c.injection_local_std_yaw_rad, n))
        return np.column_stack([x, y, yaw])

    def motion_update(self, delta: Pose2D) -> None:
        """Move every particle by the odometry increment ``delta`` (base frame), with noise."""
        c = self.cfg
        n = self.num_particles
        trans = math.hypot(delta.x_m, delta.y_m)
        rot = abs(delta.yaw_rad)
        s_xy = c.alpha_trans_trans * trans + c.alpha_trans_rot * rot
        s_strafe = c.alpha_strafe * trans
        s_yaw = c.alpha_rot_rot * rot + c.alpha_rot_trans * trans
        heading = math.atan2(delta.y_m, delta.x_m) if trans > 1e-9 else 0.0
        along = self.rng.normal(0.0, 1.0, n) * s_xy
        across = self.rng.normal(0.0, 1.0, n) * (s_xy + s_strafe)
        dx = delta.x_m + along * math.cos(heading) - across * math.sin(heading)
        dy = delta.y_m + along * math.sin(heading) + across * math.cos(heading)
        dyaw = delta.yaw_rad + self.rng.normal(0.0, 1.0, n) * s_yaw
        yaw = self.particles[:, 2]
        cy, sy = np.cos(yaw), np.sin(yaw)
        out = np.empty_like(self.particles)
        out[:, 0] = self.particles[:, 0] + cy * dx - sy * dy
        out[:, 1] = self.particles[:, 1] + sy * dx + cy * dy
        out[:, 2] = wrap_angles(yaw + dyaw)
        self.particles = out

    def beam_log_likelihood(self, points_base: FloatArray) -> tuple[FloatArray, float]:
        """Per-particle summed log-likelihood ``(N,)`` of end points ``(B, 2)``, and the best particle's inlier share."""
        f = self.field
        ll, inliers = _field_log_likelihoods(
            np.ascontiguousarray(self.particles, dtype=np.float64),
            np.ascontiguousarray(points_base, dtype=np.float64),
            f.table,
            f.inlier,
            f.origin_x_m,
            f.origin_y_m,
            f.inv_cell,
        )
        return ll, inliers

    def measurement_update(self, points_base: FloatArray) -> None:
        """Weight particles by end points ``(B, 2)`` (base frame), then resample if needed."""
        c = self.cfg
        b = points_base.shape[0]
        if b == 0:
            return
        ll, self._inliers = self.beam_log_likelihood(points_base)
        self.log_weights = self.log_weights + c.likelihood_exponent * ll
        self.log_weights -= logsumexp(self.log_weights)
        per_beam = float(np.exp(logsumexp(ll / b) - math.log(ll.size)))
        if self._w_slow == 0.0:
            self._w_slow = self._w_fast = per_beam
        else:
            self._w_slow += c.recovery_alpha_slow * (per_beam - self._w_slow)
            self._w_fast += c.recovery_alpha_fast * (per_beam - self._w_fast)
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
        bx = np.floor(cand[:, 0] / c.kld_bin_xy_m).astype(np.int64)
        by = np.floor(cand[:, 1] / c.kld_bin_xy_m).astype(np.int64)
        byaw = np.floor((cand[:, 2] + math.pi) / c.kld_bin_yaw_rad).astype(np.int64)
        key = ((bx - bx.min()) * (int(by.max() - by.min()) + 1) + (by - by.min())) * 1024 + byaw
        _, first = np.unique(key, return_index=True)
        new_bin = np.zeros(idx.size, dtype=np.int64)
        new_bin[first] = 1
        k = np.cumsum(new_bin)
        need = kld_sample_count(k, c.kld_error, self._z)
        enough = np.flatnonzero(np.arange(1, idx.size + 1) >= need)
        n = int(enough[0]) + 1 if enough.size else idx.size
        n = int(np.clip(n, c.min_particles, c.max_particles))
        particles = cand[:n].copy()
        inject = 0.0
        if self._w_slow > 0:
            inject = max(0.0, 1.0 - self._w_fast / self._w_slow)
        if lost:
            inject = max(inject, c.lost_injection_fraction)
        m = int(self.rng.binomial(n, min(inject, 1.0))) if inject > 0 else 0
        if m:
            centre = self._mean_pose(particles, np.full(n, 1.0 / n))
            n_local = round(m * c.injection_local_fraction)
            fresh = np.vstack([self._local(n_local, centre), self._uniform(m - n_local)])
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

        The filter updates (motion, measurement, maybe resampling) on the first call
        and whenever the odometry moved ``update_min_d_m`` or turned
        ``update_min_a_rad`` since the last update; otherwise the pose of the last update
        is carried forward by odometry. Raises :class:`UnknownMountError` for a scan
        whose scanner has no known mount (nothing is changed then).
        """
        if self.num_particles == 0:
            raise LocalizationError("call initialize() or initialize_global() before update()")
        for scan in scans:
            if scan.mount is None and scan.frame_id not in self.cfg.mounts:
                raise UnknownMountError(scan.frame_id)
        last = self._odom_at_update
        delta = last.inverse().compose(odom.pose) if last is not None else Pose2D(0.0, 0.0, 0.0)
        due = last is None or (
            math.hypot(delta.x_m, delta.y_m) >= self.cfg.update_min_d_m
            or abs(delta.yaw_rad) >= self.cfg.update_min_a_rad
        )
        if due:
            if last is not None:
                self.motion_update(delta)
            self.measurement_update(scan_endpoints_base(scans, self.cfg.max_beams_per_scan, self.cfg.mounts))
            pose, cov = self.estimate()
            self._odom_at_update = odom.pose
            self._estimate_at_update = pose
            self._cov = cov
            return LocalizationEstimate(odom.stamp_s, pose, cov, self.num_particles, True, self._inliers)
        previous = self._estimate_at_update if self._estimate_at_update is not None else self.estimate()[0]
        pose = previous.compose(delta)
        pose = Pose2D(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad))
        return LocalizationEstimate(odom.stamp_s, pose, self._cov, self.num_particles, False, self._inliers)
