"""Wrong types where numbers or functions are expected: refused, naming the parameter.

Strings, None, booleans and complex numbers are refused where a number is expected (``True``
is not a duration); numpy scalars are accepted. A user function of the wrong arity, or one
that returns strings or complex values, is named as the culprit.
"""

import numpy as np
import pytest

import afbdsc_nlink as A

REF2 = A.SineReference([0.3, 0.5], 1.0)


def track(r, **kw):
    return A.track(r, kw.pop("ref", REF2), kw.pop("duration", 0.05), **kw)


# (id, function of the two-link robot, the parameter the message must name)
CASES = [
    ("duration-str", lambda r: track(r, duration="1.0"), "duration"),
    ("duration-bool", lambda r: track(r, duration=True), "duration"),
    ("duration-none", lambda r: track(r, duration=None), "duration"),
    ("duration-complex", lambda r: track(r, duration=1 + 0j), "duration"),
    ("dt-str", lambda r: track(r, dt="0.001"), "control period dt"),
    ("dt-bool", lambda r: track(r, dt=True), "control period dt"),
    ("plant-dt-str", lambda r: track(r, plant_dt="1e-4"), "plant_dt"),
    ("plant-dt-bool", lambda r: track(r, plant_dt=True), "plant_dt"),
    ("model-error-str", lambda r: track(r, model_error="0.2"), "model_error"),
    ("model-error-bool", lambda r: track(r, model_error=True), "model_error"),
    ("model-error-complex", lambda r: track(r, model_error=0.2j), "model_error"),
    ("model-error-pair-str", lambda r: track(r, model_error=(0.2, "x")), "model_error[1]"),
    ("disturbance-str", lambda r: track(r, disturbance="0.5"), "disturbance"),
    ("disturbance-bool", lambda r: track(r, disturbance=True), "disturbance"),
    ("disturbance-complex", lambda r: track(r, disturbance=0.5j), "disturbance"),
    ("log-every-float", lambda r: track(r, log_every=2.0), "log_every"),
    ("log-every-bool", lambda r: track(r, log_every=True), "log_every"),
    ("q0-str", lambda r: track(r, q0="0,0"), "q0"),
    ("q0-complex", lambda r: track(r, q0=[0j, 0j]), "q0"),
    ("q0-none-entries", lambda r: track(r, q0=[None, 0.0]), "q0"),
    ("dq0-bool", lambda r: track(r, dq0=True), "dq0"),
    ("torque-limit-str", lambda r: track(r, torque_limit="50"), "torque_limit"),
    ("torque-limit-bool", lambda r: track(r, torque_limit=True), "torque_limit"),
    ("gain-str", lambda r: A.AfbdscGains(k1="100"), "k1"),
    ("gain-bool", lambda r: A.AfbdscGains(k2=True), "k2"),
    ("gain-none", lambda r: A.AfbdscGains(tau_f=None), "tau_f"),
    ("gain-complex", lambda r: A.AfbdscGains(gamma1=0.01j), "gamma1"),
    ("epsilon-str", lambda r: A.AfbdscSettings(epsilon="0.1"), "epsilon"),
    ("epsilon-bool", lambda r: A.AfbdscSettings(epsilon=True), "epsilon"),
    ("leakage-none", lambda r: A.AfbdscSettings(leakage=None), "leakage"),
    ("theta-max-str", lambda r: A.AfbdscSettings(theta_max="5"), "theta_max"),
    ("structure-int", lambda r: A.AfbdscSettings(structure=2), "structure"),
    ("robust-none", lambda r: A.AfbdscSettings(robust=None), "robust"),
    ("sine-amplitude-str", lambda r: A.SineReference("0.3"), "amplitude"),
    ("sine-frequency-bool", lambda r: A.SineReference(0.3, True, n=2), "frequency"),
    ("payload-mass-str", lambda r: A.Payload("2"), "Payload mass"),
    ("payload-mass-bool", lambda r: A.Payload(True), "Payload mass"),
    ("inertia-scale-str", lambda r: r.perturbed("1.3"), "inertia_scale"),
    ("inertia-scale-bool", lambda r: r.perturbed(True), "inertia_scale"),
    ("gravity-str", lambda r: A.load_robot("two_link", gravity="9.81"), "gravity"),
    ("gravity-bool", lambda r: A.load_robot("two_link", gravity=True), "gravity"),
    ("disturbance-amp-str", lambda r: A.SineDisturbance("0.5", n=2), "disturbance amplitude"),
    ("disturbance-freq-str", lambda r: A.SineDisturbance(0.5, "2", n=2), "frequency"),
    ("ct-kp-str", lambda r: A.ComputedTorque(r, kp="100"), "kp"),
    ("ct-dt-bool", lambda r: A.ComputedTorque(r, dt=True), "control period dt"),
    ("afbdsc-dt-str", lambda r: A.AFBDSC(r, dt="0.001"), "control period dt"),
    ("controller-int", lambda r: track(r, controller=3), "controller"),
    ("universe-ranges-str", lambda r: A.Universe.from_ranges("a", "b"), "lower"),
    # user functions
    ("q-d-arity", lambda r: track(r, ref=lambda: [0.0, 0.0]), "q_d"),
    ("q-d-strings", lambda r: track(r, ref=lambda t: ["0", "0"]), "q_d"),
    ("q-d-complex", lambda r: track(r, ref=lambda t: [0j, 0j]), "q_d"),
    ("disturbance-arity", lambda r: track(r, disturbance=lambda: [0.0, 0.0]), "disturbance"),
    ("disturbance-strings", lambda r: track(r, disturbance=lambda t: ["a", "b"]), "disturbance"),
    ("disturbance-complex", lambda r: track(r, disturbance=lambda t: [0j, 0j]), "disturbance"),
    ("progress-arity", lambda r: track(r, progress=lambda: None), "progress"),
    ("progress-not-callable", lambda r: track(r, progress=3), "progress"),
]


@pytest.mark.parametrize(("call", "culprit"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_wrong_type_is_refused_naming_the_parameter(call, culprit, two_link):
    with pytest.raises(A.InvalidInputError) as info:
        call(two_link)
    assert isinstance(info.value, ValueError)
    assert culprit in str(info.value), str(info.value)


NUMPY_SCALARS = [
    ("duration", dict(duration=np.float32(0.05))),
    ("dt", dict(dt=np.float64(1e-3))),
    ("model_error", dict(model_error=np.float32(0.2))),
    ("disturbance", dict(disturbance=np.float64(0.5))),
    ("log_every", dict(log_every=np.int64(2))),
    ("plant_dt", dict(plant_dt=np.float64(5e-4))),
]


@pytest.mark.parametrize(("name", "kw"), NUMPY_SCALARS, ids=[c[0] for c in NUMPY_SCALARS])
def test_numpy_scalars_are_accepted(name, kw, two_link):
    assert track(two_link, **kw).t.size > 1


def test_numpy_scalar_gains_are_accepted(two_link):
    gains = A.AfbdscGains(k1=np.float32(100), k2=np.int64(25))
    assert gains.k1 == 100.0 and gains.k2 == 25.0
