"""Property tests: a mutated scenario, map or configuration file loads or raises InputFileError, quickly.

Each example takes a valid document (a shipped scenario, the shipped map with its PGM, the
default configuration), applies a few mutations (a value replaced by a random YAML scalar
such as ``.inf``, ``1e300``, a huge integer, a string, a list, a nested mapping, an anchor or
an alias; a key deleted, added misspelt or as an integer; bytes spliced in) and loads it.
The loader must return its object or raise :class:`InputFileError` with a one-line message,
whatever the input, and never take long.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import struct
import tempfile
import time
import typing
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from attendant.errors import InputFileError
from attendant.system.config import AttendantConfig, load_config
from attendant.world.grid import OccupancyGrid, load_map
from attendant.world.scenario import SHIPPED_DIR, Scenario, load_scenario, shipped_scenarios

EXAMPLES = settings(
    max_examples=2000,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
"""2000 examples per loader; no per-example deadline (CI machines are loaded), no example database."""

SLOWEST_LOAD_S = 5.0
"""A load taking longer than this counts as a hang (the valid documents load in milliseconds)."""


class Raw(str):
    """YAML source text to be emitted as it is (``.inf``, ``1e300``, ``&a [1]``, ``*a``)."""


RAW_SCALARS = [
    ".inf",
    "-.inf",
    ".nan",
    "1e300",
    "-1e300",
    "1e400",
    "1.0e+300",
    "2.5E3",
    "1e",
    "123456789012345678901234567890",
    "9" * 60,
    "0x1F",
    "0b102",
    "-0b",
    "017",
    "1:30",
    "1_000",
    "~",
    "null",
    "yes",
    "no",
    "on",
    "maybe",
    "forever",
    "inf",
    "2001-12-14",
    "2024-13-01",
    "''",
    '"\\0"',
    '"\\x85"',
    '"\\ud800"',
    "!!int 3",
    "!!binary aGk=",
    "!foo bar",
    "&a [1, 2]",
    "*a",
    "&b {x_m: 1}",
    "[*b, *b]",
    '&a ["lol", "lol", "lol"]',
    "{<<: {x_m: 1}}",
    "? [1, 2]",
    "{? {a: 1} : 2}",
    "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]",
    "-0",
    "0",
    "1",
    "-1",
    "0.0",
    "1e-300",
    "0.5",
    "360",
    "100000",
    "4.05",
]
"""YAML scalars and fragments that loaders have tripped on, or that sit on the edge of a range."""

KEYS = [
    "x_m",
    "y_m",
    "yaw_deg",
    "yaw",
    "id",
    "kind",
    "pose",
    "start",
    "script",
    "walk",
    "sit",
    "stand",
    "stand_up",
    "to",
    "seat",
    "duration_s",
    "speed_mps",
    "body_scale",
    "pedestrian",
    "width_m",
    "map",
    "image",
    "resolution",
    "origin",
    "negate",
    "mode",
    "free_thresh",
    "occupied_thresh",
    "controller",
    "max_speed_mps",
    "safety_beams_per_scan",
    "x",
    "colour",
]
"""Keys the loaders know, and a few misspelt or foreign ones."""


SCALARS = st.one_of(
    st.sampled_from(RAW_SCALARS).map(Raw),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.integers(min_value=-3, max_value=400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-20.0, max_value=20.0),
    st.text(max_size=30),
    st.booleans(),
    st.none(),
)
"""A random YAML scalar: a fragment of :data:`RAW_SCALARS`, a number, a string, a boolean or null."""

KEY_CHOICES = st.one_of(
    st.sampled_from(KEYS),
    st.sampled_from(KEYS).map(lambda k: k[:-1] or "k"),  # misspelt: last letter dropped
    st.integers(min_value=-3, max_value=3),
    st.sampled_from(["yes", "~", "1e3", "1.5", "2001-12-14"]).map(Raw),
    st.text(max_size=10),
)
"""A random key: a known one, a misspelt one, an integer, a non-string YAML scalar, any text."""

VALUES = st.recursive(
    SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEY_CHOICES, inner, max_size=4), max_leaves=8
)
"""A random value: a scalar, or lists and mappings of them."""

MUTATIONS = st.sampled_from([1, 2, 3, 4])
OPERATIONS = st.sampled_from(["replace", "replace", "number", "number", "delete", "add", "rename"])
NUDGES = st.sampled_from(["exponent", "half", "double", "negate", "plus"])
INDEX = st.integers(min_value=0, max_value=2**16)
"""An index into a list of any length (taken modulo the length; shrinks to the first)."""


def _quoted(text: str) -> str:
    """``text`` as a YAML double-quoted scalar, unprintable characters escaped (``\\x00``, ``\\u2028``)."""

    def escaped(c: str) -> str:
        if c in '"\\':
            return "\\" + c
        if c.isprintable():
            return c
        code = ord(c)
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"

    plain = text.isprintable() and '"' not in text and "\\" not in text
    return '"' + (text if plain else "".join(escaped(c) for c in text)) + '"'


def _to_yaml(node: Any) -> str:
    """Flow-style YAML for a tree of dicts, lists, scalars and :class:`Raw` fragments."""
    if isinstance(node, Raw):
        return str(node)
    if isinstance(node, dict):
        return "{" + ", ".join(f"{_to_yaml(k)}: {_to_yaml(v)}" for k, v in node.items()) + "}"
    if isinstance(node, list):
        return "[" + ", ".join(_to_yaml(v) for v in node) + "]"
    if isinstance(node, str):
        return _quoted(node)
    if isinstance(node, float) and not math.isfinite(node):
        return ".nan" if math.isnan(node) else ("-.inf" if node < 0 else ".inf")
    if node is None or isinstance(node, bool):
        return json.dumps(node)
    return repr(node)


def _containers(node: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Paths (keys and indices from the root) of every mapping and list in ``node``."""
    found = [at] if isinstance(node, (dict, list)) else []
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for key, child in children:
        found += _containers(child, (*at, key))
    return found


