"""The HCRF: exact inference, analytic gradient, learning order, persistence."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from sklearn.linear_model import LogisticRegression

from attendant.errors import InputFileError
from attendant.recognition.hcrf import HCRF, chain_forward_backward


def _brute_force(unary: np.ndarray, trans: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """log Z, node (T, H) and edge (T-1, H, H) marginals of one chain by enumeration."""
    n_steps, n_hidden = unary.shape
    z = 0.0
    node = np.zeros((n_steps, n_hidden))
    edge = np.zeros((n_steps - 1, n_hidden, n_hidden))
    for h in itertools.product(range(n_hidden), repeat=n_steps):
        score = sum(unary[t, h[t]] for t in range(n_steps)) + sum(trans[h[t], h[t + 1]] for t in range(n_steps - 1))
        p = np.exp(score)
        z += p
        for t in range(n_steps):
            node[t, h[t]] += p
        for t in range(n_steps - 1):
            edge[t, h[t], h[t + 1]] += p
    return float(np.log(z)), node / z, edge / z


def test_forward_backward_matches_enumeration() -> None:
    rng = np.random.default_rng(1)
    n_models, n_steps, n_hidden, n_seq = 2, 4, 3, 3
    unary = rng.normal(0.0, 2.0, (n_models, n_steps, n_hidden, n_seq))
    trans = rng.normal(0.0, 2.0, (n_models, n_hidden, n_hidden))
    fb = chain_forward_backward(unary, trans)
    edge = fb.edge()
    np.testing.assert_allclose(fb.node.sum(axis=2), 1.0, atol=1e-12)
    np.testing.assert_allclose(edge.sum(axis=(2, 3)), 1.0, atol=1e-12)
    for b in range(n_models):
        for n in range(n_seq):
            log_z, node, pair = _brute_force(unary[b, :, :, n], trans[b])
            assert fb.log_partition[b, n] == pytest.approx(log_z, abs=1e-10)
            np.testing.assert_allclose(fb.node[b, :, :, n], node, atol=1e-12)
            np.testing.assert_allclose(edge[b, :, :, :, n], pair, atol=1e-12)


def test_compiled_prediction_matches_the_training_forward_pass() -> None:
    """The compiled per-window log partition equals the NumPy forward-backward's, for any radius."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=(40, 5, 3))
    y = np.where(x[:, -1, 0] > x[:, 0, 0], "up", "down")
    for radius in (0, 1, 2):
        model = HCRF(num_hidden=3, window_radius=radius, n_restarts=1, max_iter=30).fit(x, y)
        phi = model._phi(x)
        fb = chain_forward_backward(
            model._unary(phi, model.node_weights_, model.class_weights_), model.transition_weights_
        )
        np.testing.assert_allclose(model._class_log_partition(x), fb.log_partition.T, atol=1e-9)


def test_forward_backward_is_stable_for_large_potentials() -> None:
    unary = np.full((1, 5, 2, 1), 800.0)
    fb = chain_forward_backward(unary, np.zeros((1, 2, 2)))
    assert fb.log_partition[0, 0] == pytest.approx(5 * 800.0 + 5 * np.log(2.0))
    np.testing.assert_allclose(fb.node, 0.5)


def test_gradient_matches_finite_differences() -> None:
    rng = np.random.default_rng(2)
    x = rng.normal(size=(15, 5, 3))
    y = rng.choice(np.array(["a", "b", "c"]), 15)
    model = HCRF(num_hidden=3, window_radius=1, l2=0.7, n_restarts=1, max_iter=2).fit(x, y)
    phi = model._phi(x)
    onehot = np.eye(3)[np.unique(y, return_inverse=True)[1]].T
    size = sum(model._sizes(3, phi.shape[1]))
    theta = rng.normal(0.0, 0.5, size)
    _, grad = model._objective(theta, phi, onehot)
    step = 1e-6
    numeric = np.empty(size)
    for i in range(size):
        d = np.zeros(size)
        d[i] = step
        numeric[i] = (model._objective(theta + d, phi, onehot)[0] - model._objective(theta - d, phi, onehot)[0]) / (
            2 * step
        )
    np.testing.assert_allclose(grad, numeric, rtol=1e-5, atol=1e-5)


def _rising_falling(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Sequences whose frame values are the same bag for both labels, only the order differs."""
    ramp = np.linspace(-1.0, 1.0, 5)
    rising = rng.random(n) < 0.5
    values = np.where(rising[:, None], ramp[None, :], ramp[None, ::-1]) + 0.25 * rng.normal(size=(n, 5))
    return values[:, :, None], np.where(rising, "rising", "falling")


def test_learns_order_that_a_bag_of_frames_cannot() -> None:
    rng = np.random.default_rng(3)
    x_train, y_train = _rising_falling(300, rng)
    x_test, y_test = _rising_falling(300, rng)
    hcrf = HCRF(num_hidden=3, window_radius=0, n_restarts=2).fit(x_train, y_train)
    hcrf_acc = float(np.mean(hcrf.predict(x_test) == y_test))
    # A bag of frames: the sorted frame values (order removed), fed to logistic regression.
    bag = LogisticRegression().fit(np.sort(x_train[:, :, 0], axis=1), y_train)
    bag_acc = float(np.mean(bag.predict(np.sort(x_test[:, :, 0], axis=1)) == y_test))
    assert hcrf_acc > 0.95
    assert bag_acc < 0.65
    proba = hcrf.predict_proba(x_test)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-12)
    assert list(hcrf.classes_) == ["falling", "rising"]
    margin = hcrf.decision_function(x_test)
    np.testing.assert_array_equal(margin > 0, hcrf.predict(x_test) == "rising")


def test_save_load_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    x, y = _rising_falling(80, rng)
    model = HCRF(num_hidden=2, window_radius=1, n_restarts=1).fit(x, y)
    path = tmp_path / "model.json"
    model.save(path)
    loaded = HCRF.load(path)
    np.testing.assert_array_equal(loaded.predict_proba(x), model.predict_proba(x))
    assert loaded.window_radius == 1 and list(loaded.classes_) == list(model.classes_)


def test_wrong_version_and_corrupt_files_give_clear_errors(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    x, y = _rising_falling(40, rng)
    doc = HCRF(num_hidden=2, n_restarts=1, max_iter=5).fit(x, y).to_dict()
    doc["version"] = 99
    path = tmp_path / "old.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputFileError, match=r"version 99.*retrain") as info:
        HCRF.load(path)
    assert info.value.field == "version" and str(path) in str(info.value)
    doc["version"] = 1
    doc["node_weights"] = [[1.0]]
    path.write_text(json.dumps(doc))
    with pytest.raises(InputFileError, match="node_weights"):
        HCRF.load(path)
    path.write_text("{not json")
    with pytest.raises(InputFileError, match="cannot read"):
        HCRF.load(path)


def test_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="num_hidden"):
        HCRF(num_hidden=0)
    model = HCRF(n_restarts=1, max_iter=3)
    with pytest.raises(ValueError, match="finite"):
        model.fit(np.full((4, 5, 2), np.nan), np.array([0, 1, 0, 1]))
    with pytest.raises(ValueError, match="share one shape"):
        model.fit([np.zeros((5, 2)), np.zeros((4, 2))], np.array([0, 1]))
    with pytest.raises(RuntimeError, match="not fitted"):
        model.predict(np.zeros((1, 5, 2)))
