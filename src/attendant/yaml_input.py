"""Reading a YAML file given by the user, safely: bounded size, UTF-8, plain data, string keys.

Scenario, map (``map_server``) and configuration files all go through :func:`read_yaml`,
which refuses, with an :class:`~attendant.errors.InputFileError` naming the file:

- a file over :data:`MAX_YAML_BYTES` (1 MB), read no further than that;
- bytes that are not UTF-8 (a byte order mark is allowed);
- anchors and aliases (``&a`` / ``*a``: a "billion laughs" file of a few hundred bytes
  expands to gigabytes), merge keys (``<<``) and explicit tags (``!!int``, ``!foo``);
- nesting deeper than :data:`MAX_NESTING` levels, integers of more than
  :data:`MAX_INT_CHARS` characters, duplicate keys;
- mapping keys that are not strings (``1:``, ``yes:``, ``~:``), naming the dotted field.

Numbers are read as YAML 1.1 with one fix: ``1e300`` (an exponent without a dot) is a
float, as in YAML 1.2 and JSON, not a string. Values are checked by each loader; the
files a document names (a scenario's map, a map's image) are found with :func:`named_file`.
"""

from __future__ import annotations

import re
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import yaml
from yaml._yaml import CParser
from yaml.composer import Composer, ComposerError
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode
from yaml.resolver import Resolver

from attendant.errors import InputFileError, one_line, quote, shorten

MAX_YAML_BYTES = 1_000_000
"""The largest YAML input file read (bytes)."""

MAX_NESTING = 20
"""The deepest nesting of mappings and lists in a YAML input file (levels)."""

MAX_INT_CHARS = 40
"""The longest integer literal in a YAML input file (characters; far beyond any count or range here)."""

_YAML_ERROR_CHARS = 200
"""The most characters of a YAML syntax error's description that a message shows."""

_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")
"""Floats with an exponent that YAML 1.1 reads as strings: ``1e300``, ``2.5E3``, ``-1e-3``."""


class _StrictLoader(Composer, CParser, SafeConstructor, Resolver):
    """PyYAML's safe loader without anchors, aliases, tags or merge keys, with bounded nesting.

    libyaml (``CParser``) scans and parses; PyYAML's own composer, placed first, builds the
    nodes, so that every node passes :meth:`compose_node`'s checks before it exists.
    """

    def __init__(self, stream: str) -> None:
        CParser.__init__(self, stream)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: int) -> Node | None:
        event: Any = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or event.anchor is not None:
            raise ComposerError(None, None, "anchors and aliases (& and *) are not allowed", event.start_mark)
        if getattr(event, "tag", None) not in (None, "!"):
            raise ComposerError(None, None, "tags (such as !!int) are not allowed", event.start_mark)
        if self._depth >= MAX_NESTING:
            raise ComposerError(None, None, f"nested deeper than {MAX_NESTING} levels", event.start_mark)
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_scalar_node(self, anchor: dict[Any, Node]) -> ScalarNode:
        node = super().compose_scalar_node(anchor)
        if node.tag == "tag:yaml.org,2002:int" and len(node.value) > MAX_INT_CHARS:
            mark: Any = node.start_mark
            raise ComposerError(None, None, f"an integer of more than {MAX_INT_CHARS} characters", mark)
        return node

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Hashable, Any]:
        mapping: dict[Hashable, Any] = {}
        for key_node, value_node in node.value:
            mark: Any = key_node.start_mark
            if key_node.tag == "tag:yaml.org,2002:merge":
                raise ConstructorError(None, None, "merge keys (<<) are not allowed", mark)
            key = self.construct_object(key_node, deep=deep)
            if not isinstance(key, Hashable):
                raise ConstructorError(None, None, "a key must be a plain value", mark)
            if key in mapping:
                raise ConstructorError(None, None, f"duplicate key {quote(key)}", mark)
            mapping[key] = self.construct_object(value_node, deep=deep)
        return mapping


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+.0123456789"))


def _check_keys(path: Path, doc: Any, prefix: str) -> None:
    """Raise naming the dotted field of the first mapping key in ``doc`` that is not a string."""
    if isinstance(doc, dict):
        for key, value in doc.items():
            name = f"{prefix}.{key}" if prefix else str(key)
            if not isinstance(key, str):
                raise InputFileError(path, f"a key must be a field name (a string), got {quote(key)}", name)
            _check_keys(path, value, name)
    elif isinstance(doc, list):
        for i, item in enumerate(doc):
            _check_keys(path, item, f"{prefix}[{i}]")


def named_file(base: Path, name: str) -> Path:
    """The file that a YAML file in the folder ``base`` names ``name`` (relative to ``base``).

    ``ValueError`` for a name no file can have (a NUL character) or a loop of symbolic links.
    """
    if "\0" in name:
        raise ValueError(f"a file name cannot contain a NUL character, got {quote(name)}")
    given = Path(name)
    try:
        return given if given.is_absolute() else (base / given).resolve()
    except RuntimeError:  # pathlib's "Symlink loop from ..."
        raise ValueError(f"{quote(name)} is a loop of symbolic links") from None


def read_yaml(path: Path, what: str) -> Any:
    """The one document of the YAML file ``path`` (a ``what`` file: "scenario", "map" ...) as plain data.

    Raises :class:`InputFileError` for every limit in this module's description, an
    unreadable file or a YAML error (one line, with its line and column), except that a
    missing file raises ``FileNotFoundError`` for the caller to explain.
    """
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_YAML_BYTES + 1)
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise InputFileError(path, f"cannot read the {what} file: {exc.strerror or one_line(exc)}") from None
    if len(raw) > MAX_YAML_BYTES:
        raise InputFileError(path, f"the {what} YAML is over the limit of {MAX_YAML_BYTES:,} bytes (1 MB)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputFileError(
            path, f"{what} YAML is not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line} (offset {exc.start})"
        ) from None
    loader = _StrictLoader(text)
    try:
        doc = loader.get_single_data()
    except yaml.YAMLError as exc:
        raise InputFileError(path, f"cannot read {what} YAML: {shorten(one_line(exc), _YAML_ERROR_CHARS)}") from None
    except ValueError as exc:  # a value PyYAML matched but cannot build, such as the date 2024-13-01
        raise InputFileError(path, f"cannot read {what} YAML: invalid value ({shorten(one_line(exc))})") from None
    finally:
        loader.dispose()
    _check_keys(path, doc, "")
    return doc
