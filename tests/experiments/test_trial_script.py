"""A trial runs the target's whole script: a stand-up and a second sitting are measured, each sitting on its own."""

from __future__ import annotations

from pathlib import Path

from attendant.experiments.trial import TrialConfig, run_trial
from attendant.world.scenario import SHIPPED_DIR, load_scenario

SCRIPT = """\
name: sit_twice
map: {corridor}
duration_s: 70
seats:
  - {{id: chair1, kind: chair, pose: {{x_m: 6.0, y_m: 4.05, yaw_deg: -90}}}}
  - {{id: bench1, kind: bench, pose: {{x_m: 11.5, y_m: 0.95, yaw_deg: 90}}, width_m: 1.5}}
robot:
  start: {{x_m: 1.2, y_m: 2.0, yaw_deg: 0}}
target:
  start: {{x_m: 2.2, y_m: 2.0, yaw_deg: 0}}
  speed_mps: 1.1
  script:
    - walk: {{to: [[5.6, 2.6]]}}
    - sit: {{seat: chair1, duration_s: 8}}
    - stand_up: {{}}
    - walk: {{to: [[6.0, 2.2], [11.0, 2.2]]}}
    - sit: {{seat: bench1}}
"""


def test_a_stand_up_and_a_second_sitting_are_run_to_the_end(tmp_path: Path) -> None:
    path = tmp_path / "twice.yaml"
    path.write_text(SCRIPT.format(corridor=SHIPPED_DIR / "corridor.yaml"))
    cfg = TrialConfig()
    result = run_trial(load_scenario(path), 3, False, None, cfg)
    first, second = result.sittings
    assert first["seat_id"] == "chair1" and second["seat_id"] == "bench1"
    # seated 8 s, then up; the trial went on through the second sitting, not 12 s after the first
    assert 7.0 <= first["stood_at_s"] - first["sat_at_s"] <= 9.5
    assert second["sat_at_s"] > first["stood_at_s"] + 3.0
    assert result.sim_s >= second["sat_at_s"] + cfg.after_seated_s - 0.05
    assert result.sim_s < 70.0  # and ended after_seated_s into the last sitting, before the duration
    assert second["stood_at_s"] is None
    # follow only: the robot waited by the chair and moved on when the target walked off
    assert first["robot_moved_after_s"] is not None and 0.0 <= first["robot_moved_after_s"] < 6.0
    assert result.summary()["sittings"][1]["seat_id"] == "bench1"
    assert result.outcome in ("settled", "not_settled", "collision")
    assert len(result.contacts) == result.measures["collisions"]
