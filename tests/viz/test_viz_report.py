"""The report of generated families: outcome counts per family and split, contacts by fault, the bars."""

from __future__ import annotations

from conftest import contact, paths

from attendant.viz.outcomes import contacts_by_fault, outcomes_figure
from attendant.viz.report import TRIAL_COLUMNS, groups_markdown, write_report

GROUPS = {
    "bench:test": {
        "family": "bench",
        "split": "test",
        "scenarios": ["scenario4"],
        "trials": 2,
        "outcomes": {"with": {"collision": 1}, "without": {"settled": 1}},
        "contacts_with": 2,
        "contacts_without": 0,
    },
    "crowd:validation": {
        "family": "crowd",
        "split": "validation",
        "scenarios": ["other"],
        "trials": 7,
        "outcomes": {"with": {"settled": 3, "not_settled": 1}, "without": {"settled": 3}},
        "contacts_with": 0,
        "contacts_without": 0,
    },
}


def _trials(make_trial):
    _, _, robot = paths()
    touched = make_trial(True, contacts=(contact(5.0, robot[50], "robot"), contact(15.0, robot[150], "person")))
    return [touched, make_trial(False)]


def test_contacts_are_counted_per_group_condition_and_fault(make_trial):
    faults = contacts_by_fault(GROUPS, _trials(make_trial))
    assert faults["bench:test"] == {"with robot": 1, "with person": 1, "without robot": 0, "without person": 0}
    assert sum(faults["crowd:validation"].values()) == 0
    table = groups_markdown(GROUPS, _trials(make_trial))
    assert "| bench | test | 1 | collision 1 | settled 1 | 2 / 0 | 1 / 0 | 1 / 0 |" in table
    assert "| crowd | validation | 1 | not_settled 1, settled 3 | settled 3 | 0 / 0 | 0 / 0 | 0 / 0 |" in table


def test_the_outcome_bars_are_as_long_as_the_counts(make_trial):
    fig = outcomes_figure(GROUPS, _trials(make_trial))
    (ax,) = fig.axes
    bars = {p.get_gid(): p.get_width() for p in ax.patches}
    assert bars["crowd:validation|with|settled"] == 3 and bars["crowd:validation|with|not_settled"] == 1
    assert bars["bench:test|with|collision"] == 1 and bars["bench:test|without|settled"] == 1
    notes = [t.get_text() for t in ax.texts]
    assert "2 contacts: 1 the robot's fault, 1 a person's" in notes


def test_a_family_report_draws_the_bars_and_lists_each_contact(make_trial, scenario4, tmp_path):
    results = _trials(make_trial)
    summary = {
        "trials": 2,
        "collisions": 1,
        "outcomes": {"with": {"collision": 1}, "without": {"settled": 1}},
        "groups": {"bench:test": GROUPS["bench:test"]},
        **{
            k: None
            for k in (
                "follow_distance_m_median",
                "follow_distance_steady_m_median",
                "recognition_latency_s_median",
                "recognition_latency_from_seated_s_median",
                "settle_time_s_median_with",
                "settle_time_s_max_with",
                "settle_after_switch_s_median_with",
                "settle_after_switch_s_max_with",
                "pipeline_cycle_ms_median",
                "pipeline_cycle_ms_p99",
                "pipeline_cycle_ms_max",
                "pipeline_cycles_over_25ms",
                "realtime_factor",
                "wall_s",
            )
        },
    }
    for r in results:
        r.measures.update(dict.fromkeys(TRIAL_COLUMNS, 0.0))
    report = write_report(tmp_path, "t", summary, results, {"scenario4": scenario4}).read_text()
    assert "![outcomes per family and split](outcomes.png)" in report and (tmp_path / "outcomes.png").exists()
    assert "- with adaptation, contact 1: t = 5.0 s, target" in report
    assert "- with adaptation, contact 2: t = 15.0 s" in report
    assert (tmp_path / "trajectories_scenario4.png").exists()
