"""``tune``: seeded trials, resumed from SQLite, on Dask, pruned honestly, finite objectives."""

import sys

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.tuning import Tuning, tune
from afbdsc_nlink.tuning.objective import DIVERGED_ERROR, objectives, should_prune
from afbdsc_nlink.tuning.space import DEFAULT_SPACE, has_anti_windup, resolve_space

pytest.importorskip("optuna")

#: A small tune of the two-link arm: 4 plants of 1.2 s, in this process.
SMALL = {
    "duration": 1.2, "runs": 4, "torque_limit": None, "workers": 1, "progress": False,
    "uncertainty": A.Uncertainty(inertia_scale=(0.8, 1.2), disturbance=(0.0, 1.0)),
}  # fmt: skip

#: Objectives computed twice from the same runs agree to the last bit.
EXACT = 0.0


def _rows(tuning):
    table = tuning.table
    cols = ["number", "state", "error_p95", "tv_median"] + [
        c for c in table if c.startswith("param_")
    ]
    return table[cols]


def test_the_same_call_gives_the_same_trials():
    a = tune("two_link", None, trials=3, **SMALL)
    b = tune("two_link", None, trials=3, **SMALL)
    assert _rows(a).equals(_rows(b))


def test_trial_zero_is_the_papers_gains():
    tuning = tune("two_link", None, trials=1, **SMALL)
    row = tuning.table.iloc[0]
    assert row["paper"] and row["param_k1"] == 100.0 and row["param_robust"] == "sign"
    assert tuning.best_gains == A.AfbdscGains()


