"""Growth of the kinodynamic planner's search tree: sampling, extension and connection to the goal.

Positions are ``(2,)`` or ``(..., 2)`` arrays in the map frame (m), velocities likewise
(m/s), times in seconds from the start of the plan. The motions are those of
:mod:`attendant.navigation.motion` (velocity targets held under speed and acceleration
limits); every step of every motion is checked by a
:class:`~attendant.navigation.collision.CollisionChecker` in (x, y, t).
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numpy.typing import NDArray

from attendant.navigation.arrival_field import ArrivalField
from attendant.navigation.collision import CollisionChecker
from attendant.navigation.motion import arrive_rollout, rollout
from attendant.navigation.planner_config import PlannerConfig
from attendant.navigation.planner_refinement import trajectory_from_samples
from attendant.navigation.planner_tree import SearchTree
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray


def expansion_controls(
    cfg: PlannerConfig, node_p: FloatArray, field: ArrivalField, toward: FloatArray | None, rng: np.random.Generator
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Velocity targets ``(K, 2)`` (m/s) and arrive-row mask ``(K,)`` for one expansion of the node at ``node_p``.

    ``K = 3 + cfg.num_random_controls``. The base direction is the field's steepest descent
    ``-grad T`` at ``node_p``, or the direction to ``toward`` ``(2,)`` when the expansion
    explores towards a sample (uniform in ``[-pi, pi)`` when that direction is null). With
    ``d`` the straight distance to the goal, speeds are capped by::

        cap = min(v_max, sqrt(2 * brake * d))

    so that nodes near the goal can still stop there. Rows: the descent at ``cap``; the
    braking arrival at the goal (the only arrive row); a stop (target 0); then random
    controls at angle ``base + N(0, angle_noise_rad)`` and speed ``cap * U(0.3, 1)``.
    """
    if toward is None:
        g = field.gradient_at(node_p[None, :])[0]
        direction = -g
    else:
        direction = toward - node_p
    norm = float(np.hypot(*direction))
    base = math.atan2(direction[1], direction[0]) if norm > 1e-9 else float(rng.uniform(-math.pi, math.pi))
    angles = base + rng.normal(0.0, cfg.angle_noise_rad, cfg.num_random_controls)
    to_goal = float(np.hypot(*(field.goal_xy_m - node_p)))
    cap = min(cfg.max_speed_mps, math.sqrt(2.0 * cfg.brake_mps2 * to_goal))
    speeds = cap * rng.uniform(0.3, 1.0, cfg.num_random_controls)
    rand = np.stack([speeds * np.cos(angles), speeds * np.sin(angles)], axis=1)
    descent = cap * np.array([[math.cos(base), math.sin(base)]])
    targets = np.vstack([descent, np.zeros((1, 2)), np.zeros((1, 2)), rand])
    arrive = np.zeros(targets.shape[0], dtype=bool)
    arrive[1] = True
    return targets, arrive


def connect_to_goal(
    cfg: PlannerConfig, tree: SearchTree, node: int, goal_xy: FloatArray, checker: CollisionChecker
) -> int:
    """Try to finish at ``goal_xy`` from ``node`` with the braking arrival law; the new goal node's index or -1.

    Only nodes within ``cfg.connect_radius_m`` of the goal try. The arrival is rolled out for
    at most ``cfg.connect_time_s`` and cut at its first sample within ``goal_tolerance_m`` of
    the goal slower than ``goal_speed_mps``; it must pass ``checker`` up to there.
    """
    if float(np.hypot(*(tree.pos[node] - goal_xy))) > cfg.connect_radius_m:
        return -1
    n = math.ceil(cfg.connect_time_s / cfg.integration_step_s)
    pos, vel = arrive_rollout(
        tree.pos[node],
        tree.vel[node],
        goal_xy,
        n,
        cfg.integration_step_s,
        cfg.max_speed_mps,
        cfg.max_accel_mps2,
        cfg.brake_mps2,
    )
    at_goal = (np.hypot(*(pos - goal_xy).T) <= cfg.goal_tolerance_m) & (
        np.hypot(vel[:, 0], vel[:, 1]) <= cfg.goal_speed_mps
    )
    hits = np.flatnonzero(at_goal)
    if hits.size == 0:
        return -1
    cut = int(hits[0]) + 1
    times = tree.t[node] + cfg.integration_step_s * np.arange(1, cut + 1, dtype=np.float64)
    if not bool(np.all(checker.valid(pos[:cut], times))):
        return -1
    return tree.add(node, pos[:cut], vel[:cut], cfg.integration_step_s)


