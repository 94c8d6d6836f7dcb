"""One scenario: track, sweep and tune take the same object, its shorthands mean one thing."""

import pickle

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.scenario import ALIASES, scenario_of

#: What every study of these tests samples (small: two plants of 1.2 s).
PLANTS = A.Uncertainty(inertia_scale=(0.8, 1.2), disturbance=(0.0, 1.0))


def _scenario(**changes):
    base = A.Scenario(
        "two_link", None, 1.2, controller="afbdsc", timing=A.Timing(dt=2e-3, t_settle=0.5),
        uncertainty=PLANTS,
    )  # fmt: skip
    return base.replace(**changes)


def test_track_of_a_scenario_is_track_of_its_flat_form(two_link):
    scenario = A.Scenario(
        two_link, None, 1.2, controller=A.ControllerSpec("afbdsc", gains=A.AfbdscGains(k1=50.0)),
        timing=A.Timing(dt=2e-3, plant_dt=1e-3, t_settle=0.5, log_every=2),
        model_error=0.2, disturbance=0.5, torque_limit="urdf",
    )  # fmt: skip
    a = A.track(scenario)
    b = A.track(
        two_link, None, 1.2, gains=A.AfbdscGains(k1=50.0), dt=2e-3, plant_dt=1e-3, t_settle=0.5,
        log_every=2, model_error=0.2, disturbance=0.5, torque_limit="urdf",
    )  # fmt: skip
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert a.metrics == b.metrics


def test_sweep_of_a_scenario_is_sweep_of_its_flat_form():
    pytest.importorskip("pandas")
    a = A.sweep(_scenario(controller=("afbdsc", "pd_gravity")), runs=2, seed=4, workers=1,
                progress=False)  # fmt: skip
    b = A.sweep(
        "two_link", None, 1.2, controllers=("afbdsc", "pd_gravity"), dt=2e-3, t_settle=0.5,
        uncertainty=PLANTS, runs=2, seed=4, workers=1, progress=False,
    )  # fmt: skip
    assert a.table.drop(columns="wall_time_s").equals(b.table.drop(columns="wall_time_s"))


def test_tune_of_a_scenario_is_tune_of_its_flat_form():
    pytest.importorskip("optuna")
    own = {"trials": 2, "runs": 2, "seed": 1, "workers": 1, "progress": False}
    a = A.tune(_scenario(), search=A.Search(stages=1), **own)
    b = A.tune("two_link", None, 1.2, dt=2e-3, t_settle=0.5, uncertainty=PLANTS, stages=1, **own)
    cols = ["number", "state", "error_p95", "tv_median"]
    assert a.table[cols].equals(b.table[cols]) and a.config == b.config


@pytest.mark.parametrize("name", sorted(ALIASES))
def test_a_shorthand_beside_a_scenario_is_refused_in_every_verb_naming_it(name):
    scenario = _scenario()
    verbs = [
        lambda **kw: A.track(scenario, **kw),
        lambda **kw: A.sweep(scenario, runs=2, workers=1, progress=False, **kw),
        lambda **kw: A.tune(scenario, trials=1, runs=2, workers=1, progress=False, **kw),
    ]
    for verb in verbs:
        with pytest.raises(
            A.InvalidInputError, match=f"either a Scenario or its shorthand {name}="
        ):
            verb(**{name: 1})


@pytest.mark.parametrize(
    ("shorthand", "target", "value"),
    [("dt", "timing", A.Timing()), ("t_settle", "timing", A.Timing()),
     ("gains", "controller", A.ControllerSpec("afbdsc"))],
)  # fmt: skip
def test_a_shorthand_beside_the_field_it_shorthands_is_refused_naming_both(shorthand, target,
                                                                           value):  # fmt: skip
    short = {"dt": 2e-3, "t_settle": 0.5, "gains": A.AfbdscGains()}[shorthand]
    for verb in (A.track, A.sweep, A.tune):
        with pytest.raises(A.InvalidInputError, match=f"{target}|{shorthand}") as info:
            verb("two_link", None, 1.2, **{target: value, shorthand: short})
        assert shorthand in str(info.value) and info.value.field == shorthand


def test_an_unknown_keyword_is_refused_listing_the_fields_and_shorthands():
    with pytest.raises(A.InvalidInputError, match=r"Unknown keyword\(s\) \['model_eror'\]"):
        A.track("two_link", None, 1.0, model_eror=0.2)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: scenario_of("two_link", None, 1.0, dt=-1.0), "timing.dt"),
        (lambda: scenario_of("two_link", None, 1.0, plant_dt=3e-4), "timing.plant_dt"),
        (lambda: scenario_of("two_link", None, -1.0), "duration"),
        (lambda: scenario_of("two_link", None, 1.0, engine="bullet"), "engine"),
        (lambda: scenario_of("two_link", None, 1.0, torque_limit="max"), "torque_limit"),
        (lambda: A.track("two_link", None, 1.0, uncertainty=A.Uncertainty(payload=(0, 1))),
         "uncertainty.payload"),
        (lambda: A.track("two_link", None, 1.0005), "duration"),
        (lambda: A.AfbdscGains(tau_f=0.0), "tau_f"),
        (lambda: A.Uncertainty(payload=-1.0), "payload"),
    ],
)  # fmt: skip
def test_a_refused_value_names_its_field(call, field):
    with pytest.raises(A.InvalidInputError) as info:
        call()
    assert info.value.field == field


