"""The registry: one entry per controller and engine, and what each entry says is true."""

import dataclasses
import importlib
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink import registry
from afbdsc_nlink.control.batch import BatchController, batched
from afbdsc_nlink.control.registry import controller_class
from afbdsc_nlink.model.batch import BatchDynamics

ROOT = Path(__file__).resolve().parents[1]
NAMES = registry.controller_names()


def test_the_factories_are_the_entries_in_the_same_order():
    assert tuple(A.CONTROLLERS) == NAMES == tuple(registry.CONTROLLER_ENTRIES)
    assert NAMES == (
        "afbdsc",
        "bafc",
        "computed_torque",
        "pd_gravity",
        "slotine_li",
        "sliding_mode",
    )


@pytest.mark.parametrize("name", NAMES)
def test_each_entry_imports_a_controller_class_of_its_name(two_link, name):
    cls = controller_class(name)
    assert issubclass(cls, A.Controller) and cls.name == name
    assert registry.controller_entry(name).target.endswith(f":{cls.__name__}")
    assert A.make_controller(name, two_link).name == name


@pytest.mark.parametrize("name", NAMES)
def test_takes_gains_says_whether_gains_and_settings_are_accepted(two_link, name):
    gains, settings = A.AfbdscGains(k1=150.0), A.AfbdscSettings(robust="tanh")
    if registry.controller_entry(name).takes_gains:
        ctrl = A.make_controller(name, two_link, gains=gains, settings=settings)
        assert ctrl.gains == gains and ctrl.settings == settings
    else:
        with pytest.raises(A.InvalidInputError, match=f"not of '{name}'"):
            A.make_controller(name, two_link, gains=gains)
        with pytest.raises(A.InvalidInputError, match="gains and settings are options of"):
            A.make_controller(name, two_link, settings=settings)


@pytest.mark.parametrize("name", NAMES)
def test_the_entry_options_are_accepted_and_no_other(two_link, name):
    entry = registry.controller_entry(name)
    values: dict[str, object] = dict.fromkeys(entry.options, 50.0)
    if entry.gains is not None:  # its options are a gains dataclass's fields: flags are bools
        module, _, attribute = entry.gains.partition(":")
        gains = getattr(importlib.import_module(module), attribute)
        values.update({f.name: True for f in dataclasses.fields(gains) if f.type == "bool"})
    A.make_controller(name, two_link, **values)
    with pytest.raises(A.InvalidInputError, match=rf"{name} has no option\(s\) \['kq'\]"):
        A.make_controller(name, two_link, kq=1.0)


@pytest.mark.parametrize("name", NAMES)
def test_adaptive_says_whether_theta_norm_moves(two_link, name):
    ctrl = A.make_controller(name, two_link)
    ctrl.reset()
    ref = (np.array([0.3, 0.2]), np.zeros(2), np.zeros(2))
    for k in range(5):
        ctrl.step(k * ctrl.dt, np.zeros(2), np.zeros(2), ref)
    moved = ctrl.theta_norm() > 0.0
    assert moved == registry.controller_entry(name).adaptive


@pytest.mark.parametrize("name", [n for n in NAMES if registry.controller_entry(n).batched])
def test_a_batched_entry_has_a_batched_form(two_link, name):
    form = batched(A.make_controller(name, two_link), BatchDynamics(two_link))
    assert isinstance(form, BatchController) and form.name == name
    form.reset(3)
    tau = form.torque(0.0, np.zeros((3, 2)), np.zeros((3, 2)), np.full(2, 0.1), np.zeros(2),
                      np.zeros(2))  # fmt: skip
    assert tau.shape == (3, 2) and np.all(np.isfinite(tau))


