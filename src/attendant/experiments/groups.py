"""The scenario groups of an attending experiment beyond the paper's four: a generated family, or a folder.

A group maps each scenario file to its label, ``family:split`` (as recorded in a generated
file's description) or the folder's name; each file is one subject of its group.
"""

from __future__ import annotations

from pathlib import Path

from attendant.errors import AttendantError
from attendant.scenarios.families import family, seeds
from attendant.scenarios.generate import generate, provenance, scenario_files, write_scenario
from attendant.world.scenario import load_scenario


def family_groups(spec: str, count: int, out: Path) -> dict[Path, str]:
    """Generate ``count`` scenarios of ``NAME[:SPLIT]`` into ``out/scenarios``; file -> ``name:split``."""
    name, _, split = spec.partition(":")
    split = split or "test"
    family(name)
    folder = out / "scenarios"
    return {write_scenario(generate(name, split, s), folder): f"{name}:{split}" for s in seeds(split, None, count)}


def folder_groups(folder: Path) -> dict[Path, str]:
    """Every scenario file of ``folder`` -> its ``family:split`` (recorded when generated) or the folder's name."""
    files = scenario_files(folder) if folder.is_dir() else []
    if not files:
        raise AttendantError(f"{folder}: no scenario files (*.yaml) in this folder")
    groups: dict[Path, str] = {}
    for path in files:
        tag = provenance(load_scenario(path).description)
        groups[path] = f"{tag[0]}:{tag[1]}" if tag else folder.name
    return groups
