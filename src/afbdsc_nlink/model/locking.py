"""Locking joints: the arm cut out of a bigger robot (``chain=``), mimic joints, where they lock.

``chain=(root_link, tip_link)`` keeps the moving joints on the path from the root link down
to the tip link and locks every other one (:func:`chain_locked_joints`); the root link is
then welded to the world at its placement in the locked configuration
(:func:`weld_chain_root`). Mimic joints are always locked (:func:`mimic_joints`). The
configuration at which joints lock is given as joint angles or as Pinocchio's configuration
(:func:`as_locked_q`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validate import vector
from ..errors import InvalidInputError, RobotLoadError
from .sources import default_chain
from .tree import UrdfTree, weld_root

__all__ = [
    "as_locked_q",
    "chain_hint",
    "chain_locked_joints",
    "checked_chain",
    "mimic_joints",
    "weld_chain_root",
]


def checked_chain(chain: object) -> tuple[str, str] | None:
    """``chain`` as ``(root_link, tip_link)``, None for None; anything else is refused."""
    if chain is None:
        return None
    if not (
        isinstance(chain, tuple | list)
        and len(chain) == 2
        and all(isinstance(c, str) for c in chain)
    ):
        raise InvalidInputError(
            f"chain must be (root_link, tip_link), two link names, got {chain!r}"
        )
    return (str(chain[0]), str(chain[1]))


def chain_locked_joints(
    cut: tuple[str, str], tree: UrdfTree, urdf: Path, lock: Sequence[str]
) -> list[str]:
    """The moving joints off the path of ``cut`` that are not in ``lock`` yet, in tree order.

    Raises
    ------
    InvalidInputError
        A link of ``cut`` is not in the URDF, or the root link is not above the tip.
    RobotLoadError
        The path holds a floating or planar joint (it would stay moving).
    """
    on_path = tree.path(cut[0], cut[1], urdf)
    _refuse_floating_on_path(cut, on_path, tree, urdf)
    path = set(on_path)
    return [j for j in tree.joints if tree.moving(j) and j not in path and j not in lock]


def mimic_joints(root: ET.Element) -> list[str]:
    """Names of the moving joints of a URDF that mimic another joint (they are locked)."""
    return [
        j.get("name", "?")
        for j in root.findall("joint")
        if j.find("mimic") is not None and j.get("type", "fixed") != "fixed"
    ]


def weld_chain_root(
    full_model: pin.Model, model: pin.Model, q_lock: np.ndarray, root_link: str
) -> pin.SE3:
    """Weld ``root_link`` to the world of ``model``: its placement in ``full_model`` at ``q_lock``.

    Returns
    -------
    pinocchio.SE3
        That placement (the fixed base, in the URDF's world).
    """
    full_data = full_model.createData()
    pin.framesForwardKinematics(full_model, full_data, q_lock)
    base = pin.SE3(full_data.oMf[full_model.getFrameId(root_link, pin.FrameType.BODY)])
    weld_root(model, base)
    return base


def as_locked_q(model: pin.Model, value: Sequence[float]) -> np.ndarray:
    """``locked_configuration`` as Pinocchio's ``(nq,)``: given as such, or as angles ``(nv,)``."""
    q = vector("locked_configuration", value, broadcast=False)
    if q.shape == (model.nq,):
        return _check_unit_parts(model, q)
    if q.shape == (model.nv,):
        out = pin.neutral(model)
        for i in range(1, model.njoints):
            joint = model.joints[i]
            if joint.nq == joint.nv:
                out[joint.idx_q : joint.idx_q + joint.nq] = q[joint.idx_v : joint.idx_v + joint.nv]
            elif joint.nq == 2 and joint.nv == 1:
                out[joint.idx_q : joint.idx_q + 2] = np.cos(q[joint.idx_v]), np.sin(q[joint.idx_v])
            elif np.any(q[joint.idx_v : joint.idx_v + joint.nv]):
                raise InvalidInputError(
                    f"locked_configuration: joint {model.names[i]!r} ({joint.shortname()}) "
                    "cannot be given as angles; give Pinocchio's configuration of shape "
                    f"({model.nq},)"
                )
        return out
    shapes = (
        f"({model.nv},) joint angles or ({model.nq},)" if model.nq != model.nv else f"({model.nq},)"
    )
    raise InvalidInputError(f"locked_configuration must have shape {shapes}, got {q.shape}")


def _refuse_floating_on_path(
    cut: tuple[str, str], path: list[str], tree: UrdfTree, urdf: Path
) -> None:
    """Refuse a chain whose own path holds a floating or planar joint (it would stay moving)."""
    bases = [j for j in path if tree.joints[j][0] in ("floating", "planar")]
    if bases:
        joint = bases[-1]
        jtype, parent, child = tree.joints[joint]
        raise RobotLoadError(
            f"URDF {urdf}: the path of chain={cut!r} contains {jtype} joint {joint!r} "
            f"(from {parent!r} to {child!r}); a chain keeps the joints on its path moving and "
            f"afbdsc-nlink controls revolute, continuous and prismatic joints: take a root "
            f"link below it, e.g. chain=({child!r}, {cut[1]!r})"
        )


#: Where the unit-norm parts of a joint's configuration are, by Pinocchio's short name:
#: (offset in the joint's ``nq`` entries, length, what it is). Continuous joints are the
#: ``RUB*`` ones (``(cos θ, sin θ)``).
_UNIT_PARTS = {
    "JointModelFreeFlyer": (3, 4, "quaternion (x, y, z, w)"),
    "JointModelSpherical": (0, 4, "quaternion (x, y, z, w)"),
    "JointModelPlanar": (2, 2, "(cos θ, sin θ) pair"),
}

_PAIR = (0, 2, "(cos θ, sin θ) pair")

_UNIT_EXAMPLE = {
    "quaternion (x, y, z, w)": "(0, 0, 0, 1) is no rotation",
    _PAIR[2]: "an angle θ is (cos θ, sin θ), (1, 0) at 0",
}

#: How far from 1 the norm of a ``(cos, sin)`` pair or a quaternion may be (decimal text
#: with 7 significant digits is within ~1e-7; a zero pair or quaternion is at 1).
_UNIT_NORM_TOL = 1e-6


def _check_unit_parts(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Refuse a ``(cos, sin)`` pair or quaternion of norm not ≈ 1 in a configuration ``(nq,)``.

    Pinocchio takes any such pair as given: a pair ``(0, 0)`` (``np.zeros(nq)``) or a zero
    quaternion gives a degenerate rotation and wrong locked inertias without any error.
    Accepted parts are normalised exactly.
    """
    out = np.array(q, dtype=float)
    for i in range(1, model.njoints):
        joint = model.joints[i]
        short = joint.shortname()
        if short.startswith("JointModelRUB"):
            part = _PAIR
        elif short in _UNIT_PARTS:
            part = _UNIT_PARTS[short]
        else:
            continue
        start = joint.idx_q + part[0]
        values = out[start : start + part[1]]
        norm = float(np.linalg.norm(values))
        if not abs(norm - 1.0) <= _UNIT_NORM_TOL:
            raise InvalidInputError(
                f"locked_configuration: joint {model.names[i]!r} ({short}) has the {part[2]} "
                f"{values.tolist()} (entries {start}..{start + part[1] - 1}) of norm {norm:.6g}; "
                f"expected norm 1 ({_UNIT_EXAMPLE[part[2]]}), or give joint angles of shape "
                f"({model.nv},)"
            )
        out[start : start + part[1]] = values / norm
    return out


def chain_hint(name: str, tree: UrdfTree, urdf: Path) -> str:
    """A suggested chain (ours, for robots we list) and the candidate links of a tree."""
    known = default_chain(name)
    example = f"; e.g. load_robot({name!r}, chain={known!r})" if known is not None else ""
    roots, tips = tree.candidates(urdf=urdf)
    return (
        f"{example}; candidate root links (where the tree branches): {roots}; candidate tip "
        f"links (ends of moving joints): {tips}"
    )