@pytest.mark.parametrize(
    ("lookup", "typo", "suggestion"),
    [
        (registry.controller_entry, "afbsdc", "afbdsc"),
        (registry.controller_entry, "pd_gravty", "pd_gravity"),
        (registry.engine_entry, "mujuco", "mujoco"),
    ],
)
def test_a_mistyped_name_is_refused_with_the_choices_and_a_suggestion(lookup, typo, suggestion):
    with pytest.raises(A.InvalidInputError, match=f"did you mean '{suggestion}'") as info:
        lookup(typo)
    assert f"Unknown {'engine' if lookup is registry.engine_entry else 'controller'} " in str(
        info.value
    )
    assert "choose one of [" in str(info.value)


def test_make_controller_suggests_the_close_name(two_link):
    with pytest.raises(
        A.InvalidInputError, match="Unknown controller 'bafcc'.*did you mean 'bafc'"
    ):
        A.make_controller("bafcc", two_link)


def test_a_far_name_gets_the_choices_but_no_suggestion():
    with pytest.raises(A.InvalidInputError, match="choose one of") as info:
        registry.controller_entry("lqr")
    assert "did you mean" not in str(info.value)


def test_a_name_that_is_not_a_string_is_refused_with_its_type():
    with pytest.raises(A.InvalidInputError, match="must be a name \\(str\\).*got int 3"):
        registry.engine_entry(3)  # type: ignore[arg-type]


def test_the_engines_are_the_runs_engines_and_their_modules_exist():
    from afbdsc_nlink import runs

    assert runs.ENGINES == registry.engine_names() == ("pinocchio", "mujoco")
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")  # its extras
    for entry in registry.ENGINE_ENTRIES.values():
        assert importlib.util.find_spec(entry.module) is not None, entry.module
        if entry.extra is not None:
            assert f"\n{entry.extra} = [" in pyproject, entry.extra
    assert registry.engine_entry("pinocchio").extra is None


def test_the_tables_and_entries_are_read_only():
    with pytest.raises(TypeError):
        registry.CONTROLLER_ENTRIES["lqr"] = registry.CONTROLLER_ENTRIES["afbdsc"]  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        registry.controller_entry("afbdsc").takes_gains = False  # type: ignore[misc]


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"target": "afbdsc_nlink.control.afbdsc.AFBDSC"}, "target must be 'package.module:Class'"),
        ({"name": "my controller"}, "must be an identifier"),
        ({"options": ("dt",)}, "are not options"),
        ({"options": ["kp"]}, "options must be a tuple"),
    ],
)
def test_a_malformed_entry_is_refused(changes, words):
    with pytest.raises(A.InvalidInputError, match=words):
        dataclasses.replace(registry.controller_entry("pd_gravity"), **changes)


def test_the_package_exports_the_registry():
    names = {"ControllerEntry", "EngineEntry", "controller_entry", "controller_names",
             "engine_entry", "engine_names"}  # fmt: skip
    assert names <= set(A.__all__)
    for name in names:
        assert getattr(A, name) is getattr(registry, name)


def test_the_names_import_no_numpy():
    code = (
        "import sys; from afbdsc_nlink.registry import controller_names, engine_names;"
        "controller_names(), engine_names(); print('numpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_new_controller_with_a_batch_axis_runs_batched_with_no_more_code(two_link):
    class Damping(A.Controller):
        """τ = G0(q) − 5 q̇: a controller whose torque takes (n,) or (B, n) states."""

        name = "damping"
        batch_axis = True

        def __init__(self, model, dt=1e-3):
            self.model, self.n, self.dt = model, model.n, dt

        def reset(self):
            pass

        def torque(self, t, q, dq, q_d, dq_d, ddq_d):
            zero = np.zeros(q.shape)
            return self.model.inverse_dynamics(q, zero, zero) - 5.0 * dq

    one = Damping(two_link)
    form = batched(one, BatchDynamics(two_link))
    form.reset(2)
    q, dq = np.array([[0.1, 0.2], [0.3, -0.1]]), np.array([[0.5, 0.0], [0.0, -1.0]])
    tau = form.torque(0.0, q, dq, np.zeros(2), np.zeros(2), np.zeros(2))
    for i in range(2):
        assert np.array_equal(tau[i], one.torque(0.0, q[i], dq[i], None, None, None))
