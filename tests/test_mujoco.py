"""MuJoCo as the plant: the same arm as Pinocchio's, the same runs, and what differs."""

import pickle
import re
import sys

import numpy as np
import pinocchio as pin
import pytest

import afbdsc_nlink as A

mujoco = pytest.importorskip("mujoco")
from afbdsc_nlink.sim.mujoco_plant import MujocoPlant, mujoco_urdf  # noqa: E402


def _max_error(result):
    return max(result.metrics["max_abs_error"])


def _arrays(plant, q, dq):
    """MuJoCo's M(q) and h(q, q̇) in our joint order, straight from its model and data."""
    model = plant.model
    data = mujoco.MjData(model)
    data.qpos[plant.qpos_index] = q
    data.qvel[plant.dof_index] = dq
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    idx = plant.dof_index
    return full[np.ix_(idx, idx)], data.qfrc_bias[idx].copy(), data


def _random_q(robot, rng, k=3):
    lower = np.maximum(robot.lower, -np.pi)
    upper = np.minimum(robot.upper, np.pi)
    return [rng.uniform(lower, upper) for _ in range(k)]


#: A smooth robust term and q̈_d for φ̂²: the loop does not amplify rounding.
SMOOTH_REFERENCE = A.AfbdscSettings(robust="tanh", acceleration="reference")


# --- (a), (b): the same runs --------------------------------------------------------------
def test_computed_torque_on_ur5_is_the_same_trajectory_on_both_engines(ur5):
    ref = A.default_reference(ur5)
    mj = A.track(ur5, ref, 2.0, controller="computed_torque", engine="mujoco")
    pn = A.track(ur5, ref, 2.0, controller="computed_torque")
    assert mj.info["engine"] == "mujoco" and pn.info["engine"] == "pinocchio"
    assert np.max(np.abs(mj.q - pn.q)) < 1e-8  # measured: 8e-17 rad
    assert np.max(np.abs(mj.dq - pn.dq)) < 1e-8


@pytest.mark.parametrize("controller", ["afbdsc", "computed_torque"])
def test_a_heavier_ur5_gives_the_same_errors_on_both_engines(ur5, controller):
    true = ur5.perturbed(1.3)
    ref = A.default_reference(ur5)
    # The finite-difference q̈ that φ̂² sees multiplies every rounding difference by 1/dt per
    # sample (docs/method.md): two engines agree only to ~10 % with it, to the bit without.
    kw = {"settings": SMOOTH_REFERENCE} if controller == "afbdsc" else {}
    mj = A.track(ur5, ref, 3.0, controller=controller, model_error=true, engine="mujoco", **kw)
    pn = A.track(ur5, ref, 3.0, controller=controller, model_error=true, **kw)
    assert _max_error(mj) == pytest.approx(_max_error(pn), rel=1e-9)  # measured: equal


def test_uniform_scaling_is_the_scaled_arm(ur5):
    ref = A.default_reference(ur5)
    kw = dict(controller="computed_torque", model_error=(0.2, 0.2))
    mj = A.track(ur5, ref, 0.5, engine="mujoco", **kw)
    pn = A.track(ur5, ref, 0.5, **kw)
    assert np.max(np.abs(mj.q - pn.q)) < 1e-12


def test_the_disturbance_is_held_over_the_step(ur5):
    """The one real difference: MuJoCo holds qfrc_applied, so d is held at its value at t."""
    sine = A.SineDisturbance(0.5, 2.0, n=ur5.n)

    class HeldPlant(A.UncertainPlant):
        def step(self, t, tau, dt):
            f = self.nominal.mass_matrix(self.state[: self.n]) @ sine(t)
            super().step(t, tau + f, dt)  # a plant without disturbance: f held over the step

    ref = A.default_reference(ur5)
    mj = A.track(ur5, ref, 1.0, controller="computed_torque", disturbance=0.5, engine="mujoco")
    held = A.track(ur5, ref, 1.0, controller="computed_torque", plant=HeldPlant(ur5))
    stages = A.track(ur5, ref, 1.0, controller="computed_torque", disturbance=0.5)
    assert np.max(np.abs(mj.q - held.q)) < 1e-12
    assert 1e-8 < np.max(np.abs(mj.q - stages.q)) < 1e-4  # measured: 4.1e-6 rad


