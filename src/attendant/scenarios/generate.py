"""Generate scenarios of a family and write them as ordinary scenario files with their maps.

``generate(family, split, seed)`` draws until the draft passes the checks (at most
:data:`MAX_ATTEMPTS` sub-seeds) and returns a :class:`Generated`; :func:`write_scenario`
writes ``DIR/<name>.yaml`` and ``DIR/maps/<name>.yaml`` + ``.pgm``, which
:func:`attendant.world.scenario.load_scenario` reads unchanged. The same family, split and
seed give byte-identical files. Each file records its family, split and seed in a comment
and in its ``description`` (:func:`provenance` reads them back).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from attendant.scenarios.checks import Draft, Invalid, check_draft
from attendant.scenarios.families import ScenarioGenerationError, family, split_range
from attendant.types import Pose2D
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import save_map
from attendant.world.scenario import PersonSpec, Sit, Stand, StandUp, Walk

MAX_ATTEMPTS = 60
"""Most draws of one seed before the generator gives up and says why."""
GENERATOR_VERSION = 3
"""Bumped whenever a family draws differently for the same seed.

2: robot-aware worlds; 3: doors (doorways and door niches), rows of chairs, real ETH/UCY walking
paths for walkers of ``crowd`` and ``open_room``, the ``waiting_room`` family.
"""
AWARE_FRACTION = 0.5
"""The share of worlds whose people notice the robot (all of them robot-aware, else all robot-blind)."""
AWARE_STREAM = 0xA3A2E
"""Mixed into the seed of the robot-aware draw, which is its own stream: the rest of a draw is unchanged by it."""
PROVENANCE = re.compile(r"\[family (?P<family>\w+), split (?P<split>\w+), seed (?P<seed>\d+)\]")
"""How a description records where it came from: ``[family open_room, split test, seed 20003]``."""


@dataclass(frozen=True)
class Generated:
    """A valid draw and where it came from: the family, split, seed, and the attempt that passed."""

    family: str
    split: str
    seed: int
    attempt: int
    draft: Draft

    @property
    def name(self) -> str:
        """The scenario's name and file stem: ``<family>_<split>_<seed>``."""
        return f"{self.family}_{self.split}_{self.seed:05d}"

    @property
    def description(self) -> str:
        """The draw's summary followed by its provenance tag (:data:`PROVENANCE`)."""
        return f"{self.draft.summary} [family {self.family}, split {self.split}, seed {self.seed}]"


def provenance(description: str) -> tuple[str, str, int] | None:
    """``(family, split, seed)`` recorded in a generated scenario's description, None if there is none."""
    m = PROVENANCE.search(description)
    return None if m is None else (m["family"], m["split"], int(m["seed"]))


def generate(family_name: str, split: str, seed: int) -> Generated:
    """The scenario of ``family_name`` for ``seed`` of ``split`` (the seed must lie in the split's range).

    Raises :class:`ScenarioGenerationError` for an unknown family or split, a seed outside
    the split, or no valid draw in :data:`MAX_ATTEMPTS` attempts (naming the commonest reasons).
    """
    fam = family(family_name)
    r = split_range(split)
    if seed not in r:
        raise ScenarioGenerationError(f"seed {seed} is not in the {split} split ({r})")
    reasons: Counter[str] = Counter()
    for attempt in range(MAX_ATTEMPTS):
        try:
            draft = fam.draw(fam.rng(seed, attempt))
            check_draft(draft)
        except Invalid as exc:
            reasons[re.sub(r"[-\d.]+", "#", str(exc))] += 1
            continue
        return Generated(fam.name, split, seed, attempt, _with_awareness(draft, fam.key, seed))
    common = "; ".join(f"{why} ({n}x)" for why, n in reasons.most_common(3))
    raise ScenarioGenerationError(
        f"family {family_name} cannot satisfy its rules for seed {seed}: {MAX_ATTEMPTS} draws invalid, most often: {common}"
    )


def _with_awareness(draft: Draft, key: int, seed: int) -> Draft:
    """``draft`` with every person robot-aware in :data:`AWARE_FRACTION` of the seeds (drawn apart)."""
    if np.random.default_rng([key, seed, AWARE_STREAM]).random() >= AWARE_FRACTION:
        return draft
    return dataclasses.replace(
        draft,
        target=dataclasses.replace(draft.target, aware=True),
        others=tuple(dataclasses.replace(p, aware=True) for p in draft.others),
        summary=f"{draft.summary}; people robot-aware",
    )


def _pose(p: Pose2D) -> dict[str, float]:
    return {"x_m": p.x_m, "y_m": p.y_m, "yaw_deg": float(round(math.degrees(p.yaw_rad)))}


def _duration(value: float) -> dict[str, float]:
    return {} if math.isinf(value) else {"duration_s": value}


def _step(action: Walk | Sit | StandUp | Stand) -> dict[str, Any]:
    if isinstance(action, Walk):
        body: dict[str, Any] = {"to": [list(p) for p in action.waypoints_xy_m]}
        if action.speed_mps is not None:
            body["speed_mps"] = action.speed_mps
        return {"walk": body}
    if isinstance(action, Sit):
        sit: dict[str, Any] = {"seat": action.seat_id}
        if action.offset_across_m:
            sit["offset_across_m"] = action.offset_across_m
        return {"sit": {**sit, **_duration(action.duration_s)}}
    if isinstance(action, StandUp):
        return {"stand_up": {}}
    return {"stand": _duration(action.duration_s)}


