"""``tune`` on a real interface: trials with the scenario's signals, a torque-rate constraint."""

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.tuning import tune
from afbdsc_nlink.tuning.objective import objectives, rate_attrs, rate_constraint
from afbdsc_nlink.tuning.report import report_table

pytest.importorskip("optuna")
pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

PLANTS = A.Uncertainty(inertia_scale=(0.8, 1.2), disturbance=(0.0, 1.0))
SENSING = A.Sensing(resolution=1e-5, velocity="difference", delay=1)
ACTUATION = A.Actuation(cutoff=100.0, rate_limit=1000.0)

#: Two-link scenario: 4 plants of 1.2 s, Franka-like signals, a rate limit of 1000 N·m/s.
SC = A.Scenario(
    "two_link", duration=1.2, uncertainty=PLANTS, sensing=SENSING, actuation=ACTUATION,
    torque_rate_limit=1000.0,
)  # fmt: skip
SMALL = {"runs": 4, "workers": 1, "progress": False}


def test_a_trial_runs_the_scenario_s_sensing_and_actuation_as_a_sweep_does():
    tuning = tune(SC, trials=1, **SMALL)  # trial 0: the paper's gains
    study = A.sweep(SC, runs=4, seed=0, workers=1, progress=False)
    error, tv, _ = objectives([study.table])
    trial = tuning.study.trials[0]
    assert tuple(trial.values) == (error, tv)
    assert trial.user_attrs["rate_exceeded"] == rate_attrs([study.table])["rate_exceeded"]
    perfect = tune(SC.replace(sensing=None, actuation=None), trials=1, **SMALL)
    assert perfect.study.trials[0].values[0] != error  # the signals changed the trial


def test_the_tune_table_gives_the_rate_beside_the_error():
    table = tune(SC, trials=2, **SMALL).table
    assert {"rate_exceeded", "max_tau_rate_p95"} <= set(table)
    assert np.all((table["rate_exceeded"] >= 0) & (table["rate_exceeded"] <= 1))


def test_a_trial_over_the_rate_constraint_is_infeasible_and_one_under_it_feasible():
    strict = tune(SC, trials=1, search=A.Search(max_rate_exceeded=0.0), **SMALL)
    paper = strict.study.trials[0]  # the sign term: its commanded rate is over the limit
    assert paper.user_attrs["rate_exceeded"] > 0
    assert paper.constraints["rate_exceeded"] == paper.user_attrs["rate_exceeded"] > 0
    loose = tune(SC, trials=1, search=A.Search(max_rate_exceeded=1.0), **SMALL)
    assert loose.study.trials[0].constraints["rate_exceeded"] <= 0


def test_the_best_gains_are_a_feasible_trial_s_when_one_exists():
    free = tune(SC, trials=4, **SMALL).table
    done = free[free["state"] == "COMPLETE"].sort_values("error_p95")
    best, rest = done.iloc[0], done.iloc[1:]
    under = rest[rest["rate_exceeded"] < best["rate_exceeded"]]
    assert len(under), "the seeded trials hold a worse-error, lower-rate trial"
    allowed = float(under["rate_exceeded"].max())
    # The same seed draws the same first trials (the sampler's random start-up).
    held = tune(SC, trials=4, search=A.Search(max_rate_exceeded=allowed), **SMALL)
    table = held.table
    assert table["param_k1"].tolist() == free["param_k1"].tolist()
    chosen = table[table["best"]].iloc[0]
    assert chosen["rate_exceeded"] <= allowed and chosen["number"] != best["number"]


def test_a_trial_without_its_rate_is_infeasible():
    assert rate_constraint({}, 0.01) == 1.0
    assert rate_constraint({"rate_exceeded": 0.005}, 0.01) == pytest.approx(-0.005)


@pytest.mark.parametrize("value", [1.5, -0.1, "1 %", float("nan")])
def test_a_rate_constraint_that_is_not_a_fraction_is_refused(value):
    with pytest.raises(A.InvalidInputError) as info:
        A.Search(max_rate_exceeded=value)
    assert info.value.field == "max_rate_exceeded"


def test_a_rate_constraint_without_a_known_rate_limit_is_refused():
    with pytest.raises(A.InvalidInputError, match="needs a torque-rate limit") as info:
        tune(SC.replace(torque_rate_limit=None), trials=1,
             search=A.Search(max_rate_exceeded=0.01), **SMALL)  # fmt: skip
    assert info.value.field == "max_rate_exceeded"


def test_the_report_validates_under_the_tune_s_signals_and_gives_the_rate():
    tuning = tune(SC, trials=2, **SMALL)
    held = tuning.validate(runs=2)
    assert held.info["sensing"]["delay"] == 1 and held.info["actuation"]["rate_limit"] == 1000.0
    table = report_table(tuning, runs=2)
    row = table[(table["plants"] == "held-out") & (table["subset"] == "all")
                & (table["gains"] == "paper")].iloc[0]  # fmt: skip
    paper = held.table[held.table["controller"].str.endswith("paper")]
    frac = paper["rate_exceeded_fraction"].to_numpy(float).copy()
    frac[paper["diverged"].to_numpy(bool)] = 1.0
    assert row["rate_exceeded"] == float(np.mean(frac))
    assert np.isfinite(row["max_tau_rate_p95"])
