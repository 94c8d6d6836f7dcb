"""An adaptive controller's parameters in the result: θ̂(t) logged, saved, loaded, plotted."""

import json

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model.regressor import Regressor
from afbdsc_nlink.sim.reference_input import default_reference
from afbdsc_nlink.views.parameters import unit

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

DURATION = 1.2


@pytest.fixture(scope="module")
def adaptive_run(two_link):
    ctrl = A.make_controller("slotine_li", two_link, gamma=0.5)
    plant = A.UncertainPlant(two_link, delta_m=0.3)
    result = A.simulate(plant, ctrl, default_reference(two_link), DURATION, log_every=7)
    return ctrl, result


def test_the_last_logged_estimate_is_the_controllers_final_one(adaptive_run):
    ctrl, result = adaptive_run
    assert result.theta_hat.shape == (result.t.size, ctrl.parameters)
    assert np.array_equal(result.theta_hat[-1], ctrl.theta_hat)


def test_the_estimate_starts_at_the_urdf_and_moves(two_link, adaptive_run):
    _, result = adaptive_run
    urdf = Regressor(two_link).theta
    assert result.info["theta_hat_initial"] == urdf.tolist()
    assert np.max(np.abs(result.theta_hat[-1] - urdf)) > 0.0  # a wrong plant: it adapts


def test_the_parameters_are_named(adaptive_run):
    ctrl, result = adaptive_run
    assert result.info["parameter_names"] == ctrl.parameter_names()
    assert len(result.info["parameter_names"]) == result.theta_hat.shape[1]


def test_a_controller_without_parameters_logs_none(two_link):
    result = A.track(two_link, None, 0.1, controller="computed_torque", t_settle=0.0)
    assert result.theta_hat is None
    assert "parameter_names" not in result.info and "theta_hat_initial" not in result.info


def test_the_log_does_not_change_the_run(two_link, adaptive_run):
    ctrl, result = adaptive_run
    plain = A.make_controller("slotine_li", two_link, gamma=0.5)
    plain.adaptive_parameters = lambda: None  # the loop then logs nothing
    again = A.simulate(
        A.UncertainPlant(two_link, delta_m=0.3), plain,
        default_reference(two_link), DURATION, log_every=7,
    )  # fmt: skip
    assert again.theta_hat is None
    assert np.array_equal(again.q, result.q) and np.array_equal(again.tau, result.tau)
    assert np.array_equal(plain.theta_hat, ctrl.theta_hat)


def test_save_and_load_keep_theta_hat_to_the_bit(adaptive_run, tmp_path):
    _, result = adaptive_run
    back = A.TrackingResult.load(result.save(tmp_path / "run.npz"))
    assert np.array_equal(back.theta_hat, result.theta_hat)
    assert back.info["parameter_names"] == result.info["parameter_names"]


def test_a_file_whose_theta_hat_does_not_match_its_names_is_refused(adaptive_run, tmp_path):
    _, result = adaptive_run
    path = result.save(tmp_path / "run.npz")
    with np.load(path) as data:
        arrays = dict(data)
    info = json.loads(str(arrays["info"]))
    info["parameter_names"] = info["parameter_names"][:-1]
    arrays["info"] = np.array(json.dumps(info))
    np.savez(path, **arrays)
    with pytest.raises(A.InvalidInputError, match="theta_hat must be real numbers of shape"):
        A.TrackingResult.load(path)


def test_a_truncated_result_keeps_its_rows_of_theta_hat(adaptive_run):
    _, result = adaptive_run
    head = result.truncated(5)
    assert np.array_equal(head.theta_hat, result.theta_hat[:5])


def test_the_theta_hat_figure_has_a_panel_per_body(adaptive_run):
    _, result = adaptive_run
    fig = result.plot("theta_hat")
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in visible] == ["joint1", "joint2"]
    assert all(len(ax.lines) == 10 for ax in visible)  # the ten inertial parameters of a body


def test_the_theta_hat_figure_of_a_run_without_parameters_is_refused(two_link):
    result = A.track(two_link, None, 0.1, controller="computed_torque", t_settle=0.0)
    with pytest.raises(A.InvalidInputError, match="logged its adaptive parameters"):
        result.plot("theta_hat")


def test_a_parameter_is_labelled_with_its_si_unit():
    assert [unit(k) for k in ("m", "mc_y", "I_xz", "viscous", "coulomb")] == [
        "kg", "kg·m", "kg·m²", "N·m·s/rad", "N·m",
    ]  # fmt: skip
