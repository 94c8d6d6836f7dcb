"""How a robot was loaded, as plain data: :class:`RobotSource`, and loading it again.

:func:`~afbdsc_nlink.model.load.load_robot` records on the :class:`~afbdsc_nlink.model.Robot`
what it was given (the catalog name or URDF path, ``chain``, the locked joints and their
configuration, the package folders, the gravity, the flange), :func:`load_chain
<afbdsc_nlink.model.chain.load_chain>` the parameters of its generated chain. A run stores
:meth:`RobotSource.describe` in ``result.info["robot_source"]``, so that ``animate()``, a
result loaded from its file and a rerun can rebuild the same arm without being handed it
(:func:`~afbdsc_nlink.model.reload.robot_from_info`).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import InvalidInputError

if TYPE_CHECKING:
    from .protocol import NominalModel

__all__ = [
    "RobotSource",
    "dynamics_digest",
    "dynamics_facts",
    "joint_types_of",
    "robot_source_of",
    "source_of_load",
]


@dataclass(frozen=True)
class RobotSource:
    """What a robot was loaded from; :func:`~afbdsc_nlink.model.reload.load_source` loads it again.

    Attributes
    ----------
    kind : {"name", "urdf", "nlink_chain"}
        A built-in or example-robot-data name, a URDF file, or the generated chain.
    source : str or None
        The name, or the URDF's absolute path (None for the generated chain).
    chain : (str, str) or None
        ``(root_link, tip_link)`` of an arm cut out of a bigger robot.
    locked_joints : tuple of str or None
        The joints the caller asked to lock (None: the defaults of a robot loaded by name);
        mimic joints are locked whatever this says.
    locked_configuration : tuple of float or None
        Where they were locked (None: the neutral configuration).
    package_dirs : tuple of str
        The folders given for ``package://`` URIs (beyond those the loader finds itself).
    gravity : tuple of 3 floats or None
        Gravity in the URDF's world [m/s²] (None: the robot's default).
    flange : str or None
        The frame named as the flange at load.
    parameters : dict
        The generated chain's ``n`` and the arguments of :func:`nlink_chain_urdf`.
    """

    kind: Literal["name", "urdf", "nlink_chain"]
    source: str | None = None
    chain: tuple[str, str] | None = None
    locked_joints: tuple[str, ...] | None = None
    locked_configuration: tuple[float, ...] | None = None
    package_dirs: tuple[str, ...] = ()
    gravity: tuple[float, ...] | None = None
    flange: str | None = None
    parameters: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in ("name", "urdf", "nlink_chain"):
            raise InvalidInputError(
                f"RobotSource kind must be 'name', 'urdf' or 'nlink_chain', got {self.kind!r}"
            )
        if self.kind != "nlink_chain" and not isinstance(self.source, str):
            raise InvalidInputError(
                f"RobotSource of kind {self.kind!r} needs the name or path as text, got "
                f"{self.source!r}"
            )

    def with_gravity(self, gravity: np.ndarray) -> RobotSource:
        """The same source with gravity ``(3,)`` [m/s²] in the URDF's world."""
        return replace(self, gravity=tuple(float(g) for g in gravity))

    def describe(self) -> dict[str, Any]:
        """Plain JSON data (lists for tuples): what ``result.info["robot_source"]`` holds."""
        out = asdict(self)
        for key, value in out.items():
            if isinstance(value, tuple):
                out[key] = list(value)
        return out

    @classmethod
    def from_description(cls, data: Mapping[str, Any]) -> RobotSource:
        """The source :meth:`describe` gave (read back from a result's ``info``).

        Raises
        ------
        InvalidInputError
            ``data`` is not a description of a source (naming what is wrong).
        """
        if not isinstance(data, Mapping):
            raise InvalidInputError(
                f"a robot source must be a mapping (RobotSource.describe()), got "
                f"{type(data).__name__}"
            )
        known = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(data) - known)
        if unknown:
            raise InvalidInputError(
                f"a robot source has no fields {unknown}; it has {sorted(known)}"
            )

        def tup(value: Any) -> tuple[Any, ...] | None:
            return None if value is None else tuple(value)

        chain = tup(data.get("chain"))
        if chain is not None and len(chain) != 2:
            raise InvalidInputError(f"a robot source's chain must be 2 link names, got {chain}")
        return cls(
            kind=data.get("kind"),  # type: ignore[arg-type]
            source=data.get("source"),
            chain=chain,  # type: ignore[arg-type]
            locked_joints=tup(data.get("locked_joints")),
            locked_configuration=tup(data.get("locked_configuration")),
            package_dirs=tuple(data.get("package_dirs") or ()),
            gravity=tup(data.get("gravity")),
            flange=data.get("flange"),
            parameters=dict(data.get("parameters") or {}),
        )


