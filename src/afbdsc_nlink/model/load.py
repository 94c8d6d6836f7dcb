"""Loading a robot: a URDF path, an example-robot-data name or the built-in Table 1 arm.

``load_robot`` turns a source into a :class:`~afbdsc_nlink.model.robot.Robot` of revolute,
prismatic and continuous joints (a continuous joint is ``nq = 2``, ``nv = 1`` in Pinocchio and
one unwrapped angle for the rest of the library). ``chain=(root_link, tip_link)`` cuts an arm
out of a bigger robot (a humanoid, a legged or mobile manipulator): the joints on the path
stay, every other one is locked, ``root_link`` is welded to the world. Mimic joints are locked
with one warning. A floating base without ``chain`` is refused with the candidate links.
Robots are found by example-robot-data name without building its ``RobotWrapper``
(:mod:`~afbdsc_nlink.model.erd`).

Physically impossible models are refused at load, with a :class:`RobotLoadError` that names
the file, the link or joint and what was expected: a zero joint axis, a negative or
non-finite mass, an inertia tensor that is not positive semidefinite or breaks the triangle
inequality, a non-finite origin or axis, and a joint that moves no mass (a singular
``M0``). What the URDF parser itself printed on the C++ stderr goes into the error instead
of the terminal.

This module glues the steps, each in a module of its own: :mod:`~afbdsc_nlink.model.sources`
(what a name or path resolves to), :mod:`~afbdsc_nlink.model.urdf_checks` (the XML checks and
the URDF parser), :mod:`~afbdsc_nlink.model.locking` (``chain``, mimic joints, the locked
configuration) and :mod:`~afbdsc_nlink.model.mass_checks` (a joint that moves no mass).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, MimicJointWarning, RobotLoadError
from .locking import (
    as_locked_q,
    chain_hint,
    chain_locked_joints,
    checked_chain,
    mimic_joints,
    weld_chain_root,
)
from .mass_checks import check_mass_matrix
from .provenance import source_of_load
from .robot import Robot, gravity_vector, reduce_model
from .sources import (
    BUILTIN_GRAVITY,
    BUILTIN_ROBOTS,
    DEFAULT_HOME,
    builtin_urdf_path,
    resolve_source,
)
from .tree import UrdfTree
from .urdf_checks import build_model, check_urdf_text, parse_urdf

__all__ = ["BUILTIN_ROBOTS", "builtin_urdf_path", "load_robot"]


def load_robot(
    source: str | os.PathLike[str],
    *,
    locked_joints: Sequence[str] | None = None,
    locked_configuration: Sequence[float] | None = None,
    gravity: float | Sequence[float] | None = None,
    package_dirs: Sequence[str] = (),
    chain: tuple[str, str] | None = None,
    flange: str | None = None,
) -> Robot:
    """Load a fixed-base arm (or an arm cut out of a bigger robot) as the nominal model of eq. 2.

    Parameters
    ----------
    source : str or path
        ``"two_link"`` (the paper's Table 1 arm, shipped with the package), an
        example-robot-data name (``"ur5"``, ``"panda"``, ...), or a path to a URDF file
        (any extension, or none).
    locked_joints : sequence of str, optional
        Joints to lock (remove from the model) at ``locked_configuration``. Default: none,
        except Panda's two finger joints when Panda is loaded by name. Mimic joints are
        always locked (one :class:`~afbdsc_nlink.errors.MimicJointWarning` names those the
        caller did not list).
    locked_configuration : sequence of float, optional
        Positions of the unreduced model at which joints are locked: joint angles ``(nv,)``
        (a continuous joint's angle) or Pinocchio's configuration ``(nq,)``. Default:
        Pinocchio's neutral configuration.
    gravity : float or sequence of 3 floats, optional
        Magnitude along −z [m/s²] or a vector, in the URDF's world (with ``chain``, it is
        re-expressed in the frame of ``root_link``). Default: 9.8 for the built-in arm
        (Table 1), otherwise 9.81 (Pinocchio's default).
    package_dirs : sequence of str
        Extra folders where ``package://`` URIs of a user URDF are resolved.
    chain : (str, str), optional
        ``(root_link, tip_link)``: keep only the moving joints on the path from
        ``root_link`` down to ``tip_link``, lock every other joint at
        ``locked_configuration``, and weld ``root_link`` to the world (its placement at the
        locked configuration becomes the fixed base). What hangs off the chain (a gripper
        beyond the tip, a camera on a link) stays rigidly attached to the link it is on.
        Needed for floating-base robots (humanoids, legged and mobile manipulators).
    flange : str, optional
        The frame a payload without a frame goes to and the viewer traces (default: the tip
        link of ``chain``, else the last joint's frame).

    Returns
    -------
    Robot
        ``n`` = Pinocchio's ``nv`` joints, in joint angles (see :meth:`Robot.configuration`).

    Raises
    ------
    RobotLoadError
        The source is unknown, missing, a directory, URDF text instead of a path, SDF,
        malformed, refused by the URDF parser (its reason is in the message), floating-base
        without ``chain`` (candidate links listed), or physically impossible: a zero joint
        axis, a negative or non-finite mass, an inertia tensor that is not positive
        semidefinite or breaks the triangle inequality, a non-finite origin or axis, or a
        joint that moves no mass (``M0`` singular at every tested configuration; the
        massless link named).
    InvalidInputError
        An unknown joint to lock, a chain link that is not in the URDF or a root link that is
        not above the tip, a ``locked_configuration`` of the wrong size, an unknown flange.
    """
    name, urdf, pkg_dirs, default_locked, floating, by_name = resolve_source(source)
    if isinstance(package_dirs, str | os.PathLike):  # one folder, not its characters
        package_dirs = [package_dirs]
    if not isinstance(package_dirs, Iterable):
        raise InvalidInputError(
            f"package_dirs must be a folder or a sequence of folders, got {package_dirs!r}"
        )
    given_dirs = [os.fspath(p) for p in package_dirs]
    pkg_dirs = [*pkg_dirs, *given_dirs]
    if isinstance(locked_joints, str | bytes):
        raise InvalidInputError(
            f"locked_joints must be a sequence of joint names, got the string {locked_joints!r} "
            f"(write locked_joints=[{locked_joints!r}])"
        )
    cut = checked_chain(chain)
    if flange is not None and not isinstance(flange, str):
        raise InvalidInputError(f"flange must be a frame name, got {type(flange).__name__}")
    root = parse_urdf(urdf)
    tree = UrdfTree.from_root(root)
    tree.check_tree(urdf)
    lock = list(default_locked if locked_joints is None else locked_joints)
    if cut is not None:
        lock += chain_locked_joints(cut, tree, urdf, lock)
    elif floating:
        raise RobotLoadError(
            f"example-robot-data robot {name!r} is floating-base; afbdsc-nlink controls "
            f"fixed-base arms: cut an arm out of it with chain=(root_link, tip_link)"
            f"{chain_hint(name, tree, urdf)}"
        )
    mimics = mimic_joints(root)
    unlisted = [j for j in mimics if j not in lock]
    lock = list(dict.fromkeys([*lock, *unlisted]))  # each joint once
    check_urdf_text(urdf, set(lock), root, tree)
    full_model = build_model(urdf)
    model = full_model if cut is None else pin.Model(full_model)  # welded below: a copy
    locked_ids: tuple[int, ...] = ()
    q_lock = pin.neutral(full_model)
    if locked_configuration is not None:
        q_lock = as_locked_q(full_model, locked_configuration)
    if lock:
        unknown = [j for j in lock if not full_model.existJointName(j)]
        if unknown:
            names = [full_model.names[i] for i in range(1, full_model.njoints)]
            raise InvalidInputError(
                f"Cannot lock joints {unknown}: robot {name!r} has joints {names}"
            )
        locked_ids = tuple(int(full_model.getJointId(j)) for j in lock)
        model, _ = reduce_model(full_model, locked_ids, q_lock)
    _check_model(model, urdf)
    if model.nv == 0:
        raise RobotLoadError(f"Robot {name!r} ({urdf}) has no joint left to control")

    grav = gravity if gravity is not None else BUILTIN_GRAVITY.get(name, 9.81)
    full_model.gravity.linear = gravity_vector(grav)
    model.gravity.linear = full_model.gravity.linear
    base: pin.SE3 | None = None
    if cut is not None:
        base = weld_chain_root(full_model, model, q_lock, cut[0])
    notes = _notes(model, unlisted)
    if unlisted:
        at = "their neutral position" if locked_configuration is None else "locked_configuration"
        warnings.warn(
            f"Robot {name!r}: mimic joint(s) {unlisted} locked at {at} (mimic joints are not "
            "controlled; pass them in locked_joints to silence this)",
            MimicJointWarning,
            stacklevel=2,
        )
    robot = Robot(
        name=name,
        model=model,
        urdf_path=urdf,
        package_dirs=pkg_dirs,
        locked_joints=tuple(lock),
        # The unwelded, unreduced model, for the visuals (and MuJoCo's locked joints).
        _full_model=full_model if lock or cut is not None else None,
        _locked_ids=locked_ids,
        _locked_q=q_lock if lock or cut is not None else None,
        home=DEFAULT_HOME.get(name) if model.nv == 6 and cut is None else None,
        flange=flange if flange is not None else (cut[1] if cut is not None else None),
        chain=cut,
        notes=notes,
        _base=base,
        source=source_of_load(
            source, "name" if by_name else "urdf", urdf, chain=cut,
            locked_joints=locked_joints, locked_configuration=locked_configuration,
            package_dirs=given_dirs, gravity=None if gravity is None else gravity_vector(gravity),
            flange=flange,
        ),
    )  # fmt: skip
    # After building the Robot, to reuse its Data (createData costs more than the check).
    check_mass_matrix(robot, urdf, tuple(lock), tree)
    return robot


def _notes(model: pin.Model, mimics: list[str]) -> tuple[str, ...]:
    """What the loader assumed: mimic joints locked, limits 0..0 read as no position limit."""
    notes: list[str] = []
    if mimics:
        notes.append(f"mimic joints {mimics} are locked")
    lower = np.asarray(model.lowerPositionLimit, dtype=float)
    upper = np.asarray(model.upperPositionLimit, dtype=float)
    unlimited = [
        str(model.names[i])
        for i in range(1, model.njoints)
        if model.joints[i].nq == 1
        and lower[model.joints[i].idx_q] == 0.0 == upper[model.joints[i].idx_q]
    ]
    if unlimited:
        notes.append(
            f"joints {unlimited} have position limits 0..0 (a <limit> without lower/upper, or "
            "written so): read as no position limit"
        )
    return tuple(notes)


def _check_model(model: pin.Model, urdf: Path) -> None:
    """Refuse a joint of more than one degree of freedom left in the (reduced) model."""
    for i in range(1, model.njoints):
        if model.joints[i].nv != 1:
            raise RobotLoadError(
                f"URDF {urdf}: joint {model.names[i]!r} ({model.joints[i].shortname()}) has "
                f"{model.joints[i].nv} degrees of freedom; only 1-dof joints are supported"
            )
