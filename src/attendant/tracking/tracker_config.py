"""Parameters of the multi-person tracker (:class:`~attendant.tracking.tracker.PeopleTracker`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from attendant.tracking import ukf
from attendant.tracking.existence import ExistenceConfig
from attendant.tracking.measurements import MeasurementConfig
from attendant.tracking.motion import STATE_DIM, MotionConfig
from attendant.validation import require_non_negative, require_positive


@dataclass(frozen=True)
class TrackerConfig:
    """Parameters of :class:`~attendant.tracking.tracker.PeopleTracker`.

    Attributes:
        motion: process model and noise; measurement: measurement noise, leg pairing.
        sigma: unscented transform scaling.
        gate_chi2: Mahalanobis gate (chi-square, 2 dof; 13.8 is the 99.9 % quantile).
        max_gate_distance_m: Euclidean cap (m) on a person detection's association with a track
            (plus ``gate_growth_mps`` times the time since it was measured). In simulation a
            person's own paired detections fell within 0.25 m of their track's prediction (p99
            0.18 m), but a 0.3 m cap made the re-lock benchmark worse (detections left over
            became new tracks the lock handed the target to; ``docs/tracking.md``).
        gate_growth_mps: the cap grows by this much per second a track has coasted.
        use_log_det_cost: association cost ``d2 + ln det S`` (else ``d2``).
        leg_spread_std_m: how far a leg strays from its person's centre (std, m), in the
            gate of the leg-to-track assignment.
        leg_gate_distance_m: Euclidean cap of a leg-to-track association.
        yaw_gate_distance_m: a torso yaw is given to the nearest track within this.
        person_positions: person detections measure position (else only torso yaw; use
            when the same scan's legs are given as leg detections too).
        tentative_person_cost: person detections are given to all tracks in one assignment,
            a tentative track paying this much more (dimensionless, in units of the cost
            ``d2 + ln det S``) than a confirmed one: a bystander's new track keeps their
            detection from the target's coasting track, whose wide prediction costs more
            (``ln det S``). ``None``: confirmed tracks are served first, tentative ones from
            what is left.
        shadow_margin_m: a coasting track takes no person detection that lies, seen from the sensor
            (the detections' frame's origin), this much (m) nearer than its prediction, where it
            was last measured and where it would be had it walked on, within ``shadow_width_m``
            (m) of its line of sight: that is whoever hides the person
            (:func:`~attendant.tracking.association.shadowed`).
            Legs are not tested (a person's near leg lies up to a stride in front of them).
            ``None``: no such test.
        coasting_blocks_births: a track that missed this scan keeps new tracks
            ``new_track_min_separation_m`` away too (else only the measured ones do: a coasting
            track's prediction drifts, and the person it drifts onto must get their own track).
        confirm_hits: hits that confirm a tentative track.
        tentative_max_misses: consecutive misses that delete a tentative track.
        max_coast_s: a track without a measurement for longer is deleted (occlusions up to
            this long are bridged).
        max_position_std_m: a track whose position uncertainty exceeds this is deleted.
        init_speed_std_mps: velocity uncertainty of a new track (it starts at rest).
        init_yaw_std_rad: yaw uncertainty of a new track without a torso measurement.
        new_track_min_separation_m: no track starts this close to an existing one.
        min_birth_score: only detections scoring at least this start tracks; weaker ones
            (down to ``measurement.min_score``) only update existing tracks, which keeps
            people tracked through scans where the detector is unsure of them.
        moving_speed_mps: from this speed on, the walking direction resolves torso yaw.
        max_tracks: cap on the number of tracks (bounded time with clutter).
        max_robot_speed_mps, max_robot_turn_radps, jump_tolerance_m, jump_tolerance_rad:
            a pose change beyond ``speed * dt + tolerance`` is an odometry jump.
        existence: the test of whether a track is a person; its probability is the
            tracks' ``confidence``.
        fixed_frame_id: frame name of the tracks when a sensor pose is given.
    """

    motion: MotionConfig = field(default_factory=MotionConfig)
    measurement: MeasurementConfig = field(default_factory=MeasurementConfig)
    sigma: ukf.SigmaPointConfig = field(default_factory=ukf.SigmaPointConfig)
    gate_chi2: float = 13.8
    max_gate_distance_m: float = 0.45
    gate_growth_mps: float = 0.3
    use_log_det_cost: bool = True
    leg_spread_std_m: float = 0.15
    leg_gate_distance_m: float = 0.6
    yaw_gate_distance_m: float = 0.5
    person_positions: bool = True
    tentative_person_cost: float | None = 2.0
    shadow_margin_m: float | None = 0.3
    shadow_width_m: float = 0.4
    coasting_blocks_births: bool = False
    confirm_hits: int = 3
    tentative_max_misses: int = 1
    max_coast_s: float = 2.5
    max_position_std_m: float = 3.0
    init_speed_std_mps: float = 1.0
    init_yaw_std_rad: float = 1.0
    new_track_min_separation_m: float = 0.45
    min_birth_score: float = 0.5
    moving_speed_mps: float = 0.3
    max_tracks: int = 100
    max_robot_speed_mps: float = 3.0
    max_robot_turn_radps: float = 4.0
    jump_tolerance_m: float = 0.3
    jump_tolerance_rad: float = 0.5
    existence: ExistenceConfig = field(default_factory=ExistenceConfig)
    fixed_frame_id: str = "odom"

    def __post_init__(self) -> None:
        require_positive(
            self,
            "gate_chi2",
            "max_gate_distance_m",
            "leg_spread_std_m",
            "leg_gate_distance_m",
            "yaw_gate_distance_m",
            "shadow_width_m",
            "max_coast_s",
            "max_position_std_m",
            "init_speed_std_mps",
            "init_yaw_std_rad",
            "max_robot_speed_mps",
            "max_robot_turn_radps",
        )
        require_non_negative(self, "new_track_min_separation_m", "moving_speed_mps", "gate_growth_mps")
        for name in ("shadow_margin_m", "tentative_person_cost"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be >= 0 and finite, or None, got {value}")
        if self.confirm_hits < 1 or self.tentative_max_misses < 0 or self.max_tracks < 1:
            raise ValueError("need confirm_hits >= 1, tentative_max_misses >= 0, max_tracks >= 1")
        if not (0.0 <= self.min_birth_score <= 1.0):
            raise ValueError(f"min_birth_score must lie in [0, 1], got {self.min_birth_score}")
        if self.init_yaw_std_rad * math.sqrt(STATE_DIM + self.sigma.kappa) >= math.pi:
            raise ValueError("init_yaw_std_rad too large: yaw sigma points would wrap around")