def source_of_load(
    source: str | os.PathLike[str],
    kind: Literal["name", "urdf"],
    urdf: os.PathLike[str] | str,
    *,
    chain: tuple[str, str] | None,
    locked_joints: Any,
    locked_configuration: Any,
    package_dirs: Any,
    gravity: np.ndarray | None,
    flange: str | None,
) -> RobotSource:
    """The :class:`RobotSource` of one ``load_robot`` call (a path recorded absolute)."""
    return RobotSource(
        kind=kind,
        source=os.fspath(source) if kind == "name" else os.fspath(urdf),
        chain=None if chain is None else (str(chain[0]), str(chain[1])),
        locked_joints=None if locked_joints is None else tuple(str(j) for j in locked_joints),
        locked_configuration=(
            None
            if locked_configuration is None
            else tuple(float(v) for v in np.asarray(locked_configuration, dtype=float).ravel())
        ),
        package_dirs=tuple(os.fspath(p) for p in package_dirs),
        gravity=None if gravity is None else tuple(float(g) for g in gravity),
        flange=flange,
    )


def robot_source_of(model: NominalModel) -> dict[str, Any] | None:
    """``model.source.describe()`` of a loaded robot; None for a model built otherwise."""
    source = getattr(model, "source", None)
    return source.describe() if isinstance(source, RobotSource) else None


def joint_types_of(model: NominalModel) -> list[str] | None:
    """``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint (None: not a Robot)."""
    types = getattr(model, "joint_types", None)
    return list(types) if types is not None else None


def dynamics_facts(model: Any) -> dict[str, Any] | None:
    """What a robot's dynamics are made of, as plain data (None: not a Pinocchio ``Robot``).

    The joints (names, types, ``nq``, ``nv``), every body's mass, centre of mass and
    rotational inertia, every joint placement, the position, velocity and effort limits, the
    gravity, the chain, the flange and the locked joints with their positions: what
    :func:`dynamics_digest` hashes, and what a changed robot is compared on. The name is not
    part of it (a renamed robot is the same arm).
    """
    pm = getattr(model, "model", None)
    if pm is None or not hasattr(pm, "inertias"):
        return None
    bodies = []
    for i in range(1, pm.njoints):
        inertia = pm.inertias[i]
        bodies.append(
            {
                "mass": float(inertia.mass),
                "lever": [float(v) for v in np.asarray(inertia.lever, dtype=float)],
                "inertia": [float(v) for v in np.asarray(inertia.inertia, dtype=float).ravel()],
                "placement": [
                    float(v) for v in np.asarray(pm.jointPlacements[i].homogeneous).ravel()
                ],
            }
        )
    chain = getattr(model, "chain", None)
    return {
        "joints": list(model.joint_names),
        "joint_types": joint_types_of(model),
        "nq": int(pm.nq),
        "nv": int(pm.nv),
        "bodies": bodies,
        "lower": [float(v) for v in np.asarray(pm.lowerPositionLimit, dtype=float)],
        "upper": [float(v) for v in np.asarray(pm.upperPositionLimit, dtype=float)],
        "velocity": [float(v) for v in np.asarray(pm.velocityLimit, dtype=float)],
        "effort": [float(v) for v in np.asarray(pm.effortLimit, dtype=float)],
        "gravity": [float(v) for v in np.asarray(pm.gravity.linear, dtype=float)],
        "chain": None if chain is None else [str(chain[0]), str(chain[1])],
        "flange": getattr(model, "flange", None),
        "locked": {str(k): float(v) for k, v in dict(model.locked_positions).items()},
    }


def dynamics_digest(model: Any) -> str | None:
    """A SHA-256 digest of :func:`dynamics_facts` (exact float reprs); None: not a ``Robot``.

    Two robots of one digest have the same dynamics to the last bit; a URDF edited after a
    run (a mass, a limit, a joint more) loads a robot of another digest.
    """
    facts = dynamics_facts(model)
    if facts is None:
        return None
    text = json.dumps(facts, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()
