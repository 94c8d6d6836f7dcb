"""The paper's two-link arm (Table 1) in closed form: as printed, and as physics has it.

The printed ``M0`` is that of point masses ``m1``, ``m2`` at the link tips and is right. The
printed ``h0`` is not (erratum E3, ``docs/errata.md``): its Coriolis term on joint 1 has
``q̇2 (q̇1 + q̇2)`` where ``q̇2 (2 q̇1 + q̇2)`` belongs, and its gravity is
``(m1 + m2) g cos q2`` on joint 1 and none on joint 2. :class:`PrintedTwoLink` keeps the
printed terms (to reproduce the paper's numbers); :func:`physical_h0` gives what Pinocchio
computes on ``robots/two_link.urdf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "TABLE1",
    "PrintedTwoLink",
    "TwoLinkParameters",
    "physical_h0",
    "printed_h0",
    "printed_m0",
]


@dataclass(frozen=True)
class TwoLinkParameters:
    """Table 1 of the paper: link lengths [m], tip masses [kg] and gravity [m/s²]."""

    l1: float = 1.0
    l2: float = 0.5
    m1: float = 1.0
    m2: float = 0.5
    g: float = 9.8


#: The paper's Table 1 values.
TABLE1 = TwoLinkParameters()


def printed_m0(q: np.ndarray, p: TwoLinkParameters = TABLE1) -> np.ndarray:
    """``M0(q)`` exactly as printed in Section IV (right for point masses), ``(2, 2)``."""
    c2 = math.cos(q[1])
    m22 = p.m2 * p.l2**2
    m12 = m22 + p.m2 * p.l1 * p.l2 * c2
    m11 = (p.m1 + p.m2) * p.l1**2 + m22 + 2.0 * p.m2 * p.l1 * p.l2 * c2
    return np.array([[m11, m12], [m12, m22]])


def printed_h0(q: np.ndarray, dq: np.ndarray, p: TwoLinkParameters = TABLE1) -> np.ndarray:
    """``h0(q, q̇)`` exactly as printed in Section IV, ``(2,)`` [N·m].

    Not the dynamics of the Table 1 arm (erratum E3, ``docs/errata.md``); kept to reproduce
    the paper's numbers.
    """
    s2 = math.sin(q[1])
    h1 = -p.m2 * p.l1 * p.l2 * s2 * dq[1] * (dq[0] + dq[1]) + (p.m1 + p.m2) * math.cos(q[1]) * p.g
    h2 = p.m2 * p.l1 * p.l2 * s2 * dq[0] ** 2
    return np.array([h1, h2])


def physical_h0(q: np.ndarray, dq: np.ndarray, p: TwoLinkParameters = TABLE1) -> np.ndarray:
    """``h0(q, q̇)`` of point masses at the tips in a vertical plane, q from the horizontal.

    Erratum E3: the printed model has ``q̇2 (q̇1 + q̇2)`` and ``(m1+m2) g cos q2`` instead.
    """
    s2 = math.sin(q[1])
    c1 = math.cos(q[0])
    c12 = math.cos(q[0] + q[1])
    g2 = p.m2 * p.g * p.l2 * c12
    h1 = (
        -p.m2 * p.l1 * p.l2 * s2 * dq[1] * (2.0 * dq[0] + dq[1])
        + (p.m1 + p.m2) * p.g * p.l1 * c1
        + g2
    )
    h2 = p.m2 * p.l1 * p.l2 * s2 * dq[0] ** 2 + g2
    return np.array([h1, h2])


class PrintedTwoLink:
    """The two-link model exactly as printed in the paper, as a :class:`NominalModel`.

    ``M0`` as printed (correct), ``h0`` as printed (not physical, see E3). Used as both the
    nominal model and, scaled by ``1 + δ``, the true plant of the ``printed`` reproduction.
    """

    name = "two_link_printed"
    n = 2

    def __init__(self, params: TwoLinkParameters = TABLE1) -> None:
        self.params = params

    @property
    def joint_names(self) -> list[str]:
        """``["joint1", "joint2"]``, as in the Table 1 URDF."""
        return ["joint1", "joint2"]

    @property
    def lower(self) -> np.ndarray:
        """No position limits (the paper gives none): ``-inf``."""
        return np.full(2, -np.inf)

    @property
    def upper(self) -> np.ndarray:
        """No position limits: ``+inf``."""
        return np.full(2, np.inf)

    @property
    def velocity_limit(self) -> np.ndarray:
        """No velocity limits: ``+inf``."""
        return np.full(2, np.inf)

    @property
    def effort_limit(self) -> np.ndarray:
        """No effort limits: ``+inf``."""
        return np.full(2, np.inf)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Printed ``M0(q)``, ``(2, 2)`` [kg·m²]."""
        return printed_m0(q, self.params)

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Printed ``h0(q, q̇)``, ``(2,)`` [N·m]."""
        return printed_h0(q, dq, self.params)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Printed ``h0(q, 0)``, ``(2,)`` [N·m]."""
        return printed_h0(q, np.zeros(2), self.params)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0 q̈ + h0`` with the printed terms, ``(2,)`` [N·m]."""
        return printed_m0(q, self.params) @ ddq + printed_h0(q, dq, self.params)

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``M0⁻¹ (τ − h0)`` with the printed terms (2×2 solve by Cramer's rule), ``(2,)``."""
        M = printed_m0(q, self.params)
        r = tau - printed_h0(q, dq, self.params)
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        return np.array(
            [(M[1, 1] * r[0] - M[0, 1] * r[1]) / det, (M[0, 0] * r[1] - M[1, 0] * r[0]) / det]
        )

    def __repr__(self) -> str:
        return "PrintedTwoLink(n=2)"
