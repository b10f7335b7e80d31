"""RollingStats: whole-run count, mean, min and max; median and percentiles of a bounded window; fixed memory."""

import math
import statistics
import tracemalloc

import numpy as np
import pytest

from attendant.rolling import DEFAULT_WINDOW, RollingStats


def test_below_the_window_it_equals_the_list_it_replaces() -> None:
    values = list(np.random.default_rng(1).gamma(2.0, 3.0, 999))
    stats = RollingStats()
    for v in values:
        stats.add(v)
    ordered = sorted(values)
    assert stats.count == len(stats) == 999 and stats.window == DEFAULT_WINDOW == 4096
    assert stats.mean == pytest.approx(statistics.fmean(values), rel=1e-12)
    assert (stats.min, stats.max) == (min(values), max(values))
    assert stats.median() == statistics.median(values)
    # The lower-rank percentile the ROS 2 summaries always used: sorted[int(q * (n - 1))].
    assert stats.percentile(0.95) == ordered[int(0.95 * 998)]
    assert (stats.percentile(0.0), stats.percentile(1.0)) == (ordered[0], ordered[-1])


def test_past_the_window_medians_are_of_the_last_values_and_the_rest_of_all() -> None:
    stats = RollingStats(window=100)
    for k in range(1000):  # 0 .. 999: the window holds 900 .. 999
        stats.add(float(k))
    assert stats.count == 1000 and stats.window == 100
    assert stats.mean == pytest.approx(499.5) and (stats.min, stats.max) == (0.0, 999.0)
    assert stats.median() == 949.5
    assert stats.percentile(0.0) == 900.0 and stats.percentile(0.95) == 900.0 + int(0.95 * 99)
    stats.add(2000.0)  # 900 leaves the window, not the minimum
    assert (stats.min, stats.max, stats.percentile(0.0), stats.median()) == (0.0, 2000.0, 901.0, 950.5)


def test_empty_has_no_figures() -> None:
    stats = RollingStats()
    assert stats.count == 0 and not stats
    assert (stats.mean, stats.min, stats.max, stats.median(), stats.percentile(0.95)) == (None,) * 5


@pytest.mark.parametrize("window", [0, -3, 2.5, True, "10"])
def test_the_window_is_a_positive_integer(window: object) -> None:
    with pytest.raises(ValueError, match="window must be a positive integer"):
        RollingStats(window)  # type: ignore[arg-type]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_value_is_refused_and_changes_nothing(value: float) -> None:
    stats = RollingStats(window=4)
    stats.add(2.0)
    with pytest.raises(ValueError, match="finite"):
        stats.add(value)
    assert (stats.count, stats.mean, stats.min, stats.max, stats.median()) == (1, 2.0, 2.0, 2.0, 2.0)


@pytest.mark.parametrize("q", [-0.01, 1.01, math.nan])
def test_a_quantile_outside_0_1_is_refused(q: float) -> None:
    stats = RollingStats()
    stats.add(1.0)
    with pytest.raises(ValueError, match="q must be in"):
        stats.percentile(q)


def test_memory_stays_fixed_however_many_values() -> None:
    stats = RollingStats(window=1000)
    tracemalloc.start()
    try:
        for k in range(5_000):
            stats.add(k * 0.001)
        after_5k, _ = tracemalloc.get_traced_memory()
        for k in range(100_000):
            stats.add(k * 0.001)
        after_105k, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # A list of 100 000 more floats would hold 3.2 MB more; the window holds the same 1000.
    assert after_105k - after_5k < 10_000
    assert stats.count == 105_000


def test_the_simulator_node_keeps_fixed_memory_and_the_same_summary_keys(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("cyclonedds", reason="cyclonedds is not installed (pip install attendant[ros2])")
    from attendant.io.ros2 import sim_node
    from attendant.io.ros2.node import NodeConfig
    from attendant.world.scenario import load_scenario, resolve_scenario

    monkeypatch.setattr(sim_node, "SENT_FRAMES_KEPT", 16)
    scenario = load_scenario(resolve_scenario("scenario1"))
    # Domain 229 is outside the blocks tests/io/dds_domain.py gives the DDS tests (100-219): nothing answers.
    config = sim_node.SimNodeConfig(rate_factor=100.0, duration_s=1.5)
    sim = sim_node.SimNode(scenario, NodeConfig("attendant_sim", 229), config)
    try:
        summary = sim.run(seed=0)
    finally:
        sim.close()
    steps = round(1.5 / sim.env.dt_s)
    assert summary.steps == steps == summary.scan_publish_ms.count
    assert list(sim.frames_sent_s) == [round(k * sim.env.dt_s * 1e9) for k in range(steps - 16, steps)]
    out = summary.as_dict()
    assert list(out)[:11] == [
        "steps",
        "sim_time_s",
        "wall_time_s",
        "commands_received",
        "stale_command_steps",
        "late_commands_dropped",
        "repeated_commands_ignored",
        "frames_answered",
        "scan_to_cmd_latency_median_ms",
        "scan_to_cmd_latency_p95_ms",
        "sim_scan_publish_median_ms",
    ]
    assert out["frames_answered"] == 0 and out["scan_to_cmd_latency_median_ms"] is None
    assert out["sim_scan_publish_median_ms"] == round(summary.scan_publish_ms.median() or -1.0, 3) > 0