def _get(node: Any, at: tuple[Any, ...]) -> Any:
    for key in at:
        node = node[key]
    return node


def _nudged(value: Any, how: str) -> Any:
    """A number changed a little, or written with an exponent and no sign (``30e0``, ``4.05e0``)."""
    if how == "exponent":
        return Raw(f"{value!r}e0")
    return {"half": value / 2, "double": value * 2, "negate": -value}.get(how, value + 0.5)


def _mutate(data: st.DataObject, doc: Any, mutations: st.SearchStrategy[int]) -> Any:
    """``doc`` (plain data) after a few random mutations (as many as ``mutations`` draws)."""
    for _ in range(data.draw(mutations)):
        paths = _containers(doc)
        container = _get(doc, paths[data.draw(INDEX) % len(paths)])
        op = data.draw(OPERATIONS)
        if isinstance(container, dict):
            keys = list(container)
            if op == "add" or not keys:
                container[data.draw(KEY_CHOICES)] = data.draw(VALUES)
                continue
            key = keys[data.draw(INDEX) % len(keys)]
            value = container[key]
            if op == "delete":
                del container[key]
            elif op == "rename":
                container[data.draw(KEY_CHOICES)] = container.pop(key)
            elif op == "number" and isinstance(value, (int, float)) and not isinstance(value, bool):
                container[key] = _nudged(value, data.draw(NUDGES))
            else:
                container[key] = data.draw(VALUES)
        elif container:
            i = data.draw(INDEX) % len(container)
            if op == "delete":
                del container[i]
            elif op == "add":
                container.insert(i, data.draw(VALUES))
            elif op == "number" and isinstance(container[i], (int, float)) and not isinstance(container[i], bool):
                container[i] = _nudged(container[i], data.draw(NUDGES))
            else:
                container[i] = data.draw(VALUES)
        else:
            container.append(data.draw(VALUES))
    return doc


CORRUPT = st.sampled_from([False] * 9 + [True])  # st.integers would favour its bounds
SPLICE = st.binary(min_size=1, max_size=4)


def _text(data: st.DataObject, doc: Any, mutations: st.SearchStrategy[int] = MUTATIONS) -> bytes:
    """The mutated ``doc`` as UTF-8 YAML; one time in ten with a few random bytes spliced in."""
    raw = _to_yaml(_mutate(data, doc, mutations)).encode()
    if data.draw(CORRUPT):
        at = data.draw(INDEX) % (len(raw) + 1)
        raw = raw[:at] + data.draw(SPLICE) + raw[at:]
    return raw


def _check_load(load: Callable[[Path], Any], path: Path, kind: type) -> None:
    """``load(path)`` returns a ``kind`` or raises a one-line InputFileError, and does so quickly."""
    start = time.perf_counter()
    try:
        assert isinstance(load(path), kind)
    except InputFileError as exc:
        message = str(exc)
        assert "\n" not in message and "\r" not in message
        assert len(message) < 1200 + len(str(path)), message
    assert time.perf_counter() - start < SLOWEST_LOAD_S