# --- (c): the same arm ----------------------------------------------------------------------
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_gravity_mass_matrix_axes_and_limits_match_pinocchio(name, request, rng):
    robot = request.getfixturevalue(name)
    plant = MujocoPlant(robot)
    model = plant.model
    names = [model.joint(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)).name
             for j in robot.joint_names]  # fmt: skip
    assert names == robot.joint_names
    order = sorted(range(robot.n), key=lambda i: plant.dof_index[i])
    assert [robot.joint_names[i] for i in order] == [model.joint(j).name for j in range(model.njnt)]
    jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.joint_names]
    np.testing.assert_allclose(model.jnt_range[jids, 0], robot.lower, atol=1e-12)
    np.testing.assert_allclose(model.jnt_range[jids, 1], robot.upper, atol=1e-12)
    np.testing.assert_array_equal(model.opt.gravity, robot.gravity)
    data = robot.model.createData()
    for q in _random_q(robot, rng):
        mass, gravity, mj = _arrays(plant, q, np.zeros(robot.n))
        np.testing.assert_allclose(gravity, robot.gravity_torque(q), rtol=0, atol=1e-9)
        np.testing.assert_allclose(mass, robot.mass_matrix(q), rtol=0, atol=1e-9)
        jac = pin.computeJointJacobians(robot.model, data, q)
        for i, j in enumerate(jids):  # every joint revolute: its world axis and anchor
            np.testing.assert_allclose(mj.xaxis[j], jac[3:, i], atol=1e-12)
            np.testing.assert_allclose(mj.xanchor[j], data.oMi[i + 1].translation, atol=1e-12)
    assert not model.dof_damping.any() and not model.dof_frictionloss.any()
    assert not model.dof_armature.any()


@pytest.mark.parametrize(
    ("name", "locked", "config"),
    [
        ("ur5", {"elbow_joint": 0.9, "wrist_3_joint": 0.7}, [0.1, -0.4, 0.9, 0.3, -0.2, 0.7]),
        ("panda", {"panda_joint7": 0.8, "panda_finger_joint1": 0.03, "panda_finger_joint2": 0.02},
         [0, 0, 0, -1.0, 0, 1.0, 0.8, 0.03, 0.02]),
    ],
)  # fmt: skip
def test_joints_locked_away_from_zero_are_baked_into_the_origin(name, locked, config, rng):
    robot = A.load_robot(name, locked_joints=list(locked), locked_configuration=config)
    true = robot.perturbed(1.2)
    assert robot.locked_positions == true.locked_positions == locked  # perturbed keeps them
    for plant, arm in ((MujocoPlant(robot), robot), (MujocoPlant(robot, true), true)):
        assert plant.model.njnt == robot.n
        for q in _random_q(robot, rng, 2):
            mass, gravity, _ = _arrays(plant, q, np.zeros(robot.n))
            np.testing.assert_allclose(gravity, arm.gravity_torque(q), rtol=0, atol=1e-9)
            np.testing.assert_allclose(mass, arm.mass_matrix(q), rtol=0, atol=1e-9)


def test_a_payload_is_combined_exactly_into_the_flange_body(panda, rng):
    true = panda.perturbed(1.3, A.Payload(2.0, offset=(0.05, -0.02, 0.1)))
    plant = MujocoPlant(panda, true)
    for q in _random_q(panda, rng, 2):
        dq = rng.uniform(-1.0, 1.0, panda.n)
        mass, bias, _ = _arrays(plant, q, dq)
        np.testing.assert_allclose(mass, true.mass_matrix(q), rtol=0, atol=1e-9)
        np.testing.assert_allclose(bias, true.nonlinear_effects(q, dq), rtol=0, atol=1e-9)


