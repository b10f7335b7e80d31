"""The safe YAML reader under scenario, map and configuration files: size, encoding, anchors, keys, numbers."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import pytest

from attendant.errors import InputFileError, quote
from attendant.system.config import load_config
from attendant.world.grid import load_map
from attendant.world.scenario import load_scenario
from attendant.yaml_input import MAX_NESTING, MAX_YAML_BYTES, read_yaml


def _laughs(key: str) -> str:
    """A 'billion laughs' document: ``key`` is nine nested levels of nine aliases (10^9 strings)."""
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, 9)]
    return "\n".join(lines) + f"\n{key}: *l8\n"


@pytest.mark.parametrize("load", [load_scenario, load_map, load_config])
def test_billion_laughs_is_refused_at_once(tmp_path: Path, load: Callable[[Path], object]) -> None:
    path = tmp_path / "laughs.yaml"
    path.write_text(_laughs("description"))
    assert 500 < path.stat().st_size < 1000
    start = time.perf_counter()
    with pytest.raises(InputFileError) as info:
        load(path)
    assert time.perf_counter() - start < 1.0
    assert str(info.value).endswith("line 1, column 5: anchors and aliases (& and *) are not allowed")
    assert str(info.value).startswith(f"{path}: cannot read ")


def test_a_byte_that_is_not_utf8_is_one_line_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_bytes(b"name: x\ndescription: caf\xff\n")
    with pytest.raises(InputFileError) as info:
        read_yaml(path, "scenario")
    assert str(info.value) == f"{path}: scenario YAML is not UTF-8 text: byte 0xff at line 2 (offset 24)"


def test_a_file_over_the_size_limit_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("description: " + "x" * MAX_YAML_BYTES + "\n")
    with pytest.raises(InputFileError, match=r"over the limit of 1,000,000 bytes \(1 MB\)"):
        read_yaml(path, "scenario")


def test_an_exponent_without_a_dot_is_a_number(tmp_path: Path) -> None:
    path = tmp_path / "n.yaml"
    path.write_text("a: 1e300\nb: -2.5E3\nc: 30e0\nd: '1e3'\ne: 1e\nf: 1.0e+3\n")
    assert read_yaml(path, "test") == {"a": 1e300, "b": -2500.0, "c": 30.0, "d": "1e3", "e": "1e", "f": 1000.0}


@pytest.mark.parametrize(
    ("text", "field", "shown"),
    [
        ("1: x\n", "1", "got 1"),
        ("a: {b: [{yes: 1}]}\n", "a.b[0].True", "got True"),
        ("robot: {start: {~: 1}}\n", "robot.start.None", "got None"),
        ("a: {2001-12-14: 1}\n", "a.2001-12-14", "got datetime.date(2001, 12, 14)"),
    ],
)
def test_a_key_that_is_not_a_string_names_its_field(tmp_path: Path, text: str, field: str, shown: str) -> None:
    path = tmp_path / "k.yaml"
    path.write_text(text)
    with pytest.raises(InputFileError) as info:
        read_yaml(path, "scenario")
    assert info.value.field == field
    assert str(info.value) == f"{path}: field '{field}': a key must be a field name (a string), {shown}"


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("a: 1\na: 2\n", "line 2, column 1: duplicate key 'a'"),
        ("a: !!int '3'\n", "line 1, column 4: tags (such as !!int) are not allowed"),
        ("a: {<<: {b: 1}}\n", "line 1, column 5: merge keys (<<) are not allowed"),
        ("a: " + "9" * 41 + "\n", "line 1, column 4: an integer of more than 40 characters"),
        ("a: " + "[" * 30 + "]" * 30 + "\n", f"nested deeper than {MAX_NESTING} levels"),
        ("a: 2024-13-01\n", "invalid value (month must be in 1..12)"),
        ("a: 1\n---\nb: 2\n", "expected a single document in the stream"),
    ],
)
def test_what_a_plain_data_file_does_not_need_is_refused(tmp_path: Path, text: str, problem: str) -> None:
    path = tmp_path / "x.yaml"
    path.write_text(text)
    with pytest.raises(InputFileError) as info:
        read_yaml(path, "map")
    message = str(info.value)
    assert message.startswith(f"{path}: cannot read map YAML: ") and problem in message


def test_a_missing_file_is_left_to_the_caller(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        read_yaml(tmp_path / "none.yaml", "map")
    with pytest.raises(InputFileError, match="cannot read the map file: Is a directory"):
        read_yaml(tmp_path, "map")


def test_an_offending_value_is_quoted_to_80_characters() -> None:
    assert quote("x" * 10) == "'xxxxxxxxxx'"
    long = quote(list(range(1000)))
    assert len(long) == 80 and long.startswith("[0, 1, 2") and long.endswith("...")
    assert quote(10**5000) == "<int too large to show>"
