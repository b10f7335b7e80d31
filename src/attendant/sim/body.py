"""A simulated person's body and gait, drawn per episode: speed, size, step frequency, legs, torso outline."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attendant.sim.config import HumanConfig
from attendant.types import FloatArray
from attendant.world.scenario import PersonSpec


@dataclass(frozen=True)
class PersonParams:
    """One person's body and gait, drawn per episode (see :func:`sample_params`)."""

    speed_mps: float
    body_scale: float
    step_frequency_hz: float
    leg_radius_m: float
    torso_half_width_m: float
    torso_half_depth_m: float
    leg_spacing_m: float
    knee_forward_m: float


def sample_params(spec: PersonSpec, cfg: HumanConfig, rng: np.random.Generator) -> PersonParams:
    """Draw a person's variation from ``rng`` (always the same number of draws per person)."""
    speed, scale, freq, leg = (
        float(rng.uniform(*r))
        for r in (cfg.speed_range_mps, cfg.body_scale_range, cfg.step_frequency_range_hz, cfg.leg_radius_range_m)
    )
    speed = spec.speed_mps if spec.speed_mps is not None else speed
    scale = spec.body_scale if spec.body_scale is not None else scale
    return PersonParams(
        speed_mps=speed,
        body_scale=scale,
        step_frequency_hz=freq,
        leg_radius_m=leg,
        torso_half_width_m=cfg.torso_width_m * scale / 2.0,
        torso_half_depth_m=cfg.torso_depth_m * scale / 2.0,
        leg_spacing_m=cfg.leg_spacing_m * scale,
        knee_forward_m=cfg.knee_forward_m * scale,
    )


def torso_outline(half_width_m: float, half_depth_m: float, vertices: int) -> FloatArray:
    """An ellipse polygon ``(V, 2)`` in the body frame (x forward, y left), clockwise."""
    a = -np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    return np.stack([half_depth_m * np.cos(a), half_width_m * np.sin(a)], axis=1)