def test_the_paper_arm_with_point_masses_compiles(two_link):
    plant = MujocoPlant(two_link, 0.2)
    q = np.array([0.3, -0.5])
    mass, gravity, _ = _arrays(plant, q, np.zeros(2))
    np.testing.assert_allclose(mass, 1.2 * two_link.mass_matrix(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(gravity, 1.2 * two_link.gravity_torque(q), rtol=0, atol=1e-12)


def test_the_compiled_urdf_has_no_geometry_and_fixed_locked_joints(panda):
    text = mujoco_urdf(panda)
    assert "<visual" not in text and "<collision" not in text
    assert re.search(r'name="panda_finger_joint1" type="fixed"', text)
    assert 'fusestatic="true"' in text and 'balanceinertia="false"' in text
    assert MujocoPlant(panda).model.ngeom == 0
    shaped = MujocoPlant(panda, keep_geometry=True)  # collision meshes: package:// resolved
    assert shaped.model.ngeom > 0
    q = np.linspace(-0.5, 0.5, panda.n)
    np.testing.assert_allclose(shaped.mass_matrix(q), panda.mass_matrix(q), rtol=0, atol=1e-12)


# --- (d): what a physical arm cannot be --------------------------------------------------------
def test_different_errors_of_m_and_h_are_refused(ur5):
    with pytest.raises(A.InvalidInputError, match=r"\(δM, δh\) = \(0.2, 0.1\).*engine='pinocchio'"):
        MujocoPlant(ur5, (0.2, 0.1))
    with pytest.raises(A.InvalidInputError, match="δM"):
        A.track(ur5, A.default_reference(ur5), 0.1, model_error=(0.2, 0.1), engine="mujoco")


def test_bad_inputs_are_named(ur5, two_link):
    with pytest.raises(A.InvalidInputError, match="engine must be one of"):
        A.RunSpec(ur5, engine="bullet")
    with pytest.raises(A.InvalidInputError, match="either plant= or engine='mujoco'"):
        A.RunSpec(ur5, plant=MujocoPlant(ur5), engine="mujoco")
    with pytest.raises(A.InvalidInputError, match="needs a Robot"):
        A.track(A.ScaledModel(two_link, 0.1, 0.1), [0.0, 0.0], 0.1, engine="mujoco")
    with pytest.raises(A.InvalidInputError, match="a Robot loaded from a URDF"):
        MujocoPlant(ur5, A.ScaledModel(ur5, 0.1, 0.1))
    with pytest.raises(A.InvalidInputError, match="joints"):
        MujocoPlant(ur5, two_link)
    with pytest.raises(A.InvalidInputError, match="armature must be >= 0"):
        MujocoPlant(ur5, armature=-1.0)
    with pytest.raises(A.InvalidInputError, match=r"shape \(6,\)"):
        MujocoPlant(ur5, disturbance=lambda t: np.zeros(2))


def test_a_diverging_arm_is_reported_not_reset(ur5):
    spec = A.RunSpec(ur5, A.default_reference(ur5), 1.0, controller="computed_torque",
                     controller_options={"kp": 1e7, "kd": 0.0}, engine="mujoco")  # fmt: skip
    with pytest.raises(A.DivergenceError) as exc:
        A.run(spec)
    assert 0.0 < exc.value.time < 0.1


def test_without_mujoco_the_extra_is_named(ur5, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` fail
    for name in (
        "afbdsc_nlink.sim.mujoco_build",
        "afbdsc_nlink.sim.mujoco_plant",
        "afbdsc_nlink.sim.mujoco_engine",
    ):
        monkeypatch.delitem(sys.modules, name, raising=False)  # imported again, without it
    with pytest.raises(A.MissingExtraError, match=re.escape('pip install "afbdsc-nlink[mujoco]"')):
        A.track(ur5, A.default_reference(ur5), 0.01, engine="mujoco")


# --- (e): pickling ------------------------------------------------------------------------------
def test_a_pickled_plant_steps_on_identically_mid_run(panda):
    plant = MujocoPlant(panda, panda.perturbed(1.3, A.Payload(2.0)), disturbance=0.5,
                        damping=True, armature=0.05)  # fmt: skip
    ref = A.default_reference(panda)
    q, dq, _ = (part[0] for part in ref.samples(np.array([0.0])))
    plant.reset(q, dq)
    tau = panda.gravity_torque(q)
    for k in range(200):
        plant.step(k * 1e-3, tau, 1e-3)
    copy = pickle.loads(pickle.dumps(plant))
    assert np.array_equal(copy.state, plant.state)
    for k in range(200, 400):
        plant.step(k * 1e-3, tau, 1e-3)
        copy.step(k * 1e-3, tau, 1e-3)
    assert np.array_equal(copy.state, plant.state)
    assert np.array_equal(copy.model.dof_armature, plant.model.dof_armature)


def test_a_run_spec_with_the_mujoco_engine_pickles(ur5):
    spec = A.RunSpec(ur5, A.default_reference(ur5), 0.2, model_error=0.1, engine="mujoco")
    again = pickle.loads(pickle.dumps(spec))
    assert np.array_equal(A.run(spec).q, A.run(again).q)


# --- (f): the options -----------------------------------------------------------------------------
def _open_loop(plant, robot, steps=300):
    q = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.5])
    plant.reset(q, np.full(robot.n, 0.5))
    tau = robot.gravity_torque(q)
    for k in range(steps):
        plant.step(k * 1e-3, tau, 1e-3)
    return plant.state


def test_damping_and_armature_are_off_by_default_and_change_the_motion(panda):
    plain = MujocoPlant(panda)
    assert not plain.model.dof_damping.any() and not plain.model.dof_armature.any()
    damped = MujocoPlant(panda, damping=True)
    np.testing.assert_allclose(damped.model.dof_damping, 0.003)  # panda.urdf <dynamics damping>
    heavy = MujocoPlant(panda, armature=0.1)
    np.testing.assert_allclose(heavy.model.dof_armature, 0.1)
    free = _open_loop(plain, panda)
    ours = A.UncertainPlant(panda)
    assert np.max(np.abs(free - _open_loop(ours, panda))) < 1e-10  # off: the rigid arm
    assert np.max(np.abs(_open_loop(damped, panda) - free)) > 1e-6
    assert np.max(np.abs(_open_loop(heavy, panda) - free)) > 1e-4


def test_friction_and_torque_limits(tmp_path, two_link):
    text = two_link.urdf_path.read_text(encoding="utf-8")
    text = text.replace("</joint>", '<dynamics damping="0" friction="0.5"/></joint>')
    path = tmp_path / "two_link_friction.urdf"
    path.write_text(text, encoding="utf-8")
    robot = A.load_robot(path)
    rubbing = MujocoPlant(robot, friction=True)
    np.testing.assert_allclose(rubbing.model.dof_frictionloss, 0.5)
    assert not MujocoPlant(robot).model.dof_frictionloss.any()
    q = np.array([0.0, 0.0])
    tau = robot.gravity_torque(q)
    still = [MujocoPlant(robot, friction=f) for f in (False, True)]
    for p in still:
        p.reset(q, np.array([1.0, 0.0]))
        for k in range(200):
            p.step(k * 1e-3, tau, 1e-3)
    # 0.5 N·m of dry friction on ~2.1 kg·m² slows joint 1 by ~0.047 rad/s in 0.2 s
    assert abs(still[1].state[2]) < abs(still[0].state[2]) - 0.03
    limited = MujocoPlant(two_link, torque_limits=True)
    clipped = MujocoPlant(two_link)
    for p, torque in ((limited, np.array([1e4, -1e4])), (clipped, np.array([200.0, -100.0]))):
        p.reset(q, np.zeros(2))
        p.step(0.0, torque, 1e-3)
    assert np.array_equal(limited.state, clipped.state)  # two_link.urdf: effort 200, 100 N·m


def test_a_compiled_arm_that_is_not_pinocchios_is_refused(monkeypatch):
    import afbdsc_nlink.sim.mujoco_model as mm

    robot = A.load_robot("ur5", locked_joints=["elbow_joint"],
                         locked_configuration=[0, 0, 0.9, 0, 0, 0])  # fmt: skip
    bake = mm._bake_locked
    monkeypatch.setattr(mm, "_bake_locked", lambda joint, position, urdf: bake(joint, 0.0, urdf))
    with pytest.raises(A.RobotLoadError, match=r"another arm than Pinocchio's.*M\(q\) differs"):
        MujocoPlant(robot)


def test_the_track_command_runs_on_mujoco(tmp_path):
    from afbdsc_nlink.cli import main

    out = tmp_path / "out"
    rc = main(["track", "--robot", "two_link", "--engine", "mujoco", "--duration", "1.1",
               "--controller", "computed_torque", "--out", str(out)])  # fmt: skip
    assert rc == 0
    result = A.TrackingResult.load(out / "result_computed_torque.npz")
    assert result.info["engine"] == "mujoco"
    assert max(result.metrics["max_abs_error"]) < 2e-3


def test_mujoco_compiles_limits_0_0_without_its_warning(capfd):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant, mujoco_urdf

    robot = A.load_robot("double_pendulum")
    capfd.readouterr()
    MujocoPlant(robot)
    out, err = capfd.readouterr()
    assert "equal lower and upper" not in out + err
    assert 'lower="0' not in mujoco_urdf(robot)


def test_pr2_with_mujoco_is_refused_for_an_off_chain_links_inertia(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT where it runs

    robot = next(i for i in A.list_robots() if i.name == "pr2").load()
    with pytest.raises(A.RobotLoadError, match=r"(?s)A \+ B >= C.*sensor_mount_link"):
        MujocoPlant(robot)