def test_a_second_call_on_the_same_sqlite_storage_continues_the_tune(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    first = _rows(tune("two_link", None, trials=2, storage=storage, **SMALL))
    resumed = tune("two_link", None, trials=4, storage=storage, **SMALL)
    table = resumed.table
    assert list(table["number"]) == [0, 1, 2, 3]
    assert _rows(resumed).iloc[:2].equals(first)
    again = tune("two_link", None, trials=4, storage=storage, **SMALL)  # done: runs nothing
    assert len(again.table) == 4


def test_a_storage_holding_another_tune_under_that_name_is_refused(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    tune("two_link", None, trials=1, storage=storage, study_name="s", **SMALL)
    other = {**SMALL, "runs": 3}
    with pytest.raises(A.InvalidInputError, match="holds a study 's' of another tune"):
        tune("two_link", None, trials=1, storage=storage, study_name="s", **other)


def test_a_tune_on_a_dask_local_cluster_gives_the_trials_of_one_process(local_dask):
    here = tune("two_link", None, trials=2, **SMALL)
    with local_dask(processes=True) as (_, client):
        on_dask = tune("two_link", None, trials=2, executor=client, **SMALL)
    assert _rows(on_dask).equals(_rows(here))


def test_objectives_stay_finite_when_plants_diverge():
    columns = {
        "run": np.arange(3),
        "max_abs_error": np.array([1e-3, np.nan, np.inf]),
        "tau_total_variation": np.array([2.0, np.nan, np.inf]),
        "diverged": np.array([False, True, True]),
    }
    error, tv, count = objectives([columns])
    assert error == DIVERGED_ERROR and np.isfinite(tv) and count == 3
    every = {**columns, "diverged": np.ones(3, dtype=bool)}
    assert np.isfinite(objectives([every])[:2]).all()


def test_infeasible_plants_are_left_out_of_the_objectives():
    columns = {
        "run": np.arange(2),
        "max_abs_error": np.array([1e-3, 5.0]),
        "tau_total_variation": np.array([1.0, 1.0]),
        "diverged": np.array([False, False]),
        "required_effort": np.array([0.5, 3.0]),
    }
    error, _, count = objectives([columns])
    assert error - 1e-3 == EXACT and count == 1


def test_the_median_rule_prunes_only_after_enough_trials_reached_the_stage():
    others = [[1.0, 1.0]] * 4
    assert not should_prune(9.0, 0, others, startup=5)
    assert should_prune(9.0, 0, [*others, [2.0]], startup=5)
    assert not should_prune(0.5, 0, [*others, [2.0]], startup=5)


def test_pruned_trials_ran_fewer_plants_and_carry_their_stage_errors(monkeypatch):
    monkeypatch.setattr("afbdsc_nlink.tuning.search.PRUNE_STARTUP", 1)
    tuning = tune("two_link", None, trials=6, stages=2, **SMALL)
    table = tuning.table
    pruned = table[table["state"] == "PRUNED"]
    assert len(pruned) and (pruned["plants_run"] == 2).all()
    assert (table[table["state"] == "COMPLETE"]["plants_run"] == 4).all()


def test_unknown_space_names_and_a_filter_shorter_than_dt_are_refused():
    with pytest.raises(A.InvalidInputError, match=r"unknown parameter\(s\) \['kp'\]"):
        resolve_space({"kp": (1.0, 2.0)}, 1e-3)
    with pytest.raises(A.InvalidInputError, match="below the control period"):
        resolve_space({"tau_f": (1e-4, 1e-2)}, 1e-3)


def test_anti_windup_is_searched_exactly_when_the_controller_has_it_and_the_torque_is_clipped():
    assert ("anti_windup" in resolve_space(None, 1e-3)) == has_anti_windup()
    assert "anti_windup" not in resolve_space(None, 1e-3, clipped=False)
    assert "anti_windup" in DEFAULT_SPACE


def test_a_point_the_controller_refuses_fails_its_trial_and_the_tune_goes_on():
    space = {"anti_windup": ["projection"], "k2": (1500.0, 2000.0)}  # dt k2 >= 1: refused
    clipped = {**SMALL, "torque_limit": "urdf"}
    tuning = tune("two_link", None, trials=2, space=space, **clipped)
    assert list(tuning.table["state"]) == ["FAIL", "FAIL"]


def test_a_space_override_fixes_a_parameter():
    tuning = tune("two_link", None, trials=2, space={"robust": "tanh", "k1": 80.0}, **SMALL)
    assert "param_robust" not in tuning.table and tuning.best_settings.robust == "tanh"
    assert tuning.best_gains.k1 == 80.0


def test_save_and_load_give_the_same_best_gains_and_table(tmp_path):
    tuning = tune("two_link", None, trials=2, **SMALL)
    tuning.save(tmp_path / "t")
    loaded = Tuning.load(tmp_path / "t")
    assert loaded.best_gains == tuning.best_gains
    assert loaded.best_settings == tuning.best_settings
    assert len(loaded.table) == 2


def test_validate_runs_paper_and_tuned_gains_on_held_out_plants():
    tuning = tune("two_link", None, trials=2, **SMALL)
    study = tuning.validate(runs=3)
    assert list(study.summary().index) == ["afbdsc paper", "afbdsc tuned"]
    assert study.info["seed"] == tuning.config["seed"] + 1


def test_figures_are_matplotlib_figures():
    from matplotlib.figure import Figure

    tuning = tune("two_link", None, trials=2, **SMALL)
    assert isinstance(tuning.plot_history(), Figure) and isinstance(tuning.plot_pareto(), Figure)


def test_without_optuna_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "optuna", None)
    with pytest.raises(A.MissingExtraError, match=r'pip install "afbdsc-nlink\[tune\]"'):
        tune("two_link", None, trials=1, **SMALL)


def test_validate_without_clipping_runs_the_tuned_gains_without_their_anti_windup():
    clipped = {**SMALL, "torque_limit": "urdf"}
    tuning = tune("two_link", None, trials=1, space={"anti_windup": "conditional"}, **clipped)
    assert tuning.best_settings.anti_windup == "conditional"
    study = tuning.validate(runs=2, torque_limit=None)
    assert study.info["gains_tuned"]["settings"]["anti_windup"] is None
    assert study.info["gains_paper"]["settings"]["anti_windup"] is None


def test_a_trial_whose_batches_raise_is_told_failed_and_the_error_reaches_the_caller(
    monkeypatch, tmp_path
):
    import optuna

    def broken(*args, **kwargs):
        raise RuntimeError("a worker fell over")

    monkeypatch.setattr("afbdsc_nlink.tuning.search.evaluate", broken)
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    with pytest.raises(RuntimeError, match="a worker fell over"):
        tune("two_link", None, trials=1, storage=storage, study_name="s", **SMALL)
    states = [t.state.name for t in optuna.load_study(study_name="s", storage=storage).trials]
    assert states == ["FAIL"]


def test_a_tune_is_the_function_after_its_package_is_imported():
    import afbdsc_nlink.tuning.gains_file  # noqa: F401  (what the command line imports)

    assert callable(A.tune) and A.tune is tune
