"""A scenario's sensing, actuation, rate limit and bounds: every verb runs them, the same way."""

import warnings

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.control.spec import ControllerSpec
from afbdsc_nlink.sim.plant import engine_plants
from afbdsc_nlink.sim.signal_rows import signal_rows
from afbdsc_nlink.sim.simulate import simulate

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

DURATION, SETTLE = 0.4, 0.1
NOISY = A.Sensing(resolution=1e-5, q_noise=1e-5, dq_noise=1e-3, delay=2, loss=0.05)
LIMITED = A.Actuation(delay=1, cutoff=100.0, rate_limit=1000.0)
PLANTS = A.Uncertainty(inertia_scale=(0.9, 1.3), payload=(0.0, 0.5))


def _flat(robot, **kw):
    return A.track(robot, None, DURATION, t_settle=SETTLE, **kw)


def test_sensing_and_actuation_are_exported_from_the_package():
    assert "Sensing" in A.__all__ and "Actuation" in A.__all__
    from afbdsc_nlink.sim.actuation import Actuation
    from afbdsc_nlink.sim.sensing import Sensing

    assert A.Sensing is Sensing and A.Actuation is Actuation


def test_a_sweep_row_with_noise_delay_and_a_rate_limit_is_its_track_run_to_the_last_bit(
    two_link,
):
    sc = A.Scenario(
        two_link, duration=DURATION, timing=A.Timing(t_settle=SETTLE), uncertainty=PLANTS,
        sensing=NOISY, actuation=LIMITED, torque_rate_limit=1000.0,
    )  # fmt: skip
    study = A.sweep(sc, runs=3, seed=4, workers=1, progress=False)
    for r, draw in enumerate(PLANTS.draws(3, 4)):  # every row, not only the first
        one = A.track(sc.replace(
            uncertainty=A.Uncertainty(**vars(draw)), sensing=NOISY.for_run(r),
            actuation=LIMITED.for_run(r),
        ))  # fmt: skip
        row = study.table.iloc[r]
        for key in ("max_abs_error", "rmse", "max_abs_tau", "max_tau_rate",
                    "rate_exceeded_fraction"):  # fmt: skip
            assert max(one.metrics[key]) == row[key], (r, key)
    assert one.q_measured is not None and one.tau_commanded is not None
    assert study.info["sensing"]["delay"] == 2 and study.info["torque_rate_limit"] == [1000.0]


def test_track_runs_the_signals_with_the_seeds_as_given(two_link):
    out = _flat(two_link, sensing=NOISY, actuation=LIMITED)
    sensing, actuation = signal_rows(NOISY, LIMITED, [None])
    assert sensing[0] == NOISY and actuation[0] == LIMITED
    ref = A.default_reference(two_link)
    plant = engine_plants("pinocchio")(two_link, None)
    ctrl = ControllerSpec("afbdsc").build(two_link, 1e-3)
    by_hand = simulate(plant, ctrl, ref, DURATION, t_settle=SETTLE, sensing=sensing[0],
                       actuation=actuation[0])  # fmt: skip
    assert np.array_equal(out.q, by_hand.q) and np.array_equal(out.tau, by_hand.tau)
    assert np.array_equal(out.q_measured, by_hand.q_measured)


def test_track_honours_an_uncertainty_s_noise_and_delays(two_link):
    clean = _flat(two_link)
    noisy = _flat(two_link, uncertainty=A.Uncertainty(q_noise=1e-4, sensing_delay=2,
                                                       actuation_delay=1))  # fmt: skip
    same = _flat(two_link, sensing=A.Sensing(q_noise=1e-4, delay=2),
                 actuation=A.Actuation(delay=1))  # fmt: skip
    assert noisy.q_measured is not None and noisy.tau_commanded is not None
    assert not np.array_equal(clean.q, noisy.q)
    assert np.array_equal(noisy.q, same.q) and np.array_equal(noisy.tau, same.tau)


def test_the_scenario_field_and_the_flat_shorthand_are_one_run(two_link):
    sc = A.Scenario(two_link, duration=DURATION, timing=A.Timing(t_settle=SETTLE),
                    sensing=NOISY, actuation=LIMITED)  # fmt: skip
    a, b = A.track(sc), _flat(two_link, sensing=NOISY, actuation=LIMITED)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau_commanded, b.tau_commanded)


def test_perfect_signals_in_a_scenario_give_the_bits_of_none(two_link):
    a = _flat(two_link, sensing=A.Sensing(), actuation=A.Actuation())
    b = _flat(two_link)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert a.q_measured is None and a.tau_commanded is None