def test_an_error_keeps_its_field_and_value_across_pickle():
    err = A.InvalidInputError("k1 must be > 0", field="k1", value=-1.0).within("gains")
    back = pickle.loads(pickle.dumps(err))
    assert (type(back), back.field, back.value, str(back)) == (
        A.InvalidInputError, "gains.k1", -1.0, "k1 must be > 0")  # fmt: skip


def test_the_whole_period_rule_says_the_same_in_every_verb():
    pytest.importorskip("optuna")
    said = set()
    for verb in (A.track, A.sweep, A.tune):
        with pytest.raises(A.InvalidInputError) as info:
            verb("two_link", None, 1.0005, workers=1, progress=False) if verb is not A.track \
                else verb("two_link", None, 1.0005)  # fmt: skip
        said.add((str(info.value), info.value.field))
    assert len(said) == 1


def test_the_settle_window_rule_says_the_same_in_sweep_and_tune():
    pytest.importorskip("optuna")
    said = set()
    for verb in (A.sweep, A.tune):
        with pytest.raises(A.InvalidInputError) as info:
            verb("two_link", None, 0.4, t_settle=0.5, workers=1, progress=False)
        said.add((str(info.value), info.value.field))
    assert said == {(str(info.value), "timing.t_settle")}


def test_replace_checks_again_and_folds_a_shorthand_into_its_field():
    scenario = _scenario()
    assert scenario.replace(dt=1e-3).timing == A.Timing(dt=1e-3, t_settle=0.5)
    with pytest.raises(A.InvalidInputError) as info:
        scenario.replace(duration=0.0)
    assert info.value.field == "duration"


def test_a_scenario_pickles_and_runs_to_the_same_bits():
    scenario = A.Scenario("two_link", A.SineReference([0.3, 0.5], 1.0), 1.2, model_error=0.2)
    back = pickle.loads(pickle.dumps(scenario))
    assert np.array_equal(A.track(back).q, A.track(scenario).q)


def test_the_runspec_shorthand_gives_a_scenario_with_its_timing():
    spec = A.RunSpec("two_link", None, 1.2, timing=A.Timing(log_every=1))
    assert isinstance(spec, A.Scenario) and spec.timing.log_every == 1
    with pytest.raises(A.InvalidInputError, match="either timing= or its shorthand log_every="):
        A.RunSpec("two_link", None, 1.2, timing=A.Timing(), log_every=1)


def test_a_study_refuses_one_runs_shorthands_naming_the_field():
    pytest.importorskip("pandas")
    with pytest.raises(A.InvalidInputError) as info:
        A.sweep("two_link", None, 1.2, model_error=0.2, runs=2, workers=1, progress=False)
    assert info.value.field == "model_error"


def test_the_torque_limit_defaults_to_none_in_every_verb():
    import inspect

    assert A.Scenario("two_link").torque_limit is None
    for verb in (A.track, A.sweep, A.tune):
        assert "torque_limit" not in inspect.signature(verb).parameters  # the scenario's


def test_each_verb_takes_at_most_eight_parameters_of_its_own():
    import inspect

    for verb in (A.track, A.sweep, A.tune):
        params = inspect.signature(verb).parameters.values()
        own = [p for p in params if p.kind is p.KEYWORD_ONLY]
        assert len(own) <= 8, (verb.__name__, [p.name for p in own])


def test_every_verb_reports_progress_as_done_of_total():
    pytest.importorskip("optuna")
    seen = {"track": [], "sweep": [], "tune": []}
    scenario = _scenario()
    A.track(scenario.replace(uncertainty=None), progress=lambda d, t: seen["track"].append((d, t)))
    A.sweep(scenario, runs=2, workers=1, progress=lambda d, t: seen["sweep"].append((d, t)))
    A.tune(scenario, trials=2, runs=2, workers=1,
           progress=lambda d, t: seen["tune"].append((d, t)))  # fmt: skip
    assert seen["track"][-1] == (600, 600) and seen["sweep"][-1] == (2, 2)
    assert seen["tune"] == [(1, 2), (2, 2)]
    for verb in (A.track, A.sweep, A.tune):
        with pytest.raises(A.InvalidInputError, match=r"callable\(done, total\)") as info:
            verb(scenario, progress=lambda fraction: None)
        assert info.value.field == "progress"


def test_a_subclass_error_keeps_its_own_attributes_across_pickle():
    err = A.errors.PathInfeasibleError("out of reach", "reach", 0.5, "joint1")
    back = pickle.loads(pickle.dumps(err))
    assert (back.cause, back.time, back.joint, back.field, str(back)) == (
        "reach", 0.5, "joint1", None, "out of reach")  # fmt: skip
