"""A sweep's file: which named parameters of the attending experiment vary, over which worlds.

A sweep file (YAML) names parameters of :class:`~attendant.experiments.attending.ExperimentConfig`
by their dotted path (``trial.attendant.follow.distance_m``, ``trial.after_seated_s``,
``subject.min_passing_m``, ``recogniser``) and gives them values, either as a grid (every
combination, in the file's order) or as random draws::

    subjects: 20                       # worlds per family (or simulated subjects per scenario)
    families: [bench:validation, stand_up:validation]    # or scenarios: [scenario1, scenario3]
    seed: 0
    grid:
      trial.attendant.follow.distance_m: [0.8, 1.0, 1.2, 1.4]
      trial.attendant.waiting.goal_distance_m: [0.4, 0.5, 0.6, 0.7]
    # or: random: {draws: 10, seed: 0, parameters: {NAME: {low: 0.8, high: 1.4} | [choices]}}

A parameter that does not exist, a value of the wrong type, or a value the configuration
refuses is an :class:`~attendant.errors.InputFileError` naming the file and the field (one
line). A sweep tunes, so the test split of a family is refused.
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attendant.errors import InputFileError
from attendant.scenarios.families import family, split_range
from attendant.yaml_input import read_yaml

KEYS = frozenset({"subjects", "families", "scenarios", "seed", "grid", "random"})
"""The keys of a sweep file."""
FIXED = frozenset({"subjects", "seed"})
"""Parameters a sweep does not vary: they are the design itself (``subjects:`` and ``seed:`` set them)."""
TEST_SPLIT = "test"
"""The split a sweep never runs on: tuning never sees test seeds."""


@dataclass(frozen=True)
class SweepConfig:
    """A parsed sweep file.

    Attributes:
        path: the file. subjects: worlds per family, or simulated subjects per scenario.
        families: ``name:split`` of generated families (empty when ``scenarios`` is given).
        scenarios: shipped scenario names or scenario files with simulated subjects.
        seed: the subjects' (and episodes') seed. points: each point's parameters (name -> value), in order.
        kind: ``grid`` or ``random``.
    """

    path: Path
    subjects: int
    families: tuple[str, ...]
    scenarios: tuple[str, ...]
    seed: int
    points: tuple[dict[str, Any], ...]
    kind: str
    parameters: tuple[str, ...] = field(default=())


def scalar_parameters(root: object, prefix: str = "") -> dict[str, Any]:
    """Every scalar (float, int, bool, str) field under the dataclass ``root``, by dotted name -> its default."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(root):  # type: ignore[arg-type]
        value = getattr(root, f.name)
        name = prefix + f.name
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            out.update(scalar_parameters(value, name + "."))
        elif isinstance(value, (bool, int, float, str)) and name not in FIXED:
            out[name] = value
    return out


