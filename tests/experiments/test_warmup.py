"""The warm-up makes every first call of the compiled kernels, so that no trial's figures include compiling."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from attendant.experiments.warmup import WarmUp

_AFTER_WARM_UP = """
import json
from attendant.experiments.trial import run_trial
from attendant.experiments.warmup import compiled_signatures, warm_up
from attendant.recognition import load_default_model
from attendant.world.scenario import load_scenario, resolve_scenario

heard = []
done = warm_up(note=heard.append)
before = compiled_signatures()
for name in ("scenario1", "scenario2"):
    scenario = load_scenario(resolve_scenario(name))
    for hcrf in (load_default_model(), None):
        run_trial(scenario, 0, hcrf is not None, hcrf)
after = compiled_signatures()
print(json.dumps({"heard": heard, "kernels": len(before), "new": {k: v for k, v in after.items() if before.get(k) != v},
                  "versions": done.compiled + done.loaded}))
"""


@pytest.mark.slow
def test_after_the_warm_up_whole_trials_compile_and_load_nothing() -> None:
    # a fresh process: every kernel's first call would compile it, or load it from numba's cache
    run = subprocess.run([sys.executable, "-c", _AFTER_WARM_UP], capture_output=True, text=True, check=True)
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["kernels"] >= 10 and out["versions"] >= 10
    assert out["new"] == {}  # no kernel got a version during the trials: none was compiled or loaded then
    first, last = out["heard"]
    assert first.startswith("warming up: the compiled kernels") and "first run after installing" in first
    assert last.startswith("warm-up done in ") and last.endswith("timing starts now")


def test_the_warm_up_says_what_it_did() -> None:
    assert "compiled 3 kernel version(s), cached on disk" in WarmUp(12.0, 3, 0).describe()
    assert "loaded 5 compiled kernel version(s) from numba's cache" in WarmUp(0.4, 0, 5).describe()
    assert "already compiled in this process" in WarmUp(0.1, 0, 0).describe()
