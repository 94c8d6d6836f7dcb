"""Feasibility: τ*, the torque a perfect controller needs, inverts each plant's forward model."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model import Payload, ScaledModel
from afbdsc_nlink.sim.batch_plant import BatchPlant
from afbdsc_nlink.sim.feasibility import (
    effort_limits,
    required_effort,
    required_torques,
)
from afbdsc_nlink.sim.plant import PlantRows
from afbdsc_nlink.sim.uncertainty import PlantDraw

pytestmark = pytest.mark.filterwarnings("ignore::afbdsc_nlink.errors.TorqueLimitWarning")

CONTINUOUS = Path(__file__).parent / "data" / "continuous_arm.urdf"

#: |FD(q, q̇, τ*(q̈)) − q̈| <= TOL (1 + |q̈|): an RNEA-then-ABA round trip on Panda loses the
#: digits of M's condition number (~1e4 at random states) of 16; 1e-8 leaves a margin of
#: ~1e3 and fails on any term of the wrong sign or size (each is O(1) in q̈).
TOL = 1e-8

#: Every kind of arm a BatchPlant holds: the pool (scaled), payloads, and friction.
DRAWS = [
    PlantDraw(),
    PlantDraw(inertia_scale=1.7),
    PlantDraw(inertia_scale=1.3, payload=2.0),
    PlantDraw(payload=0.5, disturbance=0.8),
    PlantDraw(inertia_scale=0.8, disturbance=1.0, viscous_friction=0.4, coulomb_friction=0.3),
]


def _states(rng, rows, n):
    q, dq, ddq = (rng.uniform(-1.5, 1.5, (rows, n)) for _ in range(3))
    dq[0, 0] = 0.0  # sgn(0) = 0: the friction of a joint at rest, as the forward model has it
    return q, dq, ddq


def _assert_inverts(plant, rng, t=0.37):
    q, dq, ddq = _states(rng, plant.size, plant.n)
    tau = plant.required_torque(t, q, dq, ddq)
    back = plant.acceleration(t, q, dq, tau)
    assert np.all(np.abs(back - ddq) <= TOL * (1.0 + np.abs(ddq))), np.max(np.abs(back - ddq))


@pytest.mark.parametrize("level", ["acceleration", "torque"])
def test_required_torque_inverts_every_kind_of_batch_row(panda, rng, level):
    _assert_inverts(BatchPlant(panda, DRAWS, disturbance_level=level), rng)


@pytest.mark.parametrize("level", ["acceleration", "torque"])
def test_required_torque_inverts_a_true_model_of_its_own(panda, rng, level):
    truths = [panda.perturbed(1.3, Payload(1.0)), ScaledModel(panda, 0.4, -0.2), panda]
    draws = [PlantDraw(disturbance=0.7, viscous_friction=0.2)] * 3
    _assert_inverts(BatchPlant(panda, draws, truths=truths, disturbance_level=level), rng)


@pytest.mark.parametrize("level", ["acceleration", "torque"])
def test_required_torque_inverts_a_model_that_is_not_a_robot(rng, level):
    printed = A.PrintedTwoLink()
    draws = [PlantDraw(inertia_scale=1.4, disturbance=0.5), PlantDraw(coulomb_friction=0.5)]
    _assert_inverts(BatchPlant(printed, draws, disturbance_level=level), rng)


def test_required_torque_inverts_arms_with_continuous_joints(rng):
    arm = A.load_robot(CONTINUOUS)
    _assert_inverts(BatchPlant(arm, [PlantDraw(inertia_scale=1.2), PlantDraw(payload=1.0)]), rng)


def test_required_torque_inverts_per_joint_friction_and_a_disturbance_function(panda, rng):
    def bump(t):
        return np.linspace(-1.0, 1.0, 7) * np.cos(3.0 * t)

    friction = (np.linspace(0.1, 0.7, 7), np.linspace(0.5, 0.0, 7))
    plant = BatchPlant(panda, [PlantDraw(disturbance=1.0)], disturbance=bump, friction=friction)
    _assert_inverts(plant, rng)


def test_required_torque_inverts_the_rows_kept_after_a_drop(panda, rng):
    plant = BatchPlant(panda, DRAWS)
    plant.keep(np.array([1, 2, 4]))
    _assert_inverts(plant, rng)


def _assert_along_is_each(plant, rng):
    times = np.linspace(0.0, 1.0, 6)
    q, dq, ddq = _states(rng, times.size, plant.n)
    along = plant.required_torque_along(times, q, dq, ddq)
    for k, t in enumerate(times):
        same = (np.repeat(v[k : k + 1], plant.size, axis=0) for v in (q, dq, ddq))
        each = plant.required_torque(t, *same)
        # Along a trajectory a payload is RNEA0 + (m/c) P and M0 a s is a (M0 s): rounding.
        np.testing.assert_allclose(along[k], each, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("level", ["acceleration", "torque"])
def test_along_a_trajectory_is_required_torque_at_each_sample(panda, rng, level):
    _assert_along_is_each(BatchPlant(panda, DRAWS, disturbance_level=level), rng)


def test_along_a_trajectory_with_continuous_joints_and_true_models(panda, rng):
    arm = A.load_robot(CONTINUOUS)
    _assert_along_is_each(BatchPlant(arm, [PlantDraw(payload=1.0, disturbance=0.4)] * 2), rng)
    truths = [panda.perturbed(1.3, Payload(1.0)), None]
    draws = [PlantDraw(disturbance=0.7), PlantDraw(payload=0.5, disturbance=0.2)]
    _assert_along_is_each(BatchPlant(panda, draws, truths=truths), rng)


def test_mujoco_required_torque_inverts_its_own_forward_dynamics(ur5, rng):
    mujoco = pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    for level in ("acceleration", "torque"):
        plant = MujocoPlant(ur5, ur5.perturbed(1.2, Payload(1.0)), 0.6, level, damping=True,
                            armature=0.05)  # fmt: skip
        q, dq, ddq = (v[0] for v in _states(rng, 1, ur5.n))
        t = 0.41
        tau = plant.required_torque(t, q, dq, ddq)
        d = plant.disturbance(t)
        force = tau + (d if level == "torque" else ur5.mass_matrix(q) @ d)  # as step adds it
        data = mujoco.MjData(plant.model)
        data.qpos[plant.qpos_index], data.qvel[plant.dof_index] = q, dq
        data.qfrc_applied[plant.dof_index] = force
        mujoco.mj_forward(plant.model, data)
        back = data.qacc[plant.dof_index]
        assert np.all(np.abs(back - ddq) <= TOL * (1.0 + np.abs(ddq)))


def test_a_foreign_plant_without_inverse_dynamics_has_an_unknown_effort(two_link):
    class Foreign:
        n = 2
        state = np.zeros(4)

        def reset(self, q0, dq0): ...

        def step(self, t, tau, dt): ...

    ref = A.default_reference(two_link)
    ratio = required_effort(PlantRows([Foreign()]), ref, np.linspace(0, 1, 5), np.ones(2))
    assert ratio.shape == (1, 2) and np.all(np.isnan(ratio))


def test_a_nominal_plant_needs_the_nominal_inverse_dynamics(panda):
    ref = A.default_reference(panda)
    times = np.arange(11) * 0.1
    q, dq, ddq = ref.samples(times)
    tau = required_torques(BatchPlant(panda, [PlantDraw()]), times, q, dq, ddq)[:, 0]
    expected = np.array([panda.inverse_dynamics(*s) for s in zip(q, dq, ddq, strict=True)])
    np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12)


def test_the_limits_are_the_torque_limit_else_the_urdf_effort(panda):
    np.testing.assert_array_equal(effort_limits(np.full(7, 5.0), panda), np.full(7, 5.0))
    np.testing.assert_array_equal(effort_limits(None, panda), panda.effort_limit)
    assert effort_limits(None, object()) is None


def test_track_reports_the_required_effort_against_the_limits(panda):
    ref = A.default_reference(panda)
    free = A.track(panda, ref, 0.3, t_settle=0.1)
    clipped = A.track(panda, ref, 0.3, t_settle=0.1, torque_limit=np.full(7, 1.0))
    per_joint = np.array(free.metrics["required_effort_per_joint"])
    assert free.metrics["required_effort"] == np.max(per_joint)
    # The same τ*, measured against 1 N·m instead of the URDF's 87 and 12 N·m.
    np.testing.assert_allclose(
        np.array(clipped.metrics["required_effort_per_joint"]),
        per_joint * panda.effort_limit,
        rtol=1e-12,
    )


def test_without_effort_limits_the_required_effort_is_nan(two_link):
    arm = A.PrintedTwoLink()  # no effort limits: +inf
    res = A.track(arm, A.default_reference(arm), 0.2, t_settle=0.1)
    assert np.isnan(res.metrics["required_effort"])


def test_a_diverged_run_keeps_its_required_effort(two_link):
    ref = A.default_reference(two_link)
    healthy = A.track(two_link, ref, 0.3, t_settle=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(A.DivergenceError) as info:
            A.track(two_link, ref, 0.3, t_settle=0.1, controller="computed_torque",
                    controller_options={"kp": 1e9, "kd": 0.0})  # fmt: skip
    # τ* depends on the plant and q_d alone: the same as the run that did not diverge.
    assert info.value.result.run_metrics["required_effort"] == healthy.metrics["required_effort"]


# --- a study: the column, the summary over the feasible plants, the store, the figures ----
def _study(efforts, errors, diverged=None):
    """A hand-made study of one controller whose plants have these required efforts."""
    from afbdsc_nlink.study import Study

    pd = pytest.importorskip("pandas")
    count = len(efforts)
    table = pd.DataFrame({
        "run": np.arange(count), "controller": ["afbdsc"] * count,
        "inertia_scale": np.linspace(1.0, 2.0, count),
        "max_abs_error": np.asarray(errors, dtype=float),
        "required_effort": np.asarray(efforts, dtype=float),
        "diverged": np.zeros(count, bool) if diverged is None else np.asarray(diverged),
    })  # fmt: skip
    info = {"controllers": ["afbdsc"], "varied": ["inertia_scale"], "runs": count,
            "robot": "x", "duration": 2.0, "seed": 0}  # fmt: skip
    return Study(table, info)


def test_a_study_row_has_the_required_effort_of_track(panda):
    pytest.importorskip("pandas")
    from afbdsc_nlink.study import Uncertainty, sweep

    u = Uncertainty(inertia_scale=[1.0, 1.8], payload=[0.0, 2.5], disturbance=[0.0, 0.9],
                    viscous_friction=[0.0, 0.3])  # fmt: skip
    ref = A.default_reference(panda)
    study = sweep(panda, ref, 0.3, runs=2, uncertainty=u, workers=1, progress=False,
                  t_settle=0.1, controllers=["computed_torque"])  # fmt: skip
    fields = ("inertia_scale", "payload", "disturbance", "viscous_friction")
    for i, row in study.table.iterrows():
        plant = Uncertainty(**{f: float(row[f]) for f in fields})
        one = A.track(panda, ref, 0.3, uncertainty=plant, t_settle=0.1,
                      controller="computed_torque")  # fmt: skip
        assert one.metrics["required_effort"] == row["required_effort"], i


def test_the_summary_tells_the_feasible_plants_apart():
    # Two feasible plants, one tracked; two infeasible ones, both failed.
    study = _study([0.2, 0.5, 1.4, 2.0], [1e-3, 5e-2, 0.3, 0.4])
    row = study.summary(tolerance=1e-2).loc["afbdsc"]
    assert (row["runs"], row["feasible_runs"], row["unknown_runs"]) == (4, 2, 0)
    assert row["within_tolerance"] == 0.25 and row["within_tolerance_feasible"] == 0.5
    assert row["p95_feasible"] == 5e-2 and row["median_feasible"] == pytest.approx(2.55e-2)


def test_the_feasibility_threshold_is_a_parameter():
    study = _study([0.2, 0.5, 1.4, 2.0], [1e-3, 5e-2, 0.3, 0.4])
    assert study.summary(feasible=1.5).loc["afbdsc", "feasible_runs"] == 3
    assert study.summary(feasible=0.2).loc["afbdsc", "feasible_runs"] == 1  # at most: feasible


def test_a_diverged_feasible_plant_is_the_controllers_failure():
    study = _study([0.2, 0.5, 1.4], [1e-3, np.nan, np.nan], diverged=[False, True, True])
    row = study.summary().loc["afbdsc"]
    assert (row["diverged"], row["diverged_feasible"]) == (2, 1)
    assert np.isinf(row["p95_feasible"])


def test_without_effort_limits_every_plant_is_unknown_not_feasible():
    study = _study([np.nan] * 3, [1e-3, 2e-3, 3e-3])
    row = study.summary().loc["afbdsc"]
    assert (row["feasible_runs"], row["unknown_runs"]) == (0, 3)
    assert np.isnan(row["within_tolerance_feasible"]) and np.isnan(row["p95_feasible"])


def test_a_study_saved_without_the_column_is_unknown():
    study = _study([0.1, 0.2], [1e-3, 2e-3])
    study.table = study.table.drop(columns="required_effort")
    assert study.summary().loc["afbdsc", "unknown_runs"] == 2


@pytest.mark.parametrize("bad", [float("nan"), -0.1, "0.9", None, True, float("inf")])
def test_a_bad_feasibility_threshold_is_refused_by_name(bad):
    with pytest.raises(A.InvalidInputError, match="feasible must be a finite number >= 0"):
        _study([0.1], [1e-3]).summary(feasible=bad)


def test_the_robustness_figures_mark_infeasible_plants(tmp_path):
    from afbdsc_nlink.views.study import plot_error_distribution, plot_robustness_curve

    study = _study([0.2, 0.5, 1.4, 2.0, np.nan, 0.3], [1e-3, 5e-2, 0.3, 0.4, 2e-3, 4e-3])
    for plot in (plot_robustness_curve, plot_error_distribution):
        path = plot(study, tmp_path / f"{plot.__name__}.png")
        assert path.read_bytes()[:4] == b"\x89PNG"


def test_the_store_names_the_format_of_an_older_release(tmp_path):
    pytest.importorskip("pandas")
    import json

    from afbdsc_nlink.study import Uncertainty, sweep

    kwargs = {"runs": 2, "workers": 1, "progress": False, "t_settle": 0.1,
              "uncertainty": Uncertainty(inertia_scale=(1.0, 1.5))}  # fmt: skip
    store = tmp_path / "s"
    sweep("two_link", None, 0.2, store=store, **kwargs)
    marker = store / "study.json"
    saved = json.loads(marker.read_text())
    assert saved["format"] == 6  # the metric columns no longer name the window
    del saved["format"]  # what format 3 wrote: no format of its own
    marker.write_text(json.dumps(saved))
    with pytest.raises(A.InvalidInputError, match="store format 3"):
        sweep("two_link", None, 0.2, store=store, **kwargs)