def test_the_scenario_s_bounds_flag_a_run_diverged(two_link):
    with pytest.raises(A.DivergenceError):
        _flat(two_link, torque_bound=1.0)
    with pytest.raises(A.DivergenceError) as info:
        A.track(two_link, None, 2.0, controller="pd_gravity", sensing=A.Sensing(delay=40),
                error_bound=0.5)  # fmt: skip
    assert 0 < info.value.result.info["diverged_at"] < 2.0


def test_a_sweep_counts_a_run_past_its_error_bound_as_diverged(two_link):
    sc = A.Scenario(two_link, duration=1.0, controller="pd_gravity", timing=A.Timing(
        t_settle=SETTLE), sensing=A.Sensing(delay=40), error_bound=0.5)  # fmt: skip
    table = A.sweep(sc, runs=2, workers=1, progress=False).table
    assert table["diverged"].all()


def test_the_rate_limit_of_a_scenario_is_the_one_the_metrics_count(two_link):
    out = _flat(two_link, torque_rate_limit=[50.0, 50.0])
    rates = np.abs(np.diff(out.tau, axis=0)) / 1e-3
    assert out.metrics["rate_exceeded_fraction"] == np.mean(rates > 50.0, axis=0).tolist()
    assert "rate_exceeded_fraction" not in _flat(two_link).metrics  # two_link: none known


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"sensing": {"delay": 1}}, "sensing"),
        ({"actuation": A.Sensing()}, "actuation"),
        ({"torque_rate_limit": [1000.0, -1.0]}, "torque_rate_limit"),
        ({"torque_rate_limit": "fast"}, "torque_rate_limit"),
        ({"error_bound": 0.0}, "error_bound"),
        ({"torque_bound": float("nan")}, "torque_bound"),
    ],
)
def test_a_scenario_refuses_wrong_signal_fields_by_name(two_link, kw, field):
    with pytest.raises(A.InvalidInputError) as info:
        A.Scenario(two_link, **kw)
    assert info.value.field == field


def test_a_delay_longer_than_the_run_is_refused_naming_what_made_it(two_link):
    with pytest.raises(A.InvalidInputError) as info:
        _flat(two_link, sensing=A.Sensing(delay=10**9))
    assert info.value.field == "sensing.delay"
    with pytest.raises(A.InvalidInputError) as info:
        A.sweep(two_link, None, DURATION, t_settle=SETTLE, runs=2, progress=False,
                uncertainty=A.Uncertainty(actuation_delay=(0, 1e6)))  # fmt: skip
    assert info.value.field == "uncertainty.actuation_delay"


def test_a_ur_arm_runs_at_500_hz_with_its_timing_and_actuation(ur5):
    timing = A.Timing.ur(t_settle=0.1)
    assert timing.dt == 2e-3 and A.Timing.franka().dt == 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = A.track(ur5, None, 0.2, controller="computed_torque", timing=timing,
                      actuation=A.Actuation.ur())  # fmt: skip
    assert np.allclose(np.diff(out.t), 2e-3)
    assert np.array_equal(out.tau[1:], out.tau_commanded[:-1])  # one sample late


def test_the_summary_gives_the_rate_beside_the_error_and_feasibility_in_rate(panda):
    sc = A.Scenario(
        panda, duration=0.3, timing=A.Timing(t_settle=0.1), uncertainty=PLANTS,
        actuation=A.Actuation.franka(), torque_limit="urdf",
        controller=("afbdsc", "computed_torque"),
    )  # fmt: skip
    study = A.sweep(sc, runs=3, seed=2, workers=1, progress=False)
    summary = study.summary()
    for name, group in study.table.groupby("controller"):
        row = summary.loc[name]
        assert row["median_max_tau_rate"] == np.median(group["max_tau_rate"])
        assert row["median_rate_exceeded"] == np.median(group["rate_exceeded_fraction"])
        assert row["feasible_in_rate_runs"] == np.sum(group["required_rate"] <= 0.9)
    assert (summary["median_max_tau_rate"] > 0).all()


def test_a_robot_without_a_rate_limit_has_no_rate_feasibility_in_its_summary(two_link):
    sc = A.Scenario(two_link, duration=DURATION, timing=A.Timing(t_settle=SETTLE))
    summary = A.sweep(sc, runs=2, seed=0, workers=1, progress=False).summary()
    assert summary["median_rate_exceeded"].isna().all()
    assert summary["feasible_in_rate_runs"].isna().all()
    assert (summary["median_max_tau_rate"] > 0).all()
