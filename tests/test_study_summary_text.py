"""A study's summary as Markdown: a header of what was run, a row per controller."""

import math

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.study import summary_markdown

pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def study():
    uncertainty = A.Uncertainty(payload=(0.0, 0.5))
    controllers = ["afbdsc", "pd_gravity"]
    return A.sweep(
        "two_link",
        None,
        1.2,
        controller=controllers,
        runs=3,
        seed=1,
        uncertainty=uncertainty,
        workers=1,
        progress=False,
    )


def test_each_controller_has_a_row_of_its_summary(study):
    text = summary_markdown(study, 1e-2)
    summary = study.summary(1e-2)
    rows = [line for line in text.splitlines() if line.startswith("| ") and "median" not in line]
    assert [row.split(" | ")[0].removeprefix("| ") for row in rows] == list(summary.index)
    for row, (_, r) in zip(rows, summary.iterrows(), strict=True):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[1:4] == [f"{r['median']:.3g}", f"{r['p95']:.3g}", f"{r['worst']:.3g}"]
        assert cells[4] == f"{100 * r['within_tolerance']:.1f} %"
        over = r["over_effort"]
        assert cells[5] == ("n/a" if math.isnan(over) else f"{100 * over:.1f} %")


def test_the_header_says_what_was_run(study):
    head = summary_markdown(study, 0.05).splitlines()[0]
    assert head == "# Sweep: two_link, 3 plants, 1.2 s, seed 1"
    assert "within 0.05 rad" in summary_markdown(study, 0.05)


def test_a_summary_given_is_the_one_written(study):
    assert summary_markdown(study, 1e-2, study.summary(1e-2)) == summary_markdown(study, 1e-2)


def test_a_study_without_a_torque_limit_says_it_does_not_saturate(study):
    assert "a sweep without a torque limit does not saturate" in summary_markdown(study)


def test_a_study_under_a_torque_limit_says_where_it_saturates():
    limited = A.sweep("two_link", None, 0.2, controller="pd_gravity", runs=2, workers=1,
                      progress=False, t_settle=0.1, torque_limit=[40.0, 25.0])  # fmt: skip
    text = summary_markdown(limited)
    assert "this sweep saturates each joint's torque at 40, 25 N·m" in text
    assert "does not saturate" not in text
