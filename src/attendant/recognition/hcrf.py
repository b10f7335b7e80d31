"""A Hidden Conditional Random Field (Quattoni et al. 2007) for fixed-length sequences.

Label ``y`` in a set of classes ``Y``, observations ``x_1..x_T`` (``d`` features each),
hidden states ``h_1..h_T`` from one set ``H`` shared by all classes. The potential is

    Psi(y, h, x) = sum_t phi(x, t) . W[h_t]  +  sum_t C[y, h_t]  +  sum_t E[y, h_t, h_{t+1}]

with ``phi(x, t)`` the standardised features of the frames ``t - r .. t + r`` (a window
of neighbouring frames, clamped at the ends), ``W`` the node weights ``(H, (2r+1) d)``,
``C`` the class-state weights ``(Y, H)`` and ``E`` the transition weights ``(Y, H, H)``.

    P(y | x) = sum_h exp Psi(y, h, x) / sum_{y', h} exp Psi(y', h, x)

``log sum_h exp Psi(y, h, x)`` is one forward pass per class on the chain: in training
(:func:`chain_forward_backward`) the potentials are exponentiated once after subtracting
their maxima, the messages are renormalised at every step and the log normalisers summed,
so the log partition is exact and accumulated in log space without overflow; prediction
runs the same recursion window by window in a compiled loop
(:mod:`attendant.recognition.hcrf_kernel`). Training minimises the L2-regularised negative conditional log-likelihood

    L(theta) = - sum_i log P(y_i | x_i) + (l2 / 2) ||theta||^2

whose gradient is, for every parameter, the expected feature count under
``P(y, h | x_i)`` minus that under ``P(h | y_i, x_i)`` (from forward-backward marginals),
plus ``l2 * theta``. The problem is not convex: L-BFGS-B runs from several random
starts and the lowest objective wins. All sequences of one call share one length, so
the forward-backward recursions run on whole batches ``(Y, T, H, n)`` at once (the
sequence axis last, contiguous).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from attendant.errors import InputFileError
from attendant.recognition.hcrf_kernel import class_log_partition
from attendant.types import FloatArray

MODEL_FORMAT = "attendant.hcrf"
"""The ``format`` field of a saved model."""

MODEL_VERSION = 1
"""The version of the saved-model layout this code reads and writes."""


def logsumexp(a: FloatArray, axis: int) -> FloatArray:
    """``log(sum(exp(a), axis))`` without overflow; ``-inf`` where every entry is ``-inf``."""
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    out = np.log(np.sum(np.exp(a - m), axis=axis)) + np.squeeze(m, axis=axis)
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class ChainMarginals:
    """Result of :func:`chain_forward_backward` for ``B`` chain models over ``n`` sequences.

    Arrays put the sequence axis last (``n`` contiguous), which is what makes the
    recursions fast on batches of short chains.

    Attributes:
        log_partition: ``log sum_h exp score(h)``, shape ``(B, n)``.
        node: ``P(h_t = a)``, shape ``(B, T, H, n)``.
        transition_factor: ``exp(transition - max transition)``, shape ``(B, H, H)``.
        left: normalised forward messages at ``t = 0 .. T-2``, shape ``(B, T-1, H, n)``.
        right: the matching backward factors at ``t + 1``, shape ``(B, T-1, H, n)``, so that
            ``P(h_t = a, h_{t+1} = c) = left[t, a] * transition_factor[a, c] * right[t, c]``.
    """

    log_partition: FloatArray
    node: FloatArray
    transition_factor: FloatArray
    left: FloatArray
    right: FloatArray

    def edge(self) -> FloatArray:
        """``P(h_t = a, h_{t+1} = c)``, shape ``(B, T-1, H, H, n)``."""
        return np.asarray(
            self.left[:, :, :, None, :] * self.transition_factor[:, None, :, :, None] * self.right[:, :, None, :, :]
        )

    def expected_edge_counts(self, weights: FloatArray) -> FloatArray:
        """``sum_{t, n} weights[b, n] P(h_t = a, h_{t+1} = c)``, shape ``(B, H, H)``.

        ``weights`` has shape ``(B, n)``; the full edge marginals are never formed.
        """
        counts = np.einsum("btan,btcn->bac", self.left * weights[:, None, None, :], self.right)
        return np.asarray(counts * self.transition_factor)


def _shifted_exp(unary: FloatArray, transition: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``exp`` of the potentials shifted by their maxima (every factor <= 1, no overflow).

    Returns ``(q (B, T, H, n), a (B, H, H), log_shift (B, n))`` with ``log_shift`` the
    total log of the removed maxima over a chain of ``T`` nodes and ``T - 1`` edges.
    """
    n_steps = unary.shape[1]
    u_max = np.max(unary, axis=2, keepdims=True)
    e_max = np.max(transition, axis=(1, 2))
    q = np.exp(unary - u_max)
    a = np.exp(transition - e_max[:, None, None])
    log_shift = np.sum(u_max[:, :, 0, :], axis=1) + (n_steps - 1) * e_max[:, None]
    return q, a, log_shift


