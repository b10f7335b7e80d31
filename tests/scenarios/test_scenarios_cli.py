"""``attendant scenarios list / generate / show / bench``: outputs and bad input."""

from __future__ import annotations

import json

import pytest

from attendant.cli import main


def test_list_names_every_family_on_one_line(capsys):
    assert main(["scenarios", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines[:-1]]
    assert names == [
        "open_room",
        "turn_back",
        "stand_up",
        "crowd",
        "bench",
        "pass_by",
        "cramped",
        "hesitate",
        "waiting_room",
    ]
    assert "test 20000-20999" in lines[-1]
    assert main(["scenarios", "list", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["splits"]["validation"] == [10000, 10999]


def test_generate_then_simulate_and_show(tmp_path, capsys):
    out = tmp_path / "gen"
    assert (
        main(
            ["scenarios", "generate", "bench", "--split", "test", "--seed", "20010", "--count", "2", "--out", str(out)]
        )
        == 0
    )
    names = sorted(p.name for p in out.glob("*.yaml"))
    assert names == ["bench_test_20010.yaml", "bench_test_20011.yaml"]
    assert sorted(p.name for p in (out / "maps").iterdir()) == [
        "bench_test_20010.pgm",
        "bench_test_20010.yaml",
        "bench_test_20011.pgm",
        "bench_test_20011.yaml",
    ]
    text = (out / names[0]).read_text().replace("duration_s: ", "duration_s: 2 # was ", 1)
    (out / names[0]).write_text(text)  # edited by hand: a short run
    capsys.readouterr()
    assert main(["simulate", str(out / names[0]), "--out", str(tmp_path / "sim"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["steps"] == 80
    png = tmp_path / "show.png"
    assert main(["scenarios", "show", str(out / names[1]), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["nope"], "unknown scenario family 'nope' (known: open_room"),
        (["crowd", "--split", "test", "--seed", "5"], "not all in the test split (20000-20999)"),
        (["crowd", "--seed", "9999", "--count", "2"], "not all in the train split"),
    ],
)
def test_generate_refuses_bad_input_in_one_line(tmp_path, capsys, args, message):
    assert main(["scenarios", "generate", *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_generate_refuses_a_non_empty_folder_without_force(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert main(["scenarios", "generate", "cramped", "--out", str(out)]) == 2
    assert "not empty (use --force" in capsys.readouterr().err
    assert main(["scenarios", "generate", "cramped", "--out", str(out), "--force"]) == 0
    assert (out / "keep.txt").read_text() == "mine" and (out / "cramped_train_00000.yaml").exists()


def test_count_out_of_range_is_a_usage_error(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["scenarios", "generate", "crowd", "--count", "0", "--out", str(tmp_path / "o")])
    assert exc.value.code == 2


def test_bench_prints_times_per_family(capsys):
    assert main(["scenarios", "bench", "--count", "3", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["families"]) == {
        "open_room",
        "turn_back",
        "stand_up",
        "crowd",
        "bench",
        "pass_by",
        "cramped",
        "hesitate",
        "waiting_room",
    }
    assert all(r["generate_s"] > 0 and r["write_s"] > 0 for r in doc["families"].values())
    assert isinstance(doc["pedestrian_data"], bool)
    rows = doc["families"]
    assert all(0 <= r["replayed"] <= r["replay_slots"] for r in rows.values())
    assert rows["stand_up"]["replay_slots"] == 0  # only the families with walkers replay