def _person(spec: PersonSpec) -> dict[str, Any]:
    doc: dict[str, Any] = {"id": spec.person_id, "start": _pose(spec.start)}
    if spec.speed_mps is not None:
        doc["speed_mps"] = spec.speed_mps
    if spec.aware:
        doc["aware"] = True
    doc["script"] = [_step(a) for a in spec.script]
    return doc


def _seat(seat: Seat) -> dict[str, Any]:
    doc: dict[str, Any] = {"id": seat.seat_id, "kind": seat.kind.value, "pose": _pose(seat.pose)}
    if seat.kind is SeatKind.BENCH or seat.width_m != 0.45:
        doc["width_m"] = seat.width_m
    return doc


_Dumper: type[yaml.SafeDumper] = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
"""libyaml's emitter when PyYAML has it (same text, about 4x faster), else the pure-Python one."""


class _FlowLists(_Dumper):  # type: ignore[valid-type,misc]
    """Writes poses, points and short lists on one line, the rest as blocks: a readable file."""


def _numbers(data: object) -> bool:
    return isinstance(data, list) and all(isinstance(v, (int, float)) for v in data)


def _flow_short(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = _numbers(data) or (all(_numbers(v) for v in data) and len(data) <= 8)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _flow_pose(dumper: yaml.SafeDumper, data: dict[str, Any]) -> yaml.Node:
    flow = all(isinstance(v, (int, float, str)) for v in data.values()) and len(data) <= 3
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=flow)


_FlowLists.add_representer(list, _flow_short)
_FlowLists.add_representer(dict, _flow_pose)


def scenario_document(gen: Generated, map_file: str) -> dict[str, Any]:
    """The scenario file's content (plain data) for ``gen``, its map at ``map_file`` relative to it."""
    d = gen.draft
    return {
        "name": gen.name,
        "description": gen.description,
        "map": map_file,
        "duration_s": d.duration_s,
        "seats": [_seat(s) for s in d.seats],
        "robot": {"start": _pose(d.robot_start)},
        "target": _person(d.target),
        "others": [_person(p) for p in d.others],
    }


def scenario_text(gen: Generated, map_file: str) -> str:
    """The scenario file's text: a provenance comment, then the YAML document."""
    head = (
        f"# Generated by `attendant scenarios generate {gen.family} --split {gen.split} --seed {gen.seed} --count 1` "
        f"(generator version {GENERATOR_VERSION}; draw attempt {gen.attempt}).\n"
        f"# family: {gen.family}, split: {gen.split}, seed: {gen.seed}. Edit freely: it is an ordinary scenario file.\n"
        f"{replay_comment(gen.draft)}"
    )
    body = yaml.dump(scenario_document(gen, map_file), Dumper=_FlowLists, sort_keys=False, width=400)
    return head + body


def replay_comment(draft: Draft) -> str:
    """The file's comment lines on real walking paths: which walkers replay which recording ('' without slots)."""
    if not draft.replay_slots:
        return ""
    if not draft.replayed:
        return (
            f"# Real walking paths: none used; the {draft.replay_slots} walker(s) drawn to walk one walk synthetic "
            "paths (no ETH/UCY recordings were found, or no piece fitted).\n"
        )
    return (
        f"# Real walking paths ({len(draft.replayed)} of {draft.replay_slots} walker(s) drawn to walk one), written "
        "as walk/stand steps, turned and moved into this map: " + ", ".join(draft.replayed) + ".\n"
        "# From ETH seq_eth (Pellegrini et al. 2009) and UCY zara01 (Lerner et al. 2007), via OpenTraj.\n"
    )


def write_scenario(gen: Generated, folder: Path) -> Path:
    """Write ``folder/<name>.yaml`` and its map ``folder/maps/<name>.yaml`` + ``.pgm``; the scenario's path."""
    maps = folder / "maps"
    maps.mkdir(parents=True, exist_ok=True)
    save_map(gen.draft.canvas.grid(), maps / f"{gen.name}.yaml")
    path = folder / f"{gen.name}.yaml"
    path.write_text(scenario_text(gen, f"maps/{gen.name}.yaml"))
    return path


def check_out_folder(folder: Path, force: bool) -> None:
    """Refuse an existing non-empty ``folder`` unless ``force`` (a file there is refused always)."""
    if folder.exists() and not folder.is_dir():
        raise ScenarioGenerationError(f"{folder}: exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()) and not force:
        raise ScenarioGenerationError(f"{folder}: folder exists and is not empty (use --force to write into it)")


def generate_many(family_name: str, split: str, seed_range: range) -> Iterator[Generated]:
    """:func:`generate` for each seed of ``seed_range``, in order."""
    for seed in seed_range:
        yield generate(family_name, split, seed)


def scenario_files(folder: Path) -> list[Path]:
    """The scenario files of ``folder`` (``*.yaml`` directly in it, sorted; maps live in ``maps/``)."""
    return sorted(p for p in folder.glob("*.yaml") if p.is_file())
