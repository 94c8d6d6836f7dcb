"""Building MuJoCo's model of a robot: compiling its URDF, mapping its joints, its inertias.

The pieces of :class:`~afbdsc_nlink.sim.mujoco_plant.MujocoPlant` that turn Pinocchio's robot
into MuJoCo's compiled arm: :func:`compile_model`, :func:`map_joints` (our joint order to
MuJoCo's indices, refusing what is not one hinge or slide per body), :func:`degenerate` and
:func:`principal` (a Pinocchio inertia as MuJoCo's principal axes). Importing it imports
``mujoco`` (the ``mujoco`` extra); without it the import raises
:class:`~afbdsc_nlink.errors.MissingExtraError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import MissingExtraError, RobotLoadError
from .mujoco_model import TINY_INERTIA

try:
    import mujoco
except ImportError as _exc:  # pragma: no cover - exercised by hiding the module in a test
    raise MissingExtraError(
        "The MuJoCo plant (engine='mujoco') needs MuJoCo, which is not installed (import "
        f'failed: {_exc}); install the mujoco extra: pip install "afbdsc-nlink[mujoco]"'
    ) from _exc

if int(str(mujoco.__version__).split(".")[0]) < 4:  # pragma: no cover - the extra pins >= 4
    raise MissingExtraError(
        f"The MuJoCo plant needs mujoco >= 4.0, found {mujoco.__version__}; upgrade it: "
        'pip install "afbdsc-nlink[mujoco]"'
    )

__all__ = ["compile_model", "degenerate", "map_joints", "mujoco", "principal"]


def compile_model(text: str, name: str) -> Any:
    """MuJoCo's model of URDF ``text``; a robot MuJoCo cannot compile is named in the error."""
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        raise RobotLoadError(f"MuJoCo cannot compile the URDF of robot {name!r}: {exc}") from exc


def degenerate(inertia: Any) -> bool:
    """Whether MuJoCo would refuse this body: a mass or a principal moment ~0."""
    moments = np.linalg.eigvalsh(np.asarray(inertia.inertia, dtype=float))
    return bool(float(inertia.mass) < TINY_INERTIA or moments[0] < TINY_INERTIA)


def principal(inertia: Any) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """A Pinocchio inertia as MuJoCo's ``(mass, ipos (3,), iquat (4,), principal moments (3,))``."""
    tensor = np.asarray(inertia.inertia, dtype=float)
    moments, axes = np.linalg.eigh(0.5 * (tensor + tensor.T))
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes).reshape(9))
    return float(inertia.mass), np.asarray(inertia.lever, dtype=float), quat, moments


def map_joints(model: Any, names: Sequence[str], robot: str) -> tuple[np.ndarray, ...]:
    """Our joint i -> MuJoCo's ``(qpos, dof, body)`` indices ``(n,)`` each, by name.

    Refuses, naming the robot and the joint, a model whose joints are not ours, a joint that
    is not a hinge or a slide, a body with several joints, or ``nq``/``nv`` other than ``n``.
    """
    names = list(names)
    n = len(names)
    where = f"MuJoCo's model of robot {robot!r}"
    mj_names = [model.joint(j).name for j in range(model.njnt)]
    if sorted(mj_names) != sorted(names):
        raise RobotLoadError(
            f"{where} has joints {mj_names}, Pinocchio's has {names}; expected the same "
            "moving joints"
        )
    qpos, dof, bodies = [], [], []
    moving = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    for name in names:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        jtype = int(model.jnt_type[j])
        if jtype not in moving:
            kind = mujoco.mjtJoint(jtype).name
            raise RobotLoadError(
                f"{where}: joint {name!r} is {kind}; only hinge (revolute) and slide "
                "(prismatic) joints are supported, not free, ball or continuous ones"
            )
        body = int(model.jnt_bodyid[j])
        if int(model.body_jntnum[body]) != 1:
            raise RobotLoadError(
                f"{where}: body {model.body(body).name!r} has {int(model.body_jntnum[body])} "
                "joints; expected one joint per moving body"
            )
        qpos.append(int(model.jnt_qposadr[j]))
        dof.append(int(model.jnt_dofadr[j]))
        bodies.append(body)
    if model.nq != n or model.nv != n:
        raise RobotLoadError(
            f"{where} has nq = {model.nq}, nv = {model.nv}; expected {n} (one per joint)"
        )
    return np.array(qpos, dtype=int), np.array(dof, dtype=int), np.array(bodies, dtype=int)
