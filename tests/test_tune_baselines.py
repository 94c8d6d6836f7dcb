"""``tune`` of Slotine–Li and sliding mode: their own gains, spaces, first trial and best gains."""

import dataclasses

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control import SlidingModeGains, SlotineLiGains
from afbdsc_nlink.tuning import read_gains_file, spec_of_gains, tune, write_gains_file
from afbdsc_nlink.tuning.space import paper_point, resolve_space, spec_of

pytest.importorskip("optuna")

#: The two controllers with their own gains class, and that class.
OWN = {"slotine_li": SlotineLiGains, "sliding_mode": SlidingModeGains}

#: A small tune of the two-link arm: 3 plants of 1.2 s, in this process.
SMALL = {
    "duration": 1.2, "runs": 3, "torque_limit": None, "workers": 1, "progress": False,
    "uncertainty": A.Uncertainty(inertia_scale=(0.8, 1.2), disturbance=(0.0, 1.0)),
}  # fmt: skip


def _rows(tuning):
    table = tuning.table
    cols = ["number", "state", "error_p95", "tv_median"] + [
        c for c in table if c.startswith("param_")
    ]
    return table[cols]


@pytest.fixture(scope="module", params=sorted(OWN))
def tuned(request):
    """``(controller, Tuning)`` of 3 seeded trials."""
    return request.param, tune("two_link", None, trials=3, controller=request.param, **SMALL)


def test_the_same_seeded_call_gives_the_same_trials(tuned):
    name, tuning = tuned
    again = tune("two_link", None, trials=3, controller=name, **SMALL)
    assert _rows(again).equals(_rows(tuning))


def test_the_trials_search_the_controllers_own_gains(tuned):
    name, tuning = tuned
    params = {c.removeprefix("param_") for c in tuning.table if c.startswith("param_")}
    assert params == {k for k, v in resolve_space(None, 1e-3, controller=name).items()
                      if isinstance(v, tuple | list)}  # fmt: skip
    assert (tuning.table["state"] == "COMPLETE").all()


def test_trial_zero_is_the_documented_defaults(tuned):
    name, tuning = tuned
    row = tuning.table.iloc[0]
    defaults = OWN[name]()
    assert row["paper"]
    for column in (c for c in tuning.table if c.startswith("param_")):
        assert row[column] == getattr(defaults, column.removeprefix("param_"))


def test_best_gains_are_of_the_controllers_class_and_run_in_track(tuned, tmp_path):
    name, tuning = tuned
    best = tuning.best_gains
    assert type(best) is OWN[name] and tuning.best_settings is None
    path = write_gains_file(tmp_path / "gains.json", best, None, name)
    spec = spec_of_gains(*read_gains_file(path))
    result = A.track("two_link", None, 0.5, controller=spec)
    assert result.info["controller"] == name
    assert {k: result.info[k] for k in dataclasses.asdict(best)} == dataclasses.asdict(best)


def test_validate_runs_the_defaults_and_the_best_gains(tuned):
    name, tuning = tuned
    study = tuning.validate(runs=2, workers=1)
    assert set(study.table["controller"]) == {f"{name} paper", f"{name} tuned"}
    assert study.info["gains_tuned"]["gains"] == dataclasses.asdict(tuning.best_gains)


@pytest.mark.parametrize("name", sorted(OWN))
def test_a_trial_runs_every_field_of_the_gains_as_options(name):
    spec = spec_of(name, {"lam": 5})
    assert spec.options == dataclasses.asdict(OWN[name](lam=5.0))


@pytest.mark.parametrize("name", sorted(OWN))
def test_a_space_naming_another_controllers_gain_is_refused_with_the_fields(name):
    with pytest.raises(A.InvalidInputError, match=r"unknown parameter\(s\) \['k1'\]"):
        resolve_space({"k1": (1.0, 10.0)}, 1e-3, controller=name)


def test_a_range_on_a_bool_field_is_refused():
    with pytest.raises(A.InvalidInputError, match="is a choice: give a list"):
        resolve_space({"friction": (0.0, 1.0)}, 1e-3, controller="slotine_li")


def test_a_range_reaching_a_value_the_gain_refuses_is_refused():
    with pytest.raises(A.InvalidInputError, match="lam"):
        resolve_space({"lam": (0.0, 10.0, "linear")}, 1e-3, controller="sliding_mode")


def test_a_narrowed_space_without_the_default_has_no_first_trial():
    space = resolve_space({"lam": (20.0, 30.0)}, 1e-3, controller="slotine_li")
    assert paper_point(space, "slotine_li") is None


def test_a_controller_without_gains_to_search_is_refused():
    with pytest.raises(A.InvalidInputError, match="tune searches a controller's gains"):
        tune("two_link", None, trials=1, controller="computed_torque", **SMALL)


def test_a_spec_with_its_own_options_is_refused():
    spec = A.ControllerSpec("sliding_mode", options={"k": 5.0})
    with pytest.raises(A.InvalidInputError, match="tune searches a controller's gains"):
        tune("two_link", None, trials=1, controller=spec, **SMALL)


def test_save_and_load_give_the_same_best_gains(tuned, tmp_path):
    name, tuning = tuned
    folder = tuning.save(tmp_path / "tuned")
    loaded = type(tuning).load(folder)
    assert loaded.best_gains == tuning.best_gains and loaded.best_settings is None
    assert read_gains_file(folder / "gains.json") == (name, tuning.best_gains, None)


def test_the_report_lists_the_best_gains_of_a_controller_without_settings(tuned):
    from afbdsc_nlink.tuning.report import report_markdown, report_table

    name, tuning = tuned
    text = report_markdown(tuning, report_table(tuning, runs=2, workers=1))
    for field in dataclasses.fields(OWN[name]):
        assert f"- {field.name} = " in text
