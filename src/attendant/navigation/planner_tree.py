"""The node store of the kinodynamic planner's search tree.

A node is a state of the omnidirectional base, position ``(2,)`` (m) and velocity
``(2,)`` (m/s) in the map frame, reached at time ``t`` (s, from the start of the plan)
by the motion segment from its parent: the segment's samples, one per integration step,
end at the node's state.
"""

from __future__ import annotations

import numpy as np

from attendant.types import FloatArray


class SearchTree:
    """Nodes of the search tree, stored as growing lists, the root (index 0) at the start state.

    Attributes:
        pos: node positions, each ``(2,)`` (m).
        vel: node velocities, each ``(2,)`` (m/s).
        t: node times (s); the root's is 0.
        parent: each node's parent index; the root's is -1.
        seg_p: positions ``(S, 2)`` (m) of the segment from the parent, one per step,
            the last one the node's; ``(0, 2)`` for the root.
        seg_v: velocities ``(S, 2)`` (m/s) of that segment.
    """

    def __init__(self, p0: FloatArray, v0: FloatArray) -> None:
        """A tree holding only the root at position ``p0`` ``(2,)`` (m) and velocity ``v0`` ``(2,)`` (m/s)."""
        self.pos: list[FloatArray] = [p0.copy()]
        self.vel: list[FloatArray] = [v0.copy()]
        self.t: list[float] = [0.0]
        self.parent: list[int] = [-1]
        self.seg_p: list[FloatArray] = [np.zeros((0, 2))]
        self.seg_v: list[FloatArray] = [np.zeros((0, 2))]
        self._xy = np.zeros((64, 2))
        self._xy[0] = p0

    def add(self, parent: int, seg_p: FloatArray, seg_v: FloatArray, dt_s: float) -> int:
        """Append the node reached from ``parent`` by a segment; returns the new node's index.

        ``seg_p`` (m) and ``seg_v`` (m/s) are ``(S, 2)``, one sample every ``dt_s`` (s); the node
        takes the segment's last state, at time ``t[parent] + S * dt_s``.
        """
        self.pos.append(seg_p[-1].copy())
        self.vel.append(seg_v[-1].copy())
        self.t.append(self.t[parent] + seg_p.shape[0] * dt_s)
        self.parent.append(parent)
        self.seg_p.append(seg_p)
        self.seg_v.append(seg_v)
        n = len(self.pos)
        if n > self._xy.shape[0]:
            self._xy = np.vstack([self._xy, np.zeros_like(self._xy)])
        self._xy[n - 1] = seg_p[-1]
        return n - 1

    def nearest(self, xy: FloatArray) -> int:
        """Index of the node closest to ``xy`` ``(2,)`` (m)."""
        d = self._xy[: len(self.pos)] - xy
        return int(np.argmin(d[:, 0] ** 2 + d[:, 1] ** 2))

    def branch(self, node: int) -> list[int]:
        """Node indices from the root to ``node``."""
        out = []
        while node >= 0:
            out.append(node)
            node = self.parent[node]
        return out[::-1]

    def __len__(self) -> int:
        """Nodes in the tree."""
        return len(self.pos)
