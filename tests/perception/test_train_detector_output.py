"""`attendant train detector` writes its model to a user path (./leg_model.npz by default), never into the package."""

import json
from pathlib import Path

import pytest

import attendant
from attendant.cli import main
from attendant.perception.detector import default_model_path

SMALL = ["--real", "no", "--sim-scans", "60", "--trees", "3"]
"""Simulated scans only, a few trees: a training of seconds."""


def test_the_model_goes_to_the_current_folder_by_default(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    shipped = default_model_path()
    before = shipped.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert main(["train", "detector", *SMALL, "--json"]) == 0
    out = capsys.readouterr()
    written = tmp_path / "leg_model.npz"
    assert written.exists() and json.loads(out.out.splitlines()[-1])["out"] == "leg_model.npz"
    assert f"wrote the model to {written.resolve()}" in out.err
    assert shipped.read_bytes() == before
    # the model written is one `--model` takes
    assert main(["eval", "orientation", "--frames", "3", "--model", "leg_model.npz", "--json"]) == 0


def test_a_path_inside_the_package_is_refused_before_training(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shipped = default_model_path()
    before = shipped.read_bytes()
    package = Path(attendant.__file__).resolve().parent
    for target in (shipped, shipped.parent / "other.npz", package, package / "perception" / ".." / "m.npz"):
        assert main(["train", "detector", *SMALL, "--out", str(target)]) == 2
        err = capsys.readouterr().err
        assert "lies inside the installed package" in err and "never replaced" in err, err
        assert "training" not in err  # refused before the data are gathered
    assert shipped.read_bytes() == before
    assert not (shipped.parent / "other.npz").exists()
    assert main(["train", "detector", *SMALL, "--out", str(tmp_path / "no_such_folder" / "m.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err
