"""The boosted trees' fit counted tree by tree: the same model as without a count, every tree told once."""

from __future__ import annotations

import numpy as np
import pytest

from attendant.perception.classifier import TreeEnsembleLegClassifier

NAMES = ("a", "b", "c", "d")


def _data(n: int = 400, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 4)) * [1.0, 10.0, 0.1, 1.0]
    y = ((x[:, 0] ** 2 + (x[:, 1] / 10) ** 2) < 1.2).astype(np.int64)
    folds = np.arange(n) * 3 // n  # three contiguous calibration folds, as the training runs make them
    return x, y, folds


@pytest.mark.parametrize("seed", [0, 7])
def test_a_counted_fit_is_the_same_model_tree_for_tree(seed: int) -> None:
    x, y, folds = _data(seed=seed)
    heard: list[tuple[int, int, str]] = []
    counted = TreeEnsembleLegClassifier(("c", "a", "b"), NAMES, trees=25, depth=3).fit(
        x, y, seed, folds, 2.0, lambda done, total, what="": heard.append((done, total, what))
    )
    plain = TreeEnsembleLegClassifier(("c", "a", "b"), NAMES, trees=25, depth=3).fit(x, y, seed, folds, 2.0)
    for name, array in plain.to_arrays().items():
        assert np.array_equal(counted.to_arrays()[name], array), name
    assert np.array_equal(counted.held_out_probability_, plain.held_out_probability_)
    probe = np.random.default_rng(99).normal(size=(500, 4)) * [1.0, 10.0, 0.1, 1.0]
    assert np.array_equal(counted.leg_probability(probe), plain.leg_probability(probe))


def test_the_final_model_is_scikit_learns_fit_without_a_monitor() -> None:
    from sklearn.ensemble import GradientBoostingClassifier

    x, y, folds = _data()
    clf = TreeEnsembleLegClassifier(("c", "a", "b"), NAMES, trees=20, depth=3).fit(
        x, y, 0, folds, 1.0, lambda done, total, what="": None
    )
    pos = y.sum()
    w = np.where(y == 1, len(y) / (2.0 * pos), len(y) / (2.0 * (len(y) - pos)))
    ref = GradientBoostingClassifier(n_estimators=20, max_depth=3, learning_rate=0.1, subsample=0.8, random_state=0)
    ref.fit(x[:, [2, 0, 1]], y, sample_weight=w)
    np.testing.assert_allclose(clf.decision_function(x), ref.decision_function(x[:, [2, 0, 1]]), atol=1e-9)


def test_every_tree_of_every_fit_is_counted_once() -> None:
    x, y, folds = _data()
    heard: list[tuple[int, int, str]] = []
    TreeEnsembleLegClassifier(("a", "b"), NAMES, trees=10, depth=2).fit(
        x, y, 0, folds, 1.0, lambda done, total, what="": heard.append((done, total, what))
    )
    total = (3 + 1) * 10  # three calibration folds, then the model
    assert [d for d, _, _ in heard] == list(range(total + 1))
    assert {t for _, t, _ in heard} == {total}
    whats = [w for _, _, w in heard]
    assert whats[0] == whats[1] == "calibration fold 1 of 3" and whats[11] == "calibration fold 2 of 3"
    assert whats[30] == "calibration fold 3 of 3" and whats[31:] == ["the model"] * 10


def test_random_calibration_folds_are_counted_too() -> None:
    x, y, _ = _data()
    heard: list[tuple[int, int]] = []
    TreeEnsembleLegClassifier(("a", "b"), NAMES, trees=4, depth=2, calibration_folds=2).fit(
        x, y, 0, None, 1.0, lambda done, total, what="": heard.append((done, total))
    )
    assert heard[0] == (0, 12) and heard[-1] == (12, 12) and len(heard) == 13