def chain_forward_backward(unary: FloatArray, transition: FloatArray) -> ChainMarginals:
    """Exact forward-backward on linear chains, normalised at every step.

    The potentials are exponentiated once, shifted by their maxima so that no factor
    exceeds 1; the forward messages are renormalised at each step and the logs of the
    normalisers summed, so the log partition function is accumulated in log space and
    nothing overflows or underflows for any finite potentials of moderate range.

    Args:
        unary: node log-potentials, shape ``(B, T, H, n)`` (``B`` models, ``n`` sequences).
        transition: edge log-potentials of each model, shape ``(B, H, H)``; entry
            ``[b, a, c]`` scores ``h_t = a -> h_{t+1} = c``.

    Returns:
        The log partition function, node marginals and the factors of the edge marginals.
    """
    n_steps = unary.shape[1]
    q, a, log_shift = _shifted_exp(unary, transition)
    a_t = a.transpose(0, 2, 1)
    alpha = np.empty_like(q)
    beta = np.empty_like(q)
    scale = np.empty((q.shape[0], n_steps, q.shape[3]))
    message = q[:, 0]
    for t in range(n_steps):
        if t > 0:
            message = (a_t @ alpha[:, t - 1]) * q[:, t]
        scale[:, t] = message.sum(axis=1)
        alpha[:, t] = message / scale[:, t, None, :]
    beta[:, -1] = 1.0
    for t in range(n_steps - 2, -1, -1):
        beta[:, t] = (a @ (q[:, t + 1] * beta[:, t + 1])) / scale[:, t + 1, None, :]
    log_z = log_shift + np.sum(np.log(scale), axis=1)
    right = q[:, 1:] * beta[:, 1:] / scale[:, 1:, None, :]
    return ChainMarginals(log_z, alpha * beta, a, alpha[:, :-1], right)


