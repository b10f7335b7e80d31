"""Leg classifiers: numpy evaluation equals scikit-learn's, save/load round trip, bad model files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attendant.errors import InputFileError
from attendant.perception.classifier import (
    MODEL_VERSION,
    RbfSvmLegClassifier,
    TreeEnsembleLegClassifier,
    load_classifier,
    save_classifier,
)
from attendant.perception.detector import default_model_path, load_default_detector
from attendant.perception.features import FEATURE_NAMES

NAMES = ("a", "b", "c", "d")


def toy_data(n: int = 300, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 4)) * [1.0, 10.0, 0.1, 1.0]
    y = ((x[:, 0] ** 2 + (x[:, 1] / 10) ** 2) < 1.2).astype(np.int64)
    return x, y


def test_svm_decision_by_hand_equals_scikit_learn() -> None:
    from sklearn.svm import SVC

    x, y = toy_data()
    clf = RbfSvmLegClassifier(("a", "b", "c"), NAMES, c=5.0).fit(x, y)
    z = (x[:, :3] - x[:, :3].mean(axis=0)) / x[:, :3].std(axis=0)
    ref = SVC(C=5.0, gamma=1.0 / 3, class_weight="balanced").fit(z, y)
    np.testing.assert_allclose(clf.decision_function(x), ref.decision_function(z), atol=1e-8)
    p = clf.predict_proba(x)
    assert p.shape == (300, 2)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)
    assert np.mean((p[:, 1] >= 0.5) == (y == 1)) > 0.9


@pytest.mark.parametrize(("depth", "leaves"), [(1, None), (3, None), (6, None), (None, 15), (4, 12)])
def test_boosted_trees_equal_scikit_learn(depth: int | None, leaves: int | None) -> None:
    from sklearn.ensemble import GradientBoostingClassifier

    x, y = toy_data()
    # Columns in another order than the model's features: the evaluation picks them by name.
    clf = TreeEnsembleLegClassifier(("c", "a", "b"), NAMES, trees=40, depth=depth, leaves=leaves).fit(x, y)
    pos = y.sum()
    w = np.where(y == 1, len(y) / (2.0 * pos), len(y) / (2.0 * (len(y) - pos)))
    ref = GradientBoostingClassifier(
        n_estimators=40, max_depth=depth, max_leaf_nodes=leaves, learning_rate=0.1, subsample=0.8, random_state=0
    )
    ref.fit(x[:, [2, 0, 1]], y, sample_weight=w)
    # On the training points (values at thresholds) and on random points off them.
    probe = np.concatenate([x, toy_data(2000, seed=5)[0]])
    np.testing.assert_allclose(clf.decision_function(probe), ref.decision_function(probe[:, [2, 0, 1]]), atol=1e-9)
    if depth is None or depth >= 3:
        assert np.mean((clf.leg_probability(x) >= 0.5) == (y == 1)) > 0.9
    if leaves is not None:
        assert clf.tree_left_.shape[1] <= 2 * leaves - 1
    if depth is not None:
        assert clf.depth_ <= depth


def test_boosted_trees_bad_hyperparameters_and_feature_shapes() -> None:
    with pytest.raises(ValueError, match="depth"):
        TreeEnsembleLegClassifier(NAMES, NAMES, depth=0)
    with pytest.raises(ValueError, match="leaves"):
        TreeEnsembleLegClassifier(NAMES, NAMES, leaves=1)
    with pytest.raises(ValueError, match="limit the trees"):
        TreeEnsembleLegClassifier(NAMES, NAMES, depth=None, leaves=None)
    x, y = toy_data(100)
    clf = TreeEnsembleLegClassifier(NAMES, NAMES, trees=5).fit(x, y)
    with pytest.raises(ValueError, match=r"features must be \(n, 4\)"):
        clf.decision_function(x[:, :3])
    assert clf.decision_function(np.zeros((0, 4))).shape == (0,)
    # A NaN feature goes left at every split (a finite log-odds, as before).
    assert np.isfinite(clf.decision_function(np.full((1, 4), np.nan))).all()


@pytest.mark.parametrize(
    "make",
    [
        lambda names: RbfSvmLegClassifier(names, FEATURE_NAMES),
        lambda names: TreeEnsembleLegClassifier(names, FEATURE_NAMES),
        lambda names: TreeEnsembleLegClassifier(names, FEATURE_NAMES, depth=None, leaves=15),
    ],
    ids=["rbf_svm", "trees_default_depth_5", "trees_15_leaves"],
)
def test_save_load_round_trip(tmp_path: Path, make: Any) -> None:
    x, y = toy_data(200)
    names = FEATURE_NAMES[:4]
    features = np.zeros((200, len(FEATURE_NAMES)))
    features[:, :4] = x
    clf = make(names).fit(features, y)
    path = tmp_path / "m.npz"
    save_classifier(path, clf, FEATURE_NAMES, {"threshold": 0.4})
    loaded = load_classifier(path, FEATURE_NAMES)
    assert loaded.metadata["threshold"] == 0.4
    np.testing.assert_allclose(loaded.classifier.leg_probability(features), clf.leg_probability(features))
    with np.load(path, allow_pickle=False) as archive:  # plain arrays only: loads without pickle
        assert "header" in archive.files


def test_corrupt_and_wrong_version_files_are_clear_errors(tmp_path: Path) -> None:
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00not an archive")
    with pytest.raises(InputFileError, match=r"junk\.npz"):
        load_classifier(junk, FEATURE_NAMES)
    with pytest.raises(InputFileError, match="no such model file"):
        load_classifier(tmp_path / "missing.npz", FEATURE_NAMES)

    x, y = toy_data(100)
    clf = RbfSvmLegClassifier(NAMES, NAMES).fit(x, y)
    good = tmp_path / "good.npz"
    save_classifier(good, clf, NAMES, {})
    with np.load(good, allow_pickle=False) as archive:
        arrays = {k: archive[k] for k in archive.files}
    header = json.loads(str(arrays["header"]))

    def rewrite(name: str, **changes: object) -> Path:
        out = tmp_path / name
        new = dict(arrays)
        new["header"] = np.array(json.dumps({**header, **changes}))
        np.savez(out, **new)
        return out

    with pytest.raises(InputFileError, match=r"header.version.*version 999"):
        load_classifier(rewrite("v.npz", version=999), NAMES)
    assert MODEL_VERSION != 999
    with pytest.raises(InputFileError, match=r"header\.format"):
        load_classifier(rewrite("f.npz", format="something else"), NAMES)
    with pytest.raises(InputFileError, match=r"header\.kind"):
        load_classifier(rewrite("k.npz", kind="neural"), NAMES)
    with pytest.raises(InputFileError, match="does not compute"):
        load_classifier(good, ("a", "b"))
    truncated = tmp_path / "t.npz"
    np.savez(truncated, **{k: v for k, v in arrays.items() if k != "dual_coef"})
    with pytest.raises(InputFileError, match="dual_coef"):
        load_classifier(truncated, NAMES)


def test_bad_tree_arrays_are_clear_errors(tmp_path: Path) -> None:
    x, y = toy_data(100)
    clf = TreeEnsembleLegClassifier(NAMES, NAMES, trees=5, depth=None, leaves=6).fit(x, y)
    good = tmp_path / "trees.npz"
    save_classifier(good, clf, NAMES, {})
    with np.load(good, allow_pickle=False) as archive:
        arrays = {k: archive[k] for k in archive.files}

    def changed(name: str, key: str, value: np.ndarray) -> Path:
        out = tmp_path / name
        np.savez(out, **{**arrays, key: value})
        return out

    left = arrays["tree_left"].copy()
    left[0, 0] = left.shape[1]
    with pytest.raises(InputFileError, match="tree_left holds node ids out of range"):
        load_classifier(changed("l.npz", "tree_left", left), NAMES)
    feature = arrays["tree_feature"].copy()
    feature[0, 0] = -1
    with pytest.raises(InputFileError, match="tree_feature"):
        load_classifier(changed("f.npz", "tree_feature", feature), NAMES)
    with pytest.raises(InputFileError, match=r"tree_value has shape \(5, 2\)"):
        load_classifier(changed("s.npz", "tree_value", arrays["tree_value"][:, :2]), NAMES)
    with pytest.raises(InputFileError, match="scalars"):
        load_classifier(changed("c.npz", "scalars", arrays["scalars"][:3]), NAMES)
    # A cycle (a node pointing back at the root) cannot make the evaluation loop forever.
    loop = arrays["tree_right"].copy()
    loop[0, loop[0] != np.arange(loop.shape[1])] = 0
    looped = load_classifier(changed("loop.npz", "tree_right", loop), NAMES).classifier
    assert np.isfinite(looped.leg_probability(np.ones((3, 4)) * 10.0)).all()


def test_shipped_model_loads() -> None:
    assert default_model_path().is_file()
    det = load_default_detector()
    assert 0.0 < det.config.threshold < 1.0
    assert set(det.classifier.feature_names_) <= set(FEATURE_NAMES)
