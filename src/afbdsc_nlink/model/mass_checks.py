"""Refusing a model whose mass matrix ``M0`` is singular: a joint that moves no mass.

:func:`check_mass_matrix` tests ``M0`` at the neutral configuration and at a few seeded
random ones inside the limits; singular at every one, the model is refused with the joint
(or joints) that move no mass, the massless link it carries and the ``locked_joints`` or
``chain`` that would load it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import RobotLoadError
from .robot import Robot
from .tree import UrdfTree

__all__ = ["check_mass_matrix"]

#: Smallest eigenvalue of ``M0``, relative to its largest, below which the nominal mass matrix
#: is singular. A joint that moves no mass has an exactly zero row and column of ``M0`` (two
#: joints producing the same motion, a zero combination), i.e. an eigenvalue at the level of
#: rounding, ~1e-16 of the largest; real arms sit far above: the most ill-conditioned model
#: we ship, the 200-link generated chain, has 1e-7 at its neutral pose, UR5 and Panda ~1e-3.
#: 1e-10 is six orders above rounding and three below that chain.
_MASS_MATRIX_RTOL = 1e-10

#: ``M0`` is tested at the neutral configuration and at this many random ones inside the limits.
_N_RANDOM_CONFIGURATIONS = 3

#: Seed of those random configurations, so that a load is reproducible.
_CONFIGURATION_SEED = 20220225


def _configurations(robot: Robot) -> list[np.ndarray]:
    """Joint angles ``(n,)``: neutral and seeded random ones inside the limits (±π without)."""
    lower, upper = robot.lower, robot.upper
    finite = np.isfinite(lower) & np.isfinite(upper) & (upper >= lower)
    finite &= (upper - lower) < 1e6  # Pinocchio's "no limit" is ±max float
    lower = np.where(finite, lower, -np.pi)
    upper = np.where(finite, upper, np.pi)
    rng = np.random.default_rng(_CONFIGURATION_SEED)
    return [
        robot.angles(pin.neutral(robot.model)),
        *(rng.uniform(lower, upper) for _ in range(_N_RANDOM_CONFIGURATIONS)),
    ]


def check_mass_matrix(robot: Robot, urdf: Path, locked: Sequence[str], tree: UrdfTree) -> None:
    """Refuse a model whose ``M0`` is singular at every tested configuration.

    Singular everywhere means that some joint (or combination of joints) moves no mass: the
    forward dynamics ``M0⁻¹ (τ − h0)`` do not exist. A singularity at some tested
    configurations only (an idealised point mass on a joint axis at one pose) is a property
    of that pose, not of the model, and is accepted. A joint that moves no mass is named
    with the massless link it carries (e.g. a gripper finger without ``<inertial>``).
    """
    names = robot.joint_names
    small_diagonal = np.ones(robot.n, dtype=bool)
    ratios: list[float] = []
    matrices: list[np.ndarray] = []
    for q in _configurations(robot):
        mass = robot.mass_matrix(q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        if not np.all(np.isfinite(mass)):
            raise RobotLoadError(
                f"URDF {urdf}: the mass matrix M0 has non-finite entries at q = {q.round(3)}; "
                "expected finite masses, inertias and origins"
            )
        eig = np.linalg.eigvalsh(mass)
        scale = max(float(eig[-1]), 0.0)
        if scale > 0.0 and eig[0] > _MASS_MATRIX_RTOL * scale:
            return  # regular at this configuration: every joint moves some mass
        small_diagonal &= np.diag(mass) <= _MASS_MATRIX_RTOL * scale
        ratios.append(float(eig[0]) / scale if scale > 0.0 else 0.0)
        matrices.append(mass)
    chain_hint = ""
    if small_diagonal.any():
        culprits = [names[i] for i in np.flatnonzero(small_diagonal)]
        links = [tree.joints[j][2] for j in culprits if j in tree.joints]
        one = len(culprits) == 1
        what = f"joint {culprits[0]!r} moves" if one else f"joints {culprits} move"
        cause = (
            f"the link{'' if len(links) == 1 else 's'} {links[0] if len(links) == 1 else links!r}"
            f" {'it carries is' if one else 'they carry are'} massless: "
            f"{'its M0 diagonal entry is' if one else 'their M0 diagonal entries are'} ~0"
            if links
            else ("its M0 diagonal entry is ~0" if one else "their M0 diagonal entries are ~0")
        )
        expected = (
            "expected every moving joint to carry a link with mass > 0 and a proper inertia; "
            f"give {'it' if one else 'them'} one, or lock {'it' if one else 'them'}"
        )
        suggestion = culprits
        parent = tree.joints[culprits[0]][1] if culprits[0] in tree.joints else None
        if parent is not None and robot.chain is None:
            top = tree.root_link()
            if top is not None and top != parent:
                chain_hint = (
                    f", or keep the arm up to the link they hang from: chain=({top!r}, {parent!r})"
                )
    else:  # no zero diagonal: several joints produce the same motion
        null = np.abs(np.linalg.eigh(matrices[0])[1][:, 0])
        culprits = [names[i] for i in np.flatnonzero(null > 0.1 * null.max())]
        what = f"joints {culprits} together move"
        cause = "they produce the same motion"
        expected = "expected joints whose motions differ; lock one of them"
        suggestion = culprits[-1:]
    lock = [*locked, *suggestion]
    raise RobotLoadError(
        f"URDF {urdf}: {what} no mass ({cause}): the mass matrix M0 is singular at the neutral "
        f"configuration and at {_N_RANDOM_CONFIGURATIONS} random ones inside the limits "
        f"(smallest/largest eigenvalue {max(ratios):.2g} <= {_MASS_MATRIX_RTOL:g}); {expected}: "
        f"load_robot(..., locked_joints={lock!r}){chain_hint}"
    )