def _as_sequences(x: ArrayLike | Sequence[ArrayLike], what: str) -> FloatArray:
    """Sequences as one array ``(n, T, d)``; ValueError unless they share ``T`` and ``d``."""
    if isinstance(x, np.ndarray):
        arr = np.asarray(x, dtype=np.float64)
    else:
        items = [np.asarray(s, dtype=np.float64) for s in x]  # type: ignore[union-attr]
        shapes = {s.shape for s in items}
        if len(shapes) > 1:
            raise ValueError(f"{what}: all sequences must share one shape (T, d), got {sorted(shapes)}")
        arr = np.stack(items) if items else np.empty((0, 0, 0))
    if arr.ndim != 3:
        raise ValueError(f"{what}: expected sequences of shape (n, T, d), got {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0 or arr.shape[2] == 0:
        raise ValueError(f"{what}: empty input of shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: features must be finite (found NaN or inf)")
    return arr


def window_features(x: FloatArray, radius: int) -> FloatArray:
    """Node features ``phi``: each frame with its ``radius`` neighbours on each side.

    Args:
        x: sequences, shape ``(n, T, d)``.
        radius: neighbours on each side; indices are clamped at the ends of the chain.

    Returns:
        Shape ``(n, T, (2 radius + 1) d)``, ordered by offset ``-radius .. radius``.
    """
    n_steps = x.shape[1]
    idx = np.arange(n_steps)
    parts = [x[:, np.clip(idx + off, 0, n_steps - 1), :] for off in range(-radius, radius + 1)]
    return np.concatenate(parts, axis=2)


class HCRF:
    """A Hidden Conditional Random Field classifier (scikit-learn style).

    Args:
        num_hidden: number of hidden states ``|H|``, shared by all classes.
        window_radius: node features see frames ``t - r .. t + r``.
        l2: L2 regularisation weight (``1 / sigma^2`` of a Gaussian prior).
        n_restarts: random starts of L-BFGS-B; the lowest objective wins.
        max_iter: L-BFGS-B iterations per start.
        tol: L-BFGS-B stops when the objective's relative decrease falls below this.
        init_scale: standard deviation of the random initial weights.
        random_state: seed of the initial weights.

    Attributes set by :meth:`fit`: ``classes_`` ``(Y,)``, ``feature_names_`` (or None),
    ``mean_`` and ``scale_`` ``(d,)``
    (feature standardisation), ``node_weights_`` ``(H, (2r+1) d)``, ``class_weights_``
    ``(Y, H)``, ``transition_weights_`` ``(Y, H, H)``, ``objective_`` (final ``L``),
    ``n_iter_`` (iterations of the winning start), ``restart_objectives_``.
    """

    def __init__(
        self,
        num_hidden: int = 4,
        window_radius: int = 1,
        l2: float = 1.0,
        n_restarts: int = 3,
        max_iter: int = 200,
        tol: float = 1e-6,
        init_scale: float = 0.3,
        random_state: int = 0,
    ) -> None:
        if num_hidden < 1:
            raise ValueError(f"num_hidden must be >= 1, got {num_hidden}")
        if window_radius < 0:
            raise ValueError(f"window_radius must be >= 0, got {window_radius}")
        if not (math.isfinite(l2) and l2 >= 0):
            raise ValueError(f"l2 must be >= 0, got {l2}")
        if n_restarts < 1:
            raise ValueError(f"n_restarts must be >= 1, got {n_restarts}")
        if max_iter < 1:
            raise ValueError(f"max_iter must be >= 1, got {max_iter}")
        if not (math.isfinite(tol) and tol > 0):
            raise ValueError(f"tol must be positive, got {tol}")
        if not (math.isfinite(init_scale) and init_scale >= 0):
            raise ValueError(f"init_scale must be >= 0, got {init_scale}")
        self.num_hidden = num_hidden
        self.window_radius = window_radius
        self.l2 = l2
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.tol = tol
        self.init_scale = init_scale
        self.random_state = random_state

    # ---------------------------------------------------------------- parameters
    def _sizes(self, n_classes: int, n_node_features: int) -> tuple[int, int, int]:
        h = self.num_hidden
        return h * n_node_features, n_classes * h, n_classes * h * h

    def _unpack(
        self, theta: FloatArray, n_classes: int, n_node_features: int
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        h = self.num_hidden
        a, b, _ = self._sizes(n_classes, n_node_features)
        w = theta[:a].reshape(h, n_node_features)
        c = theta[a : a + b].reshape(n_classes, h)
        e = theta[a + b :].reshape(n_classes, h, h)
        return w, c, e

    def _phi(self, x: FloatArray) -> FloatArray:
        """Standardised window features, laid out ``(T, D, n)`` for the kernels."""
        z = (x - self.mean_) / self.scale_
        return np.ascontiguousarray(window_features(z, self.window_radius).transpose(1, 2, 0))

    @staticmethod
    def _unary(phi: FloatArray, w: FloatArray, c: FloatArray) -> FloatArray:
        """Node log-potentials ``(Y, T, H, n)`` from ``phi`` ``(T, D, n)``."""
        return np.asarray((w @ phi)[None, :, :, :] + c[:, None, :, None], dtype=np.float64)

    def _objective(self, theta: FloatArray, phi: FloatArray, onehot: FloatArray) -> tuple[float, FloatArray]:
        """Negative regularised log-likelihood and its gradient; ``onehot`` is ``(Y, n)``."""
        n_classes = onehot.shape[0]
        w, c, e = self._unpack(theta, n_classes, phi.shape[1])
        fb = chain_forward_backward(self._unary(phi, w, c), e)
        log_z = fb.log_partition  # (Y, n)
        log_norm = logsumexp(log_z, axis=0)
        log_lik = float(np.sum(log_z * onehot) - np.sum(log_norm))
        weight = onehot - np.exp(log_z - log_norm)  # d log P(y_i | x_i) / d log Z_y, (Y, n)
        node_w = np.einsum("yn,ythn->thn", weight, fb.node)
        g_w = np.tensordot(node_w, phi, axes=([0, 2], [0, 2]))
        g_c = np.einsum("yn,ythn->yh", weight, fb.node)
        g_e = fb.expected_edge_counts(weight)
        grad_ll = np.concatenate([g_w.ravel(), g_c.ravel(), g_e.ravel()])
        value = -log_lik + 0.5 * self.l2 * float(theta @ theta)
        grad = -grad_ll + self.l2 * theta
        return value, grad

    # ---------------------------------------------------------------- learning
    def fit(self, x: ArrayLike | Sequence[ArrayLike], y: ArrayLike, feature_names: Sequence[str] | None = None) -> HCRF:
        """Learn the weights from sequences ``x`` ``(n, T, d)`` and labels ``y`` ``(n,)``.

        ``feature_names``: what each of the ``d`` features is (kept in ``feature_names_`` and the
        saved file; None: unnamed).
        """
        arr = _as_sequences(x, "fit")
        if feature_names is not None and len(feature_names) != arr.shape[2]:
            raise ValueError(f"fit: {len(feature_names)} feature names for {arr.shape[2]} features")
        self.feature_names_ = None if feature_names is None else tuple(str(f) for f in feature_names)
        labels = np.asarray(y)
        if labels.shape != (arr.shape[0],):
            raise ValueError(f"fit: y must have shape ({arr.shape[0]},), got {labels.shape}")
        classes, encoded = np.unique(labels, return_inverse=True)
        if classes.shape[0] < 2:
            raise ValueError(f"fit: need at least two classes, got {classes.tolist()}")
        self.classes_ = classes
        frames = arr.reshape(-1, arr.shape[2])
        self.mean_ = frames.mean(axis=0)
        std = frames.std(axis=0)
        self.scale_ = np.where(std > 1e-12, std, 1.0)
        phi = self._phi(arr)
        onehot = np.ascontiguousarray(np.eye(classes.shape[0])[encoded].T)
        size = sum(self._sizes(classes.shape[0], phi.shape[1]))
        rng = np.random.default_rng(self.random_state)
        best: Any = None
        objectives: list[float] = []
        # One BLAS thread: the products are small, and on a busy machine BLAS threads that wait
        # for a core cost many times the arithmetic (measured: 15x on the 2-core machine).
        with threadpool_limits(limits=1, user_api="blas"):
            for _ in range(self.n_restarts):
                theta0 = rng.normal(0.0, self.init_scale, size) if self.init_scale > 0 else np.zeros(size)
                res = minimize(
                    self._objective,
                    theta0,
                    args=(phi, onehot),
                    jac=True,
                    method="L-BFGS-B",
                    options={"maxiter": self.max_iter, "ftol": self.tol},
                )
                objectives.append(float(res.fun))
                if best is None or res.fun < best.fun:
                    best = res
        w, c, e = self._unpack(np.asarray(best.x), classes.shape[0], phi.shape[1])
        self.node_weights_ = w.copy()
        self.class_weights_ = c.copy()
        self.transition_weights_ = e.copy()
        self.objective_ = float(best.fun)
        self.n_iter_ = int(best.nit)
        self.restart_objectives_ = objectives
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "node_weights_"):
            raise RuntimeError("this HCRF is not fitted yet: call fit() or HCRF.load()")

    def _class_log_partition(self, arr: FloatArray, normalise: bool = False) -> FloatArray:
        """``log sum_h exp Psi(y, h, x)`` ``(n, Y)`` of sequences ``(n, T, d)``; with ``normalise``, ``log P(y | x)``."""
        self._check_fitted()
        if arr.shape[2] != self.mean_.shape[0]:
            raise ValueError(f"expected {self.mean_.shape[0]} features per frame, got {arr.shape[2]}")
        z = np.ascontiguousarray((arr - self.mean_) / self.scale_)
        w, c, e = (np.ascontiguousarray(v) for v in (self.node_weights_, self.class_weights_, self.transition_weights_))
        return np.asarray(class_log_partition(z, w, c, e, self.window_radius, normalise), dtype=np.float64)

    # ---------------------------------------------------------------- inference
    def predict_log_proba(self, x: ArrayLike | Sequence[ArrayLike]) -> FloatArray:
        """``log P(y | x)`` for each sequence, shape ``(n, Y)`` in the order of ``classes_``."""
        return self._class_log_partition(_as_sequences(x, "predict"), normalise=True)

    def predict_proba(self, x: ArrayLike | Sequence[ArrayLike]) -> FloatArray:
        """``P(y | x)`` for each sequence, shape ``(n, Y)`` in the order of ``classes_``."""
        return np.exp(self.predict_log_proba(x))

    def predict(self, x: ArrayLike | Sequence[ArrayLike]) -> NDArray[Any]:
        """The most probable class of each sequence, shape ``(n,)``."""
        best = np.argmax(self.predict_log_proba(x), axis=1)
        return np.asarray(self.classes_[best])

    def decision_function(self, x: ArrayLike | Sequence[ArrayLike]) -> FloatArray:
        """Binary problems: ``log P(classes_[1] | x) - log P(classes_[0] | x)``, shape ``(n,)``.

        With more classes: ``log P(y | x)``, shape ``(n, Y)``.
        """
        logp = self.predict_log_proba(x)
        if logp.shape[1] == 2:
            return np.asarray(logp[:, 1] - logp[:, 0])
        return logp

    # ---------------------------------------------------------------- persistence
    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description of the fitted model (format :data:`MODEL_VERSION`)."""
        self._check_fitted()
        classes = self.classes_.tolist()
        if not all(isinstance(c, (str, int)) and not isinstance(c, bool) for c in classes):
            raise ValueError(f"only str or int class labels can be saved, got {classes!r}")
        return {
            "format": MODEL_FORMAT,
            "version": MODEL_VERSION,
            "hyperparameters": {
                "num_hidden": self.num_hidden,
                "window_radius": self.window_radius,
                "l2": self.l2,
                "n_restarts": self.n_restarts,
                "max_iter": self.max_iter,
                "tol": self.tol,
                "init_scale": self.init_scale,
                "random_state": self.random_state,
            },
            "classes": classes,
            **({} if self.feature_names_ is None else {"features": list(self.feature_names_)}),
            "mean": self.mean_.tolist(),
            "scale": self.scale_.tolist(),
            "node_weights": self.node_weights_.tolist(),
            "class_weights": self.class_weights_.tolist(),
            "transition_weights": self.transition_weights_.tolist(),
            "objective": self.objective_,
        }

    def save(self, path: str | Path) -> None:
        """Write the fitted model as JSON."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    @classmethod
    def from_dict(cls, doc: Any, source: str | Path = "<model>") -> HCRF:
        """Rebuild a model from :meth:`to_dict`; InputFileError names the bad field."""
        if not isinstance(doc, dict) or doc.get("format") != MODEL_FORMAT:
            raise InputFileError(source, f"not an HCRF model (expected format {MODEL_FORMAT!r})", "format")
        if doc.get("version") != MODEL_VERSION:
            raise InputFileError(
                source,
                f"model file version {doc.get('version')!r}, this code reads version {MODEL_VERSION}: retrain the model",
                "version",
            )
        try:
            hp = doc["hyperparameters"]
            model = cls(
                num_hidden=int(hp["num_hidden"]),
                window_radius=int(hp["window_radius"]),
                l2=float(hp["l2"]),
                n_restarts=int(hp["n_restarts"]),
                max_iter=int(hp["max_iter"]),
                tol=float(hp["tol"]),
                init_scale=float(hp["init_scale"]),
                random_state=int(hp["random_state"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(source, f"bad hyperparameters: {exc}", "hyperparameters") from None
        n_classes = len(doc.get("classes", []))
        d = len(doc.get("mean", []))
        h, dn = model.num_hidden, (2 * model.window_radius + 1) * d
        expected = {
            "mean": (d,),
            "scale": (d,),
            "node_weights": (h, dn),
            "class_weights": (n_classes, h),
            "transition_weights": (n_classes, h, h),
        }
        arrays: dict[str, FloatArray] = {}
        for name, shape in expected.items():
            try:
                arr = np.asarray(doc[name], dtype=np.float64)
            except (KeyError, TypeError, ValueError):
                raise InputFileError(source, "missing or not numeric", name) from None
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise InputFileError(source, f"expected finite numbers of shape {shape}, got {arr.shape}", name)
            arrays[name] = arr
        if n_classes < 2 or d < 1 or np.any(arrays["scale"] <= 0):
            raise InputFileError(source, "needs >= 2 classes, >= 1 feature and positive scales", "classes")
        names = doc.get("features")
        if names is not None and (
            not isinstance(names, list) or len(names) != d or not all(isinstance(f, str) for f in names)
        ):
            raise InputFileError(source, f"expected {d} feature names", "features")
        model.feature_names_ = None if names is None else tuple(names)
        model.classes_ = np.asarray(doc["classes"])
        model.mean_ = arrays["mean"]
        model.scale_ = arrays["scale"]
        model.node_weights_ = arrays["node_weights"]
        model.class_weights_ = arrays["class_weights"]
        model.transition_weights_ = arrays["transition_weights"]
        model.objective_ = float(doc.get("objective", math.nan))
        model.n_iter_ = 0
        model.restart_objectives_ = []
        return model

    @classmethod
    def load(cls, path: str | Path) -> HCRF:
        """Read a model written by :meth:`save`; InputFileError for a bad or foreign file."""
        src = Path(path)
        try:
            doc = json.loads(src.read_text())
        except FileNotFoundError:
            raise InputFileError(src, "model file does not exist") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise InputFileError(src, f"cannot read model JSON: {exc}") from None
        return cls.from_dict(doc, src)
