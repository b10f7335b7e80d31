"""The HCRF's inference as one compiled loop: ``log sum_h exp Psi(y, h, x)`` per class of each window.

The NumPy forward pass in :mod:`attendant.recognition.hcrf` runs on whole batches and is what
training needs; for one window at a time, as the online recogniser scores them, its array calls
cost more than the arithmetic (about 150 us a window). :func:`class_log_partition` does the same
sums in a numba-compiled loop (a few us a window): node features of the frames ``t - r .. t + r``
(clamped at the ends), node potentials, and the forward recursion in log space with a max shift
per step. ``tests/recognition/test_recognition_hcrf.py`` checks it against the NumPy pass.
"""

from __future__ import annotations

import numba
import numpy as np

from attendant.types import FloatArray


@numba.njit(cache=True)
def class_log_partition(
    z: FloatArray,
    node_weights: FloatArray,
    class_weights: FloatArray,
    transition_weights: FloatArray,
    radius: int,
    normalise: bool,
) -> FloatArray:  # pragma: no cover - compiled
    """``log sum_h exp Psi(y, h, x)`` for each window and class, shape ``(n, Y)``; with ``normalise``, ``log P(y | x)``.

    Args:
        z: standardised windows, shape ``(n, T, d)``.
        node_weights: ``W``, shape ``(H, (2 r + 1) d)``, ordered by offset ``-r .. r`` then feature.
        class_weights: ``C``, shape ``(Y, H)``.
        transition_weights: ``E``, shape ``(Y, H, H)``; ``[y, a, c]`` scores ``h_t = a -> h_{t+1} = c``.
        radius: ``r``, the neighbours on each side a node sees.
    """
    n, steps, d = z.shape
    n_hidden = node_weights.shape[0]
    n_classes = class_weights.shape[0]
    out = np.empty((n, n_classes))
    node = np.empty((steps, n_hidden))
    alpha = np.empty(n_hidden)
    nxt = np.empty(n_hidden)
    for i in range(n):
        for t in range(steps):
            for h in range(n_hidden):
                acc = 0.0
                for k in range(2 * radius + 1):
                    src = min(max(t + k - radius, 0), steps - 1)
                    for f in range(d):
                        acc += node_weights[h, k * d + f] * z[i, src, f]
                node[t, h] = acc
        for y in range(n_classes):
            for h in range(n_hidden):
                alpha[h] = node[0, h] + class_weights[y, h]
            for t in range(1, steps):
                for c in range(n_hidden):
                    m = -np.inf
                    for a in range(n_hidden):
                        v = alpha[a] + transition_weights[y, a, c]
                        if v > m:
                            m = v
                    s = 0.0
                    for a in range(n_hidden):
                        s += np.exp(alpha[a] + transition_weights[y, a, c] - m)
                    nxt[c] = m + np.log(s) + node[t, c] + class_weights[y, c]
                alpha[:] = nxt
            m = alpha.max()
            out[i, y] = m + np.log(np.sum(np.exp(alpha - m)))
        if normalise:
            m = out[i].max()
            out[i] -= m + np.log(np.sum(np.exp(out[i] - m)))
    return out
