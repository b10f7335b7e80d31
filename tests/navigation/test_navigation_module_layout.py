"""The planner's and the localiser's parts: the names of the old module paths, and the small pieces on their own."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from attendant.navigation.mcl_config import MclConfig
from attendant.navigation.mcl_recovery import injection_fraction, recovery_averages
from attendant.navigation.mcl_resampling import kld_particle_count, kld_sample_count
from attendant.navigation.planner_tree import SearchTree

MOVED = {
    "attendant.navigation.planner": {
        "PlannerConfig": "planner_config",
        "pull_polyline": "planner_refinement",
        "pursuit_timing": "planner_refinement",
        "segment_clear": "planner_refinement",
        "shortcut_polyline": "planner_refinement",
        "trajectory_from_samples": "planner_refinement",
    },
    "attendant.navigation.localization": {
        "LikelihoodField": "mcl_likelihood",
        "MclConfig": "mcl_config",
        "beam_directions": "scan_geometry",
        "even_subset": "scan_geometry",
        "kld_sample_count": "mcl_resampling",
        "logsumexp": "mcl_resampling",
        "low_variance_indices": "mcl_resampling",
        "scan_endpoints_base": "scan_geometry",
    },
}
"""Names that moved out of the planner and localisation modules, by old module: their new module."""


@pytest.mark.parametrize("old", sorted(MOVED))
def test_moved_names_are_still_importable_from_the_old_path(old: str) -> None:
    module = importlib.import_module(old)
    exported = set(module.__all__)
    for name, new in MOVED[old].items():
        assert name in exported, name
        assert getattr(module, name) is getattr(importlib.import_module(f"attendant.navigation.{new}"), name), name
    for name in exported:
        assert hasattr(module, name), name


def test_search_tree_keeps_times_parents_and_branches() -> None:
    tree = SearchTree(np.array([0.0, 0.0]), np.array([0.0, 0.0]))
    seg = np.array([[0.1, 0.0], [0.3, 0.0]])
    a = tree.add(0, seg, np.ones((2, 2)), 0.1)
    for k in range(100):  # past the initial capacity of the position index
        tree.add(a, seg + np.array([0.0, 0.01 * (k + 1)]), np.ones((2, 2)), 0.1)
    b = tree.add(a, np.array([[0.3, 5.0]]), np.zeros((1, 2)), 0.1)
    assert len(tree) == 103 and tree.t[a] == pytest.approx(0.2) and tree.t[b] == pytest.approx(0.3)
    assert tree.branch(b) == [0, a, b]
    assert tree.nearest(np.array([0.3, 4.9])) == b
    assert tree.nearest(np.array([-1.0, 0.0])) == 0


def test_recovery_averages_start_at_the_first_measurement_then_follow_it() -> None:
    cfg = MclConfig(recovery_alpha_slow=0.1, recovery_alpha_fast=0.5)
    assert recovery_averages(0.0, 0.0, 0.4, cfg) == (0.4, 0.4)
    slow, fast = recovery_averages(0.4, 0.4, 0.2, cfg)
    assert slow == pytest.approx(0.38) and fast == pytest.approx(0.3)
    assert injection_fraction(slow, fast, False, cfg) == pytest.approx(1.0 - 0.3 / 0.38)
    assert injection_fraction(0.3, 0.4, False, cfg) == 0.0  # improving: nothing injected
    assert injection_fraction(0.0, 0.0, True, cfg) == cfg.lost_injection_fraction


def test_kld_count_is_the_first_count_the_bound_covers_within_the_limits() -> None:
    cfg = MclConfig(min_particles=50, max_particles=3000)
    rng = np.random.default_rng(0)
    z = 2.326
    # All in one bin (away from bin edges): the bound for k = 1 (taken as 2) bins.
    tight = np.column_stack([1.2 + rng.normal(0.0, 0.01, (3000, 2)), 0.5 + rng.normal(0.0, 0.01, 3000)])
    one_bin = float(kld_sample_count(np.array([1]), cfg.kld_error, z)[0])
    assert kld_particle_count(tight, cfg, z) == int(np.ceil(one_bin))
    assert kld_particle_count(tight, MclConfig(min_particles=500, max_particles=3000), z) == 500
    # Spread over the whole room: many bins, so many more particles, up to the ceiling.
    wide = np.column_stack([rng.uniform(0.0, 8.0, (3000, 2)), rng.uniform(-np.pi, np.pi, 3000)])
    assert 10 * one_bin < kld_particle_count(wide, cfg, z) <= 3000
    assert kld_particle_count(wide, MclConfig(min_particles=50, max_particles=400), z) == 400
