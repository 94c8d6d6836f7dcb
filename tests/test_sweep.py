"""Batched runs and sweep(): equal to track(), masked divergence, seeded sampling, files, resume."""

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.errors import InvalidInputError
from afbdsc_nlink.results.metrics import metric_names
from afbdsc_nlink.sim.reference_input import default_reference
from afbdsc_nlink.sim.uncertainty import PlantDraw
from afbdsc_nlink.study import Study, Uncertainty, sweep
from afbdsc_nlink.study.batches import simulate_draws

#: Panda's default reference asks more than its 87 N·m on some sampled plants; that warning
#: has its own test (test_over_effort_is_one_warning_for_the_study).
pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

DRAWS = [
    PlantDraw(),
    PlantDraw(inertia_scale=1.3),
    PlantDraw(inertia_scale=1.2, payload=2.0, disturbance=0.5),
    PlantDraw(0.9, 0.0, 0.7, viscous_friction=0.3, coulomb_friction=0.1, q0_error=0.02),
    PlantDraw(1.1, 1.5, 0.0, viscous_friction=0.2, coulomb_friction=0.2, q0_error=-0.01),
]


@pytest.fixture(scope="module")
def panda():
    return A.load_robot("panda")


def _one(robot, ref, duration, draw, **kw):
    """``track`` of one draw: the same plant as the batch's row."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", A.TorqueLimitWarning)
        return A.track(robot, ref, duration, uncertainty=Uncertainty(**vars(draw)), **kw)


def _assert_row(one, batch, i):
    """A run of a batch is the same bits as the run alone: every metric of it."""
    for key, value in one.run_metrics.items():
        assert np.array_equal(np.asarray(value), batch.metrics[key][i], equal_nan=True), (i, key)


@pytest.mark.parametrize("name", ["afbdsc", "bafc", "computed_torque", "pd_gravity"])
def test_each_batched_run_is_track_to_the_last_bit(panda, name):
    # The default settings (sgn(s), finite-difference q̈), where the loop amplifies any
    # last-bit difference: equal metrics here mean equal arithmetic all along.
    ref = default_reference(panda)
    batch = simulate_draws(panda, A.make_controller(name, panda), ref, 1.5, DRAWS)
    for i, draw in enumerate(DRAWS):
        _assert_row(_one(panda, ref, 1.5, draw, controller=name), batch, i)


def test_a_batch_row_logs_the_trajectory_of_track(two_link):
    ref = default_reference(two_link)
    draws = [PlantDraw(1.2, 0.5, 0.4), PlantDraw(0.9, 0.0, 0.0, 0.1, 0.05, 0.01)]
    ctrl = A.make_controller("afbdsc", two_link)  # coupled networks (n = 2)
    batch = simulate_draws(two_link, ctrl, ref, 1.2, draws, log_every=1)
    for i, draw in enumerate(draws):
        one = _one(two_link, ref, 1.2, draw)
        assert np.array_equal(one.q, batch.log.q[:, i]) and np.array_equal(
            one.tau, batch.log.tau[:, i]
        )


def test_friction_slows_a_free_joint():
    robot = A.load_robot("two_link")
    plant = A.UncertainPlant(robot, friction=A.sim.Friction(viscous=2.0))
    q = np.zeros(2)
    dq = np.array([1.0, 0.0])
    tau = robot.inverse_dynamics(q, np.zeros(2), np.zeros(2))  # holds gravity, not motion
    free = A.UncertainPlant(robot).acceleration(0.0, q, dq, tau)
    damped = plant.acceleration(0.0, q, dq, tau)
    expected = robot.forward_dynamics(q, dq, tau - np.array([2.0, 0.0]))
    np.testing.assert_allclose(damped, expected, rtol=1e-14)
    assert damped[0] < free[0]


def test_a_diverging_run_is_masked_and_the_others_go_on(panda):
    ref = default_reference(panda)
    draws = [PlantDraw(), PlantDraw(disturbance=1e9), PlantDraw(1.2)]
    ctrl = A.make_controller("computed_torque", panda)
    batch = simulate_draws(panda, ctrl, ref, 1.2, draws)
    assert np.isnan(batch.diverged_at[[0, 2]]).all()
    assert 0.0 < batch.diverged_at[1] < 1.2
    for i in (0, 2):
        _assert_row(_one(panda, ref, 1.2, draws[i], controller="computed_torque"), batch, i)
    assert np.isfinite(batch.metrics["max_abs_tau"][1]).all()  # its samples before it diverged
    with pytest.raises(A.DivergenceError) as err:
        _one(panda, ref, 1.2, draws[1], controller="computed_torque")
    assert err.value.time == batch.diverged_at[1]
    _assert_row(err.value.result, batch, 1)  # the partial metrics too


def test_dropping_a_run_keeps_the_others_own_payload_models(panda):
    ref = default_reference(panda)
    draws = [PlantDraw(payload=1.0), PlantDraw(payload=2.0, disturbance=1e9),
             PlantDraw(1.2), PlantDraw(0.9, payload=0.5, disturbance=0.3)]  # fmt: skip
    ctrl = A.make_controller("computed_torque", panda)
    batch = simulate_draws(panda, ctrl, ref, 1.2, draws)
    assert np.isfinite(batch.diverged_at[1]) and np.isnan(batch.diverged_at[[0, 2, 3]]).all()
    for i in (0, 2, 3):
        _assert_row(_one(panda, ref, 1.2, draws[i], controller="computed_torque"), batch, i)


def test_uncertainty_sampling_is_seeded_and_per_field():
    u = Uncertainty(inertia_scale=(0.8, 1.5), payload=(0.0, 3.0))
    a, b = u.sample(50, seed=3), u.sample(50, seed=3)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["inertia_scale"], u.sample(50, seed=4)["inertia_scale"])
    assert a["inertia_scale"].min() >= 0.8 and a["inertia_scale"].max() <= 1.5
    other = Uncertainty(inertia_scale=(0.8, 1.5), payload=(0.0, 1.0)).sample(50, seed=3)
    assert np.array_equal(other["inertia_scale"], a["inertia_scale"])  # one field's own stream
    assert np.array_equal(Uncertainty(payload=[0.0, 1.0, 2.0]).sample(3, 0)["payload"], [0, 1, 2])
    assert u.varied() == ["inertia_scale", "payload"]


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"inertia_scale": (1.0, 2.0, 3.0)}, "a tuple is a range"),
        ({"inertia_scale": 0.0}, "inertia_scale must be > 0"),
        ({"payload": (-1.0, 1.0)}, "payload must be >= 0"),
        ({"disturbance": (1.0, 0.0)}, "high < low"),
        ({"q0_error": "big"}, "must be a number"),
        ({"friction": (0.0, 1.0)}, "two friction fields"),
    ],
)
def test_bad_uncertainty_is_refused_by_name(kwargs, words):
    with pytest.raises(InvalidInputError, match=words):
        Uncertainty(**kwargs)


def test_explicit_values_must_match_runs():
    with pytest.raises(InvalidInputError, match="3 explicit values; the study has runs = 4"):
        Uncertainty(payload=[0.0, 1.0, 2.0]).sample(4, 0)


SMALL = {
    "duration": 0.3,
    "runs": 6,
    "seed": 1,
    "uncertainty": Uncertainty(inertia_scale=(0.8, 1.5), payload=(0.0, 3.0), disturbance=(0, 1)),
    "controllers": ("afbdsc", "computed_torque"),
    "batch_size": 4,
    "progress": False,
    "t_settle": 0.1,
}


@pytest.fixture(scope="module")
def small_study():
    return sweep("panda", None, workers=1, **SMALL)


def test_the_table_has_a_row_per_run_and_controller(small_study):
    table = small_study.table
    assert len(table) == 12
    assert list(table.columns[:2]) == ["run", "controller"]
    for column in ("inertia_scale", "payload", "disturbance", "viscous_friction",
                   "coulomb_friction", "q0_error", *metric_names(0.1), "effort_ratio",
                   "theta_norm_final", "diverged", "diverged_at_s", "wall_time_s"):  # fmt: skip
        assert column in table.columns
    a = table[table.controller == "afbdsc"]
    c = table[table.controller == "computed_torque"]
    assert np.array_equal(a["payload"].to_numpy(), c["payload"].to_numpy())  # the same plants
    assert not table["diverged"].any()


def test_process_pool_gives_the_same_table(small_study):
    other = sweep("panda", None, workers=2, **SMALL)
    _same(small_study.table, other.table)


def test_study_saves_and_loads(small_study, tmp_path):
    path = small_study.save(tmp_path / "study.parquet")
    back = Study.load(path)
    pd.testing.assert_frame_equal(back.table, small_study.table)
    assert back.info["runs"] == 6 and back.info["controllers"] == ["afbdsc", "computed_torque"]
    summary = back.summary(tolerance=1e-2)
    assert list(summary.index) == ["afbdsc", "computed_torque"]
    assert set(summary.columns) >= {"median", "p95", "worst", "within_tolerance", "diverged"}


def test_a_parquet_file_that_is_not_a_study_is_refused(tmp_path):
    path = tmp_path / "other.parquet"
    pd.DataFrame({"x": [1, 2]}).to_parquet(path)
    with pytest.raises(InvalidInputError, match="not a study"):
        Study.load(path)


def test_store_refuses_another_study(tmp_path):
    sweep("two_link", None, store=tmp_path / "s", workers=1, **{**SMALL, "runs": 2})
    with pytest.raises(InvalidInputError, match="holds another study"):
        sweep("two_link", None, store=tmp_path / "s", workers=1, **{**SMALL, "runs": 3})


def test_a_rerun_with_a_store_reads_the_batches_back(tmp_path):
    first = sweep("two_link", None, store=tmp_path / "s", workers=1, **SMALL)
    again = sweep("two_link", None, store=tmp_path / "s", workers=1, **SMALL)
    assert again.info["resumed_batches"] == 4
    pd.testing.assert_frame_equal(first.table, again.table)


RESUMABLE = textwrap.dedent(
    """
    import sys, threading
    from pathlib import Path
    from afbdsc_nlink.study import Uncertainty, sweep

    def park_after_two(done, total):  # two batches stored: say so, then wait to be killed
        if done == 2:
            Path(sys.argv[2]).write_text("parked")
            threading.Event().wait()

    if __name__ == "__main__":
        sweep("two_link", None, 2.0, runs=8, seed=5, batch_size=1, workers=1,
              progress=park_after_two,
              uncertainty=Uncertainty(inertia_scale=(0.8, 1.5), disturbance=(0, 1)),
              controllers=("afbdsc",), store=sys.argv[1])
    """
)


def test_resume_after_a_kill(tmp_path):
    script = tmp_path / "job.py"
    script.write_text(RESUMABLE)
    store, parked = tmp_path / "store", tmp_path / "parked"
    proc = subprocess.Popen([sys.executable, str(script), str(store), str(parked)])
    try:
        deadline = time.monotonic() + 300  # a deadline for a slow machine, not a duration
        while not parked.exists():
            assert proc.poll() is None, "the job ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    written = len(list(store.glob("batch-*.parquet")))
    assert written == 2
    kwargs = {"runs": 8, "seed": 5, "batch_size": 1, "workers": 1, "progress": False,
              "uncertainty": Uncertainty(inertia_scale=(0.8, 1.5), disturbance=(0, 1)),
              "controllers": ("afbdsc",)}  # fmt: skip
    resumed = sweep("two_link", None, 2.0, store=store, **kwargs)
    assert resumed.info["resumed_batches"] == written
    fresh = sweep("two_link", None, 2.0, **kwargs)
    _same(fresh.table, resumed.table)


def test_dask_local_cluster_gives_the_same_table_bit_for_bit(small_study, local_dask):
    with local_dask(processes=True) as (cluster, client):
        on_dask = sweep("panda", None, executor=client, **SMALL)
        by_address = sweep("panda", None, executor=cluster.scheduler_address, **SMALL)
        # Two studies at once on one client: each gets its own tasks back.
        other = {**SMALL, "uncertainty": Uncertainty(inertia_scale=2.0)}
        with ThreadPoolExecutor(2) as threads:
            first = threads.submit(sweep, "panda", None, executor=client, **SMALL)
            second = threads.submit(sweep, "panda", None, executor=client, **other)
            together = first.result(), second.result()
    _same(small_study.table, on_dask.table)
    _same(small_study.table, by_address.table)
    _same(small_study.table, together[0].table)
    assert (together[1].table["inertia_scale"] == 2.0).all()


def test_a_robot_that_is_not_a_robot_is_refused():
    with pytest.raises(InvalidInputError, match="sweep needs a robot name"):
        sweep(A.PrintedTwoLink(), None, **SMALL)


def test_unknown_controllers_are_refused():
    with pytest.raises(InvalidInputError, match="Unknown controller 'lqr'"):
        sweep("two_link", None, **{**SMALL, "controllers": ("lqr",)})


def _same(a, b):
    """Equal to the last bit, but for the wall time."""
    pd.testing.assert_frame_equal(
        a.drop(columns="wall_time_s"), b.drop(columns="wall_time_s"), check_exact=True
    )


def test_without_the_extra_the_error_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    with pytest.raises(A.MissingExtraError, match=r'pip install "afbdsc-nlink\[sweep\]"'):
        sweep("two_link", None, **SMALL)


def test_torque_limit_clips_as_track_does(panda):
    ref = default_reference(panda)
    limit = 0.5 * np.asarray(panda.effort_limit)
    ctrl = A.make_controller("afbdsc", panda)
    batch = simulate_draws(panda, ctrl, ref, 1.2, DRAWS[:3], torque_limit=limit)
    for i, draw in enumerate(DRAWS[:3]):
        _assert_row(_one(panda, ref, 1.2, draw, torque_limit=limit), batch, i)
    assert np.all(batch.metrics["max_abs_tau"] <= limit)


@pytest.mark.filterwarnings("default::afbdsc_nlink.errors.TorqueLimitWarning")
def test_over_effort_is_one_warning_for_the_study():
    with pytest.warns(A.TorqueLimitWarning, match="more torque than their URDF effort") as got:
        study = sweep("panda", None, workers=1, **{**SMALL, "uncertainty": Uncertainty(
            inertia_scale=2.0, payload=3.0)})  # fmt: skip
    assert len([w for w in got if issubclass(w.category, A.TorqueLimitWarning)]) == 1
    assert (study.table["effort_ratio"] > 1).any()
    clipped = sweep("panda", None, workers=1, torque_limit="urdf", **{**SMALL, "uncertainty":
                    Uncertainty(inertia_scale=2.0, payload=3.0)})  # fmt: skip
    assert (clipped.table["effort_ratio"] <= 1 + 1e-12).all()
    assert (clipped.table["saturated_fraction"] > 0).any()


def test_t_settle_at_or_after_the_end_is_refused():
    with pytest.raises(InvalidInputError, match="t_settle = 0.3 s is not before the end"):
        sweep("two_link", None, **{**SMALL, "t_settle": 0.3})


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"controllers": None}, "controllers must be names"),
        ({"controllers": 5}, "controllers must be names"),
        ({"controller_options": {"afbdsc": 3}}, "must be a mapping of options"),
        ({"controller_options": {"bafc": {}}}, "not among the controllers"),
        ({"executor": "notanaddress"}, "is not a scheduler address"),
        ({"executor": 3}, "executor must be None"),
        ({"controllers": ("pd_gravity",), "gains": A.AfbdscGains()}, "gains and settings are"),
        ({"torque_limit": [1.0, 2.0, 3.0]}, "torque_limit"),
        ({"torque_limit": -1.0}, "torque_limit must be 2 values > 0"),
        ({"uncertainty": Uncertainty(q0_error=2e4)}, "run 0: q0_error = 20000 rad"),
    ],
)
def test_bad_sweep_arguments_are_refused_before_anything_runs(tmp_path, changes, words):
    store = tmp_path / "store"
    with pytest.raises(InvalidInputError, match=words):
        sweep("two_link", None, store=store, **{**SMALL, **changes})
    assert not store.exists()


def test_the_store_knows_the_reference_and_the_robot(tmp_path):
    robot = A.load_robot("two_link")
    base = A.SineReference([0.3, 0.5], 1.0)
    shifted = A.SineReference([0.3, 0.5], 1.0, offset=[0.2, 0.0])
    sweep(robot, base, store=tmp_path / "a", workers=1, **SMALL)
    with pytest.raises(InvalidInputError, match="holds another study"):
        sweep(robot, shifted, store=tmp_path / "a", workers=1, **SMALL)
    with pytest.raises(InvalidInputError, match="holds another study"):
        sweep(robot.perturbed(1.5), base, store=tmp_path / "a", workers=1, **SMALL)


def test_a_plain_function_reference_resumes(tmp_path):
    def q_d(t):
        return np.array([0.3 * np.sin(t), 0.5 * np.sin(t)])

    first = sweep("two_link", q_d, store=tmp_path / "f", workers=1, **SMALL)
    again = sweep("two_link", q_d, store=tmp_path / "f", workers=1, **SMALL)
    assert again.info["resumed_batches"] == 4
    _same(first.table, again.table)


def test_a_curve_where_every_run_diverged_is_drawn(tmp_path):
    table = pd.DataFrame({
        "run": [0, 1, 2, 3], "controller": ["afbdsc"] * 4, "inertia_scale": [1.0, 1.1, 1.9, 2.0],
        "max_abs_error": [1e-3, 2e-3, np.nan, np.nan],
        "diverged": [False, False, True, True],
    })  # fmt: skip
    study = Study(table, {"controllers": ["afbdsc"], "varied": ["inertia_scale"], "runs": 4,
                          "robot": "x", "duration": 2.0, "seed": 0})  # fmt: skip
    from afbdsc_nlink.views.study import plot_robustness_curve

    path = plot_robustness_curve(study, tmp_path / "c.png", bins=2)
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert np.isinf(study.summary()["worst"]["afbdsc"])
    assert np.isnan(study.summary()["over_effort"]["afbdsc"])  # no effort limits known


def test_the_batch_size_does_not_change_the_bits(small_study):
    other = sweep("panda", None, workers=1, **{**SMALL, "batch_size": 6})
    _same(small_study.table, other.table)