def _coerce(path: Path, where: str, default: Any, value: Any) -> Any:
    """``value`` as the type of the parameter's ``default`` (an int is a float where a float is wanted)."""
    if isinstance(default, bool):
        ok = isinstance(value, bool)
    elif isinstance(default, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        value = float(value) if ok else value
    elif isinstance(default, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = isinstance(value, str)
    if not ok:
        raise InputFileError(
            path, f"expected a {type(default).__name__} like the default {default!r}, got {value!r}", where
        )
    return value


def apply_point(cfg: Any, point: dict[str, Any]) -> Any:
    """``cfg`` (a frozen dataclass) with each dotted parameter of ``point`` replaced (``ValueError`` if refused)."""
    for name, value in point.items():
        cfg = _replace(cfg, name.split("."), value)
    return cfg


def _replace(obj: Any, parts: list[str], value: Any) -> Any:
    if len(parts) == 1:
        return dataclasses.replace(obj, **{parts[0]: value})
    return dataclasses.replace(obj, **{parts[0]: _replace(getattr(obj, parts[0]), parts[1:], value)})


def _unknown(path: Path, name: str, known: dict[str, Any], where: str) -> InputFileError:
    near = difflib.get_close_matches(name, list(known), n=3, cutoff=0.6)
    hint = (
        f"; did you mean {', '.join(near)}?"
        if near
        else "; parameters are dotted fields of the experiment's configuration"
    )
    return InputFileError(path, f"no parameter {name!r}{hint}", where)


def _grid(path: Path, grid: Any, known: dict[str, Any]) -> list[dict[str, Any]]:
    if not isinstance(grid, dict) or not grid:
        raise InputFileError(path, "expected a mapping of parameter names to lists of values", "grid")
    axes: list[list[tuple[str, Any]]] = []
    for name, values in grid.items():
        where = f"grid.{name}"
        if name not in known:
            raise _unknown(path, name, known, where)
        if not isinstance(values, list) or not values:
            raise InputFileError(path, "expected a non-empty list of values", where)
        axes.append([(name, _coerce(path, where, known[name], v)) for v in values])
    return [dict(combo) for combo in itertools.product(*axes)]


def _random(path: Path, spec: Any, known: dict[str, Any]) -> list[dict[str, Any]]:
    if not isinstance(spec, dict) or set(spec) - {"draws", "seed", "parameters"}:
        raise InputFileError(path, "expected draws, seed and parameters", "random")
    draws, seed, params = spec.get("draws"), spec.get("seed", 0), spec.get("parameters")
    if not isinstance(draws, int) or isinstance(draws, bool) or draws < 1:
        raise InputFileError(path, f"expected a positive number of draws, got {draws!r}", "random.draws")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InputFileError(path, f"expected a non-negative seed, got {seed!r}", "random.seed")
    if not isinstance(params, dict) or not params:
        raise InputFileError(path, "expected a mapping of parameter names to ranges or choices", "random.parameters")
    rng = np.random.default_rng(seed)
    points: list[dict[str, Any]] = [{} for _ in range(draws)]
    for name, dist in params.items():
        where = f"random.parameters.{name}"
        if name not in known:
            raise _unknown(path, name, known, where)
        if isinstance(dist, list) and dist:
            choices = [_coerce(path, where, known[name], v) for v in dist]
            for point in points:
                point[name] = choices[int(rng.integers(len(choices)))]
        elif isinstance(dist, dict) and set(dist) == {"low", "high"} and isinstance(known[name], float):
            low, high = (_coerce(path, where, 0.0, dist[k]) for k in ("low", "high"))
            if not low <= high:
                raise InputFileError(path, f"expected low <= high, got {low} and {high}", where)
            for point in points:
                point[name] = float(rng.uniform(low, high))
        else:
            raise InputFileError(path, "expected a list of choices, or {low, high} for a float parameter", where)
    return points


def _names(path: Path, doc: dict[str, Any], key: str) -> tuple[str, ...]:
    value = doc.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputFileError(path, "expected a list of names", key)
    return tuple(value)


def _families(path: Path, names: tuple[str, ...]) -> tuple[str, ...]:
    out = []
    for k, spec in enumerate(names):
        name, _, split = spec.partition(":")
        split = split or "validation"
        try:
            family(name)
            split_range(split)
        except Exception as exc:
            raise InputFileError(path, str(exc), f"families[{k}]") from None
        if split == TEST_SPLIT:
            raise InputFileError(
                path,
                f"{spec}: a sweep tunes, and tuning never sees test seeds; use {name}:validation",
                f"families[{k}]",
            )
        out.append(f"{name}:{split}")
    return tuple(out)


def load_sweep(path: Path) -> SweepConfig:
    """Read and check the sweep file ``path`` (see the module docstring); every point is checked against the configuration."""
    from attendant.experiments.attending import ExperimentConfig

    try:
        doc = read_yaml(path, "sweep")
    except FileNotFoundError:
        raise InputFileError(path, "no such sweep file") from None
    if not isinstance(doc, dict):
        raise InputFileError(path, "a sweep file is a mapping (subjects, families or scenarios, grid or random)")
    extra = sorted(set(doc) - KEYS)
    if extra:
        raise InputFileError(path, f"unknown key; a sweep file has {', '.join(sorted(KEYS))}", extra[0])
    subjects, seed = doc.get("subjects", 15), doc.get("seed", 0)
    if not isinstance(subjects, int) or isinstance(subjects, bool) or subjects < 2:
        raise InputFileError(path, f"expected at least 2 subjects (paired t-tests), got {subjects!r}", "subjects")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InputFileError(path, f"expected a non-negative seed, got {seed!r}", "seed")
    families = _families(path, _names(path, doc, "families"))
    scenarios = _names(path, doc, "scenarios")
    if bool(families) == bool(scenarios):
        raise InputFileError(path, "give families (NAME:SPLIT of generated worlds) or scenarios, one of the two")
    if ("grid" in doc) == ("random" in doc):
        raise InputFileError(path, "give grid (every combination) or random (draws), one of the two")
    base = ExperimentConfig(subjects=subjects, seed=seed)
    known = scalar_parameters(base)
    kind = "grid" if "grid" in doc else "random"
    points = _grid(path, doc["grid"], known) if kind == "grid" else _random(path, doc["random"], known)
    for point in points:
        try:
            apply_point(base, point)
        except (ValueError, TypeError) as exc:
            raise InputFileError(path, f"the point {point} is refused: {exc}", kind) from None
    names = tuple(doc[kind] if kind == "grid" else doc["random"]["parameters"])
    return SweepConfig(path, subjects, families, scenarios, seed, tuple(points), kind, names)
