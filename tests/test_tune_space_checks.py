"""A tune's search space and progress callback are refused by name before the first trial."""

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.tuning import tune
from afbdsc_nlink.tuning.space import has_anti_windup, resolve_space

pytest.importorskip("optuna")

#: One trial of one 0.3 s plant of the two-link arm, in this process.
TINY = {
    "duration": 0.3, "runs": 1, "trials": 1, "t_settle": 0.1, "torque_limit": None,
    "workers": 1, "uncertainty": A.Uncertainty(inertia_scale=(0.9, 1.1)),
}  # fmt: skip


@pytest.mark.parametrize(
    ("space", "match"),
    [
        ({"k1": "abc"}, r"space\['k1'\] must be a number"),
        ({"k1": ("a", "b")}, r"space\['k1'\] must be a numeric range"),
        ({"gamma": (1e-3, "1")}, r"space\['gamma'\] must be a numeric range"),
        ({"k2": True}, r"space\['k2'\] must be a number"),
        ({"d0": [1.0, "x"]}, r"space\['d0'\] must be a number"),
        ({"epsilon": None}, r"space\['epsilon'\] must be a number"),
        ({1: (1.0, 2.0)}, r"parameter names \(text\)"),
    ],
    ids=["text", "text-range", "half-text-range", "bool", "text-choice", "none", "int-key"],
)
def test_a_malformed_entry_is_refused_naming_the_parameter(space, match):
    with pytest.raises(A.InvalidInputError, match=match):
        resolve_space(space, 1e-3, clipped=True)


@pytest.mark.skipif(not has_anti_windup(), reason="the controller has no anti_windup setting")
def test_anti_windup_without_a_torque_limit_is_refused_naming_the_limit():
    with pytest.raises(A.InvalidInputError, match="needs a torque limit"):
        tune("two_link", None, space={"anti_windup": ["none", "bypass"]}, progress=False, **TINY)


def test_a_fixed_tau_f_below_dt_is_refused_as_a_range_is():
    with pytest.raises(A.InvalidInputError, match=r"tau_f'\] = 0.0005 s is below the control"):
        resolve_space({"tau_f": 5e-4}, 1e-3)
    with pytest.raises(A.InvalidInputError, match=r"tau_f'\] starts at 0.0005 s"):
        resolve_space({"tau_f": (5e-4, 0.01)}, 1e-3)


def test_a_tau_f_choice_below_dt_is_refused():
    with pytest.raises(A.InvalidInputError, match="below the control period"):
        resolve_space({"tau_f": [0.01, 5e-4]}, 1e-3)


def test_a_fixed_tau_f_at_dt_is_taken():
    assert resolve_space({"tau_f": 1e-3}, 1e-3)["tau_f"] == 1e-3


@pytest.mark.parametrize("progress", [lambda row: None, "yes", 3], ids=["one-arg", "text", "int"])
def test_a_progress_of_the_wrong_shape_is_refused_before_the_first_trial(progress, tmp_path):
    db = tmp_path / "tune.db"
    with pytest.raises(A.InvalidInputError, match="progress must be"):
        tune("two_link", None, progress=progress, storage=f"sqlite:///{db}", **TINY)
    assert not db.exists()  # refused before the study was created, let alone a trial run


def test_a_progress_of_done_and_total_is_called_per_trial():
    calls = []
    tune("two_link", None, progress=lambda done, total: calls.append((done, total)), **TINY)
    assert calls == [(1, 1)]
