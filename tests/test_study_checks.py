"""Study's figures and store refuse what they cannot use, naming it."""

import json

import pytest

import afbdsc_nlink as A

pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def study():
    return A.sweep("two_link", None, 0.3, runs=3, t_settle=0.1, workers=1, progress=False,
                   uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.2)))  # fmt: skip


@pytest.mark.parametrize("field", ["controller", "diverged"])
def test_plot_curve_on_a_non_numeric_field_is_refused_naming_it(study, field):
    with pytest.raises(A.InvalidInputError, match=rf"field '{field}' holds"):
        study.plot_curve(field)


def test_plot_curve_on_a_field_that_is_not_text_is_refused(study):
    with pytest.raises(A.InvalidInputError, match="field must be the name of a column"):
        study.plot_curve(3)


@pytest.mark.parametrize("bins", [0, -1, 2.5, "4", True])
def test_plot_curve_refuses_bins_that_are_not_a_positive_integer(study, bins):
    with pytest.raises(A.InvalidInputError, match="bins must be an integer >= 1"):
        study.plot_curve("inertia_scale", bins=bins)


def test_plot_curve_with_one_bin_draws(study):
    figure = study.plot_curve("inertia_scale", bins=1)
    assert figure.axes


def test_a_store_whose_description_is_a_json_list_is_refused(tmp_path):
    store = tmp_path / "store"
    store.mkdir()
    (store / "study.json").write_text(json.dumps([1, 2]))
    with pytest.raises(A.InvalidInputError, match="study.json is a JSON list"):
        A.sweep("two_link", None, 0.3, runs=2, t_settle=0.1, workers=1, progress=False,
                uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.2)), store=store)  # fmt: skip
    assert json.loads((store / "study.json").read_text()) == [1, 2]  # left as it was
