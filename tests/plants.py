"""A plant written from the Plant protocol alone, shared by the tests that drive one."""

import numpy as np


class EulerPlant:
    """The nominal arm by Euler steps: ``n`` and ``state`` plain attributes, steps counted.

    Parameters
    ----------
    model : NominalModel
        Its ``forward_dynamics`` is the arm.
    semi_implicit : bool
        ``q`` advanced with the new ``q̇`` (symplectic Euler) instead of the old one.
    """

    def __init__(self, model, semi_implicit=False):
        self.model = model
        self.n = model.n
        self.semi_implicit = semi_implicit
        self.steps = 0
        self.state = np.zeros(2 * model.n)

    def reset(self, q0, dq0):
        self.state = np.concatenate((q0, dq0))

    def step(self, t, tau, dt):
        n = self.n
        q, dq = self.state[:n], self.state[n:]
        ddq = self.model.forward_dynamics(q, dq, tau)
        new_dq = dq + dt * ddq
        self.state = np.concatenate((q + dt * (new_dq if self.semi_implicit else dq), new_dq))
        self.steps += 1