SCENARIO_DOCS = [yaml.safe_load(p.read_text()) for p in shipped_scenarios()]
SCENARIO_CHOICES = st.sampled_from(SCENARIO_DOCS)


@EXAMPLES
@given(st.data())
def test_a_mutated_scenario_loads_or_is_a_user_error(data: st.DataObject) -> None:
    doc = json.loads(json.dumps(data.draw(SCENARIO_CHOICES)))  # a deep copy
    doc["map"] = str(SHIPPED_DIR / "corridor.yaml")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "s.yaml"
        path.write_bytes(_text(data, doc))
        _check_load(load_scenario, path, Scenario)


MAP_DOC = yaml.safe_load((SHIPPED_DIR / "corridor.yaml").read_text())
PGM = (SHIPPED_DIR / "corridor.pgm").read_bytes()
PGM_PIXELS = PGM[PGM.index(b"255\n") + 4 :]


def _png_header(width: int, height: int) -> bytes:
    """The start of a greyscale PNG claiming ``width`` x ``height`` pixels: its header, an empty data chunk."""
    ihdr = b"IHDR" + struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    chunks = struct.pack(">I", 13) + ihdr + struct.pack(">I", zlib.crc32(ihdr))
    return b"\x89PNG\r\n\x1a\n" + chunks + struct.pack(">I", 0) + b"IDAT" + struct.pack(">I", zlib.crc32(b"IDAT"))


IMAGE_KINDS = st.sampled_from(["shipped", "header", "header", "png", "noise"])
SIZES = st.sampled_from([0, 1, 100, 320, 5001, 100_000, 2**31]) | st.integers(min_value=0, max_value=400)
MAXVALS = st.sampled_from([0, 1, 255, 256, 65535, 65536])
BODY_LENGTHS = st.sampled_from([len(PGM_PIXELS), 0, 100])
MAP_MUTATIONS = st.sampled_from([0, 0, 1, 2, 3])
"""Fewer mutations of the map YAML than of the others, so that its image is read more often."""
MAGIC = st.sampled_from([b"P5", b"P2", b"P6", b"\x89PNG", b""])
NOISE = st.binary(max_size=64)


def _image(data: st.DataObject) -> bytes:
    """The shipped PGM, or one with a mutated header or body, or a huge PNG header, or noise."""
    kind = data.draw(IMAGE_KINDS)
    if kind == "shipped":
        return PGM
    if kind == "png":
        return _png_header(data.draw(SIZES), data.draw(SIZES))
    if kind == "noise":
        return data.draw(MAGIC) + data.draw(NOISE)
    width, height, maxval = data.draw(SIZES), data.draw(SIZES), data.draw(MAXVALS)
    return f"P5\n{width} {height}\n{maxval}\n".encode() + PGM_PIXELS[: data.draw(BODY_LENGTHS)]


@EXAMPLES
@given(st.data())
def test_a_mutated_map_loads_or_is_a_user_error(data: st.DataObject) -> None:
    doc = json.loads(json.dumps(dict(MAP_DOC, image="m.pgm")))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.yaml"
        (Path(folder) / "m.pgm").write_bytes(_image(data))
        path.write_bytes(_text(data, doc, MAP_MUTATIONS))
        _check_load(load_map, path, OccupancyGrid)


def _as_doc(config: Any) -> dict[str, Any]:
    """A configuration object as the YAML document that sets all its fields (mappings left out)."""
    doc: dict[str, Any] = {}
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if dataclasses.is_dataclass(value):
            doc[f.name] = _as_doc(value)
        elif isinstance(value, enum.Enum):
            doc[f.name] = value.value
        elif isinstance(value, tuple):
            doc[f.name] = list(value)
        elif typing.get_origin(hints[f.name]) is None:
            doc[f.name] = value
    return doc


CONFIG_DOC = _as_doc(AttendantConfig())
CONFIG_PARTS = st.lists(st.sampled_from(sorted(CONFIG_DOC)), min_size=1, max_size=6, unique=True)
"""Which top-level keys of the full default document an example keeps (the full one is 9 kB)."""


def test_the_default_configuration_as_a_file_loads_as_the_default(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(CONFIG_DOC))
    assert load_config(path) == AttendantConfig()


@EXAMPLES
@given(st.data())
def test_a_mutated_configuration_loads_or_is_a_user_error(data: st.DataObject) -> None:
    doc = json.loads(json.dumps({key: CONFIG_DOC[key] for key in data.draw(CONFIG_PARTS)}))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "c.yaml"
        path.write_bytes(_text(data, doc))
        _check_load(load_config, path, AttendantConfig)
