"""The generator's speed: time to generate (and to write) scenarios of each family."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from attendant.scenarios.families import FAMILIES, SPLITS
from attendant.scenarios.generate import generate, write_scenario
from attendant.scenarios.replay import tracks


def run_generation_benchmark(count: int, split: str = "train", write: bool = True) -> dict[str, Any]:
    """Per family: wall time (s) to generate ``count`` scenarios of ``split`` from its first seed, and to write them.

    ``generate_s`` is the draws and checks in memory; ``write_s`` the scenario files and maps
    (YAML + PGM) in a temporary folder, when ``write``. Draws past the first (invalid ones
    redrawn) are counted in ``redraws``; ``replay_slots`` counts the walkers drawn to walk a
    real recorded path and ``replayed`` those that do. ``pedestrian_data`` says whether the
    ETH/UCY recordings were found (without them every walker is synthetic).
    """
    first = SPLITS[split].first
    generate("open_room", split, first)  # one-off loading of the compiled kernels and recordings, not timed
    out: dict[str, Any] = {"count": count, "split": split, "pedestrian_data": bool(tracks()), "families": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name in FAMILIES:
            t0 = time.perf_counter()
            made = [generate(name, split, seed) for seed in range(first, first + count)]
            gen_s = time.perf_counter() - t0
            row: dict[str, Any] = {
                "generate_s": gen_s,
                "redraws": sum(g.attempt for g in made),
                "replay_slots": sum(g.draft.replay_slots for g in made),
                "replayed": sum(len(g.draft.replayed) for g in made),
            }
            if write:
                folder = Path(tmp) / name
                t1 = time.perf_counter()
                for g in made:
                    write_scenario(g, folder)
                row["write_s"] = time.perf_counter() - t1
            out["families"][name] = row
    fams = out["families"].values()
    out["generate_s_max"] = max(r["generate_s"] for r in fams)
    if write:
        out["generate_and_write_s_max"] = max(r["generate_s"] + r["write_s"] for r in fams)
    return out