def grow_tree(
    cfg: PlannerConfig,
    p0: FloatArray,
    v0: FloatArray,
    goal_xy: FloatArray,
    field: ArrivalField,
    checker: CollisionChecker,
    rng: np.random.Generator,
    budget: int,
) -> tuple[Trajectory | None, int, int]:
    """Grow a tree of feasible motions from ``(p0, v0)`` until a node is at rest at ``goal_xy``.

    Nodes are ranked by the time so far ``t`` plus the weighted time to go read from the
    arrival-time field ``T``::

        f(node) = t + w * T(p),   w = cfg.heuristic_weight

    Each of at most ``budget`` expansions picks a node: once the tree has more than its
    root, with probability ``exploration_probability`` it draws a cell centre ``q`` of the
    promising region ``{T <= promising_slack * T(p0) + 1 s}`` and expands the node nearest
    ``q`` towards it; otherwise it pops the open node of least ``f``. The node is extended by
    the controls of :func:`expansion_controls`, each held for
    ``n = round(control_duration_s / dt)`` steps of ``dt = integration_step_s``:

    - a control whose every step so far is valid and which reaches the goal (within
      ``goal_tolerance_m``, slower than ``goal_speed_mps``) ends the search there;
    - every control valid at all ``n`` steps whose end ``(x, y)`` at time ``t_end`` falls in a
      new cell ``(floor(x / visited_cell_m), floor(y / visited_cell_m), floor(t_end / visited_time_s))``
      with finite ``T`` becomes an open node;
    - the new node of least ``T`` tries :func:`connect_to_goal`; success ends the search.

    Returns the trajectory of the goal node's branch (None if the search failed), the
    expansions made and the nodes in the tree.
    """
    dt = cfg.integration_step_s
    n_steps = max(1, round(cfg.control_duration_s / dt))
    tree = SearchTree(p0, v0)
    t_start = float(field.time_at(p0[None, :])[0])
    heap: list[tuple[float, int]] = [(cfg.heuristic_weight * t_start, 0)]
    visited: set[tuple[int, int, int]] = set()
    promising = np.argwhere(field.time_s <= cfg.promising_slack * t_start + 1.0)
    cell_origin = field.origin_xy_m + 0.5 * field.resolution_m
    expansions = 0
    goal_node = -1
    while expansions < budget and goal_node < 0:
        toward: FloatArray | None = None
        if len(tree) > 1 and rng.random() < cfg.exploration_probability and promising.size:
            iy, ix = promising[int(rng.integers(promising.shape[0]))]
            sample = cell_origin + field.resolution_m * np.array([ix, iy], dtype=np.float64)
            node = tree.nearest(sample)
            toward = sample
        elif heap:
            _, node = heapq.heappop(heap)
        else:
            break
        expansions += 1
        targets, arrive = expansion_controls(cfg, tree.pos[node], field, toward, rng)
        pos, vel = rollout(
            tree.pos[node],
            tree.vel[node],
            targets,
            arrive,
            goal_xy,
            n_steps,
            dt,
            cfg.max_speed_mps,
            cfg.max_accel_mps2,
            cfg.brake_mps2,
        )
        times = tree.t[node] + dt * np.arange(1, n_steps + 1, dtype=np.float64)
        ok = checker.valid(pos, times[None, :])
        dist_goal = np.hypot(pos[..., 0] - goal_xy[0], pos[..., 1] - goal_xy[1])
        at_goal = (dist_goal <= cfg.goal_tolerance_m) & (np.hypot(vel[..., 0], vel[..., 1]) <= cfg.goal_speed_mps)
        reach = at_goal & np.cumprod(ok, axis=1).astype(bool)
        hit_rows = np.flatnonzero(reach.any(axis=1))
        if hit_rows.size:
            k = int(hit_rows[0])
            cut = int(np.flatnonzero(reach[k])[0]) + 1
            goal_node = tree.add(node, pos[k, :cut], vel[k, :cut], dt)
            break
        rows = np.flatnonzero(ok.all(axis=1))
        if rows.size == 0:
            continue
        ends = pos[rows, -1]
        h = field.time_at(ends)
        cells = np.floor(ends / cfg.visited_cell_m).astype(np.int64)
        t_bin = math.floor(times[-1] / cfg.visited_time_s)
        best_child, best_h = -1, math.inf
        for r, k in enumerate(rows.tolist()):
            key = (int(cells[r, 0]), int(cells[r, 1]), t_bin)
            if key in visited or not math.isfinite(float(h[r])):
                continue
            visited.add(key)
            child = tree.add(node, pos[k], vel[k], dt)
            heapq.heappush(heap, (tree.t[child] + cfg.heuristic_weight * float(h[r]), child))
            if float(h[r]) < best_h:
                best_child, best_h = child, float(h[r])
        if best_child >= 0:
            goal_node = connect_to_goal(cfg, tree, best_child, goal_xy, checker)
    if goal_node < 0:
        return None, expansions, len(tree)
    branch = tree.branch(goal_node)[1:]
    seg_p = np.vstack([tree.seg_p[i] for i in branch])
    seg_v = np.vstack([tree.seg_v[i] for i in branch])
    return trajectory_from_samples(p0, v0, seg_p, seg_v, dt), expansions, len(tree)
