"""The attendant's YAML configuration."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from attendant.errors import InputFileError
from attendant.system.config import AttendantConfig, load_config


def test_nested_keys_override_defaults(tmp_path: Path) -> None:
    p = tmp_path / "c.yaml"
    p.write_text("adaptive: false\nfollow: {distance_m: 1.5}\nwatchdog: {max_scan_age_s: 0.5}\n")
    cfg = load_config(p)
    assert cfg.adaptive is False
    assert cfg.follow.distance_m == 1.5
    assert cfg.watchdog.max_scan_age_s == 0.5
    assert cfg.planner == AttendantConfig().planner


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("colour: red\n", "colour"),
        ("follow: {distanse_m: 1}\n", "follow.distanse_m"),
        ("adaptive: 3\n", "adaptive"),
        ("watchdog: {max_scan_age_s: fast}\n", "watchdog.max_scan_age_s"),
        ("watchdog: {max_scan_age_s: -1}\n", "watchdog"),
    ],
)
def test_bad_config_names_the_key(tmp_path: Path, text: str, field: str) -> None:
    p = tmp_path / "c.yaml"
    p.write_text(text)
    with pytest.raises(InputFileError) as info:
        load_config(p)
    assert info.value.field == field
    assert str(p) in str(info.value)


@pytest.mark.parametrize(
    ("text", "field", "message"),
    [
        ("safety_beams_per_scan: .inf\n", "safety_beams_per_scan", "expected an integer in [0, 100000], got inf"),
        ("safety_beams_per_scan: 360.5\n", "safety_beams_per_scan", "expected an integer in [0, 100000], got 360.5"),
        ("controller: {max_speed_mps: 1e300}\n", "controller.max_speed_mps", "must be in [-10, 10] m/s, got 1e+300"),
        ("decide_period_s: .nan\n", "decide_period_s", "expected a number in [-3600, 3600] s, got nan"),
        ("detector: {frame_id: 3}\n", "detector.frame_id", "expected a non-empty string, got 3"),
        (
            "state_machine: {features: {orientation: sideways}}\n",
            "state_machine.features.orientation",
            "expected one of facing, bearing, got 'sideways'",
        ),
        ("lock: {identity_check_s: [0.5]}\n", "lock.identity_check_s", "expected a list of 2, got [0.5]"),
        ("lock: {identity_check_s: [0.5, .inf]}\n", "lock.identity_check_s[1]", "expected a number in [-3600, 3600] s"),
        ("watchdog: {required_frames: [front_shin, 3]}\n", "watchdog.required_frames[1]", "expected a non-empty"),
        ("mcl: {mounts: {front: [0, 0, 0]}}\n", "mcl.mounts", "cannot be set from a configuration file"),
        ("1: x\n", "1", "a key must be a field name (a string), got 1"),
    ],
)
def test_a_config_value_of_the_wrong_type_or_range_is_one_line(
    tmp_path: Path, text: str, field: str, message: str
) -> None:
    p = tmp_path / "c.yaml"
    p.write_text(text)
    with pytest.raises(InputFileError) as info:
        load_config(p)
    assert info.value.field == field
    assert str(info.value).startswith(f"{p}: field '{field}': {message}")


def test_a_nested_section_keeps_the_attendants_own_defaults(tmp_path: Path) -> None:
    p = tmp_path / "c.yaml"
    p.write_text(
        "planner: {max_speed_mps: 1.2}\nlock: {identity_check_s: [0.4, 2.5e0]}\nsafety_beams_per_scan: 3.6e2\n"
    )
    cfg = load_config(p)
    default = AttendantConfig()
    assert cfg.planner == dataclasses.replace(default.planner, max_speed_mps=1.2)  # still 120 expansions
    assert cfg.planner.max_expansions == 120 and cfg.planner.map_margin_m == 0.15
    assert cfg.lock.identity_check_s == (0.4, 2.5)
    assert cfg.safety_beams_per_scan == 360 and isinstance(cfg.safety_beams_per_scan, int)
    assert cfg.tracker.motion.accel_std_mps2 == default.tracker.motion.accel_std_mps2 == 1.5
    assert cfg.state_machine.features.orientation is default.state_machine.features.orientation


def test_an_empty_config_file_is_the_default(tmp_path: Path) -> None:
    p = tmp_path / "c.yaml"
    p.write_text("# nothing set\n")
    assert load_config(p) == AttendantConfig()
