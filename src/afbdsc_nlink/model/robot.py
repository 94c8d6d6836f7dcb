"""The nominal robot model: a fixed-base arm through Pinocchio (eq. 2's ``M0``, ``h0``).

A :class:`Robot` gives the nominal ``M0(q)`` (CRBA) and ``h0(q, q̇)`` (RNEA at zero
acceleration) of eq. 2, and the inverse and forward dynamics the controllers and the plant
need; it implements :class:`~afbdsc_nlink.model.protocol.NominalModel` and pickles (the
Pinocchio model crosses to a worker process; its ``Data`` is rebuilt there). Build one with
:func:`~afbdsc_nlink.model.load.load_robot`.

Everything public is in joint angles: ``q`` has ``n = nv`` entries, one per joint. A
continuous joint (Pinocchio's ``JointModelRUB*``: ``nq = 2`` entries ``(cos θ, sin θ)``,
``nv = 1``) is its unwrapped angle ``θ`` here; :meth:`Robot.configuration` maps angles to
Pinocchio's configuration. When every joint has ``nq = nv`` (revolute and prismatic joints
only) that map is the identity and the dynamics pass ``q`` straight to Pinocchio; otherwise
each dynamics method converts ``q`` first (one flag per robot, set once, chooses).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._html import html_table
from ..errors import InvalidInputError
from .joint_layout import JointLayout
from .perturbed import Payload
from .provenance import RobotSource
from .reduction import gravity_vector, reduce_model
from .robot_dynamics import ABA_CONVENTION, RobotDynamics

__all__ = [
    "ABA_CONVENTION", "TORQUE_RATE_LIMITS", "Payload", "Robot", "gravity_vector", "reduce_model",
]  # fmt: skip

#: Torque-rate limits [N·m/s], every joint alike, of the arms whose interface publishes one:
#: the Panda's is libfranka's ``kMaxTorqueRate`` (``rate_limiting.h``). UR publishes none.
TORQUE_RATE_LIMITS: dict[str, float] = {"panda": 1000.0, "panda_collision": 1000.0}


@dataclass
class Robot(RobotDynamics):
    """A fixed-base arm with ``n`` revolute, continuous or prismatic joints, backed by Pinocchio.

    Build it with :func:`load_robot`. The dynamics (:class:`RobotDynamics`) are thin
    wrappers around Pinocchio's algorithms on a private ``pin.Data``; they return new arrays.
    They take joint angles ``(n,)`` (a continuous joint's angle unwrapped); see
    :meth:`configuration`.

    Attributes
    ----------
    name : str
        Short name (the built-in or example-robot-data name, or the URDF file stem).
    model : pinocchio.Model
        The (possibly reduced) kinematic and dynamic model.
    urdf_path : Path or None
        The URDF it came from (used by the visualiser to load meshes).
    package_dirs : list of str
        Where ``package://`` mesh URIs are resolved.
    visual_model : pinocchio.GeometryModel or None
        Visual geometry matching ``model``, loaded lazily by :meth:`load_visual_model`.
    locked_joints : tuple of str
        Joints that were locked at ``locked_configuration`` when the model was reduced.
    home : tuple of float or None
        A working pose ``(n,)`` [rad or m] for the default reference (UR arms: elbow up, tool
        above the table); None: the middle of the joint limits.
    flange : str or None
        The frame a :class:`Payload` without a frame is attached to and the viewer traces:
        the tip link of ``chain``, a frame named at load, or (None at construction) the
        frame of the last joint. Always a frame name after construction.
    chain : tuple of (str, str) or None
        ``(root_link, tip_link)`` if the arm was cut out of a bigger robot (``root_link`` is
        welded to the world), else None.
    notes : tuple of str
        What the loader changed or assumed (mimic joints locked, a ``<limit>`` without
        lower/upper read as no position limit), one sentence each.
    source : RobotSource or None
        How it was loaded (name or URDF path, chain, locked joints, package folders,
        gravity, flange), as plain data; None for a robot built otherwise (by hand, a
        perturbed copy). A run records it in ``result.info["robot_source"]``.
    """

    name: str
    model: pin.Model
    urdf_path: Path | None = None
    package_dirs: list[str] = field(default_factory=list)
    visual_model: Any = None
    locked_joints: tuple[str, ...] = ()
    home: tuple[float, ...] | None = None
    flange: str | None = None
    chain: tuple[str, str] | None = None
    notes: tuple[str, ...] = ()
    source: RobotSource | None = field(default=None, repr=False)
    _full_model: Any = field(default=None, repr=False)
    _locked_ids: tuple[int, ...] = field(default=(), repr=False)
    _locked_q: Any = field(default=None, repr=False)
    #: Placement of the welded root link in the full model's world (a cut-out chain), or None.
    _base: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self._flange_named = self.flange is not None
        if self.flange is None:
            self.flange = str(self.model.names[self.model.njoints - 1])
            self._flange_id = int(self.model.getFrameId(self.flange, pin.FrameType.JOINT))
        else:  # an unknown frame is named with close matches
            self._flange_id = self.frame_id(self.flange)
        self._make_data()

    def _make_data(self) -> None:
        model = self.model
        self.data = model.createData()
        self._index_joints()
        # Pinocchio 4's CRBA fills both triangles, older releases only the upper one: probe
        # once at a generic configuration so that mass_matrix copies only when it must.
        probe_q = self.configuration(0.3 + 0.1 * np.arange(model.nv))
        probe = np.array(pin.crba(model, self.data, probe_q))
        self._crba_symmetric = model.nv == 1 or (
            np.array_equal(probe, probe.T) and bool(np.tril(probe, -1).any())
        )
        # Continuous joints: the dynamics convert q to Pinocchio's configuration first. A
        # flag, not a call: a model without continuous joints pays one attribute read.
        self._converts = model.nq != model.nv

    def _index_joints(self) -> None:
        """Where each joint's angle goes in Pinocchio's configuration (nq = nv: identity)."""
        layout = JointLayout.of(self.model, self.name)
        self._layout = layout
        # The maps the per-call paths (_config1, _limits) read, one attribute away.
        self._plain_v, self._plain_q, self._cont_v = layout.plain_v, layout.plain_q, layout.cont_v
        self._cos_q, self._sin_q = layout.cos_q, layout.sin_q

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("data", None)  # rebuilt from the model: a Data is scratch space
        if self.urdf_path is not None:  # the meshes (176 MB for UR5): loaded again on demand
            state["visual_model"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update({"source": None, **state})  # pickled before sources were kept
        self._make_data()

    # --- description -------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom): the length of ``q``, Pinocchio's ``nv``."""
        return int(self.model.nv)

    @property
    def nq(self) -> int:
        """Length of Pinocchio's configuration (``n`` plus one per continuous joint)."""
        return int(self.model.nq)

    @property
    def joint_types(self) -> list[str]:
        """``"revolute"``, ``"continuous"`` or ``"prismatic"`` for each of the ``n`` joints."""
        return list(self._layout.types)

    @property
    def full_model(self) -> pin.Model:
        """The model before joints were locked and a chain welded (this model if neither)."""
        return self._full_model if self._full_model is not None else self.model

    @property
    def reduction(self) -> tuple[tuple[int, ...], Any, Any]:
        """``(locked joint ids, locked configuration, welded root placement or None)``.

        What turned :attr:`full_model` into :attr:`model` (ids and configuration of the full
        model); the visuals are reduced the same way.
        """
        return self._locked_ids, self._locked_q, self._base

    @property
    def flange_frame_id(self) -> int:
        """Index of the :attr:`flange` frame in :attr:`model`."""
        return self._flange_id

    @property
    def flange_named(self) -> bool:
        """Whether the flange was named (at load, or ``chain``'s tip), not the last joint's."""
        return self._flange_named

    @property
    def continuous_joints(self) -> list[str]:
        """Names of the continuous joints (unbounded angles, ``(cos, sin)`` in Pinocchio)."""
        return list(self._layout.continuous)

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration of joint angles: a continuous angle θ -> (cos θ, sin θ).

        Parameters
        ----------
        q : array_like, shape (..., n)
            Joint positions [rad or m], any leading batch shape.

        Returns
        -------
        numpy.ndarray, shape (..., nq)
            A new float array; a copy of ``q`` when ``nq == n`` (no continuous joint).

        Raises
        ------
        InvalidInputError
            ``q`` is not numeric or its last axis is not ``n`` long.
        """
        try:
            arr = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            arr = np.empty(0)
        n = self.n
        if arr.ndim == 0 or arr.shape[-1] != n:
            raise InvalidInputError(
                f"Robot {self.name!r}.configuration: q must be joint positions of shape "
                f"(..., {n}), got {np.asarray(q, dtype=object).shape}"
            )
        return self._layout.configuration(arr)

    def angles(self, configuration: np.ndarray) -> np.ndarray:
        """Joint angles of Pinocchio configurations, the inverse of :meth:`configuration`.

        Parameters
        ----------
        configuration : array_like, shape (..., nq)

        Returns
        -------
        numpy.ndarray, shape (..., n)
            A continuous joint's angle is ``atan2(sin, cos)``, in (−π, π] [rad].
        """
        arr = np.asarray(configuration, dtype=float)
        if arr.ndim == 0 or arr.shape[-1] != self.nq:
            raise InvalidInputError(
                f"Robot {self.name!r}.angles: expected configurations of shape (..., "
                f"{self.nq}), got {arr.shape}"
            )
        return self._layout.angles(arr)

    @property
    def joint_names(self) -> list[str]:
        """Names of the ``n`` actuated joints, in the order of q."""
        return [self.model.names[i] for i in range(1, self.model.njoints)]

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits, ``(n,)`` [rad or m] (``-inf`` where there is none).

        None: a continuous joint, and a ``<limit>`` without ``lower``/``upper`` (the URDF's
        default 0..0, which Pinocchio reads as a joint that cannot move).
        """
        return self._limits()[0]

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits, ``(n,)`` [rad or m] (``+inf`` where there is none)."""
        return self._limits()[1]

    def _limits(self) -> tuple[np.ndarray, np.ndarray]:
        model = self.model
        lo = np.full(self.n, -np.inf)
        hi = np.full(self.n, np.inf)
        lo[self._plain_v] = np.asarray(model.lowerPositionLimit, dtype=float)[self._plain_q]
        hi[self._plain_v] = np.asarray(model.upperPositionLimit, dtype=float)[self._plain_q]
        none = (lo == 0.0) & (hi == 0.0)  # URDF <limit> without lower/upper
        lo[none], hi[none] = -np.inf, np.inf
        return lo, hi

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort limits from the URDF, ``(n,)`` [N·m or N]."""
        return np.array(self.model.effortLimit, dtype=float)

    @property
    def torque_rate_limit(self) -> np.ndarray:
        """Published torque-rate limits, ``(n,)`` [N·m/s per joint]; NaN where none is known.

        A URDF has no such field: known by the robot's name (:data:`TORQUE_RATE_LIMITS`).
        """
        return np.full(self.n, TORQUE_RATE_LIMITS.get(self.name, np.nan))

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limits from the URDF, ``(n,)`` [rad/s or m/s]."""
        return np.array(self.model.velocityLimit, dtype=float)

    @property
    def locked_positions(self) -> dict[str, float]:
        """Position of each locked joint [rad or m], by name (0, neutral, if not recorded).

        A continuous joint's is its angle ``atan2(sin, cos)``; a joint of more than one
        degree of freedom (a floating base locked by ``chain``) is left out.
        """
        full, q_lock = self._full_model, self._locked_q
        if full is None or q_lock is None:
            return dict.fromkeys(self.locked_joints, 0.0)
        q = np.asarray(q_lock, dtype=float)
        out: dict[str, float] = {}
        for name in self.locked_joints:
            joint = full.joints[full.getJointId(name)]
            if joint.nq == joint.nv == 1:
                out[name] = float(q[joint.idx_q])
            elif joint.nq == 2 and joint.nv == 1:
                out[name] = float(np.arctan2(q[joint.idx_q + 1], q[joint.idx_q]))
        return out

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector of the model's world, ``(3,)`` [m/s²].

        The model's world is the URDF's world, except for an arm cut out with ``chain``:
        its world is the welded root link, and this is the URDF world's gravity expressed
        in the root link's frame (``Rᵀ g``, ``R`` the root link's rotation at the locked
        configuration). :meth:`set_gravity` and ``load_robot(gravity=)`` take the URDF
        world's.
        """
        return np.array(self.model.gravity.linear, dtype=float)

    def set_gravity(self, gravity: float | Sequence[float]) -> None:
        """Set gravity in the URDF's world: a magnitude along −z [m/s²] or a 3-vector [m/s²].

        As ``load_robot(gravity=)``: for an arm cut out with ``chain``, the vector is
        re-expressed in the frame of the root link (what :attr:`gravity` then reports).
        """
        g = gravity_vector(gravity)
        if self.source is not None:  # loaded again, it gets this gravity
            self.source = self.source.with_gravity(g)
        if self._base is not None:  # a cut-out chain: the model's world is its root link
            g = np.asarray(self._base.rotation, dtype=float).T @ g
        self.model.gravity.linear = g

    def describe(self) -> dict[str, Any]:
        """JSON-able: the robot's name, ``n``, joints and URDF file (a run's ``info``)."""
        urdf = None if self.urdf_path is None else str(self.urdf_path)
        return {"robot": self.name, "n": self.n, "joints": list(self.joint_names), "urdf": urdf}

    def __repr__(self) -> str:
        source = "" if self.urdf_path is None else f", urdf={Path(self.urdf_path).name!r}"
        return f"Robot(name={self.name!r}, n={self.n}, joints={self.joint_names}{source})"

    def _repr_html_(self) -> str:
        """Name, joints and source (the URDF, the chain cut out of it) as a small HTML table."""
        rows = [
            ("name", self.name),
            ("n", str(self.n)),
            ("joints", ", ".join(self.joint_names)),
            ("source", "built by hand" if self.urdf_path is None else str(self.urdf_path)),
        ]
        if self.chain is not None:
            rows.append(("chain", f"{self.chain[0]} -> {self.chain[1]}"))
        if self.locked_joints:
            rows.append(("locked", ", ".join(self.locked_joints)))
        return html_table("Robot", rows)

    def frame_id(self, frame: str) -> int:
        """Index of a frame by name, with an error naming close matches if it is unknown."""
        frames = list(self.model.frames)
        matches = [i for i, f in enumerate(frames) if f.name == frame]
        if not matches:
            names = [f.name for f in frames]
            close = difflib.get_close_matches(frame, names, n=3)
            hint = f"; close matches: {close}" if close else ""
            raise InvalidInputError(f"Robot {self.name!r} has no frame {frame!r}{hint}")
        # A link and a joint may share a name: the link's (BODY) frame is the one meant.
        bodies = [i for i in matches if frames[i].type == pin.FrameType.BODY]
        return (bodies or matches)[0]

    def end_effector_frame(self) -> str:
        """Name of the frame the viewer traces: the flange if one was named (or ``chain``'s tip).

        Without either, the last frame attached to the flange's joint (the tool frame a URDF
        usually ends with, e.g. ``tool0`` on UR arms).
        """
        if self._flange_named:
            return str(self.flange)
        joint = self.model.frames[self._flange_id].parentJoint
        frames = [f for f in self.model.frames if f.parentJoint == joint]
        return str(frames[-1].name)

    # --- perturbed copies (for uncertain plants) ---------------------------------------
    def perturbed(self, inertia_scale: float = 1.0, payload: Payload | None = None) -> Robot:
        """A copy whose every link inertia is scaled and which may carry a payload.

        See :func:`~afbdsc_nlink.model.perturbed.perturbed_copy`: ``M0`` and ``h0`` scale by
        exactly ``inertia_scale``; the payload goes to its frame (default: :attr:`flange`).
        """
        from .perturbed import perturbed_copy

        return perturbed_copy(self, inertia_scale, payload)

    # --- visuals ----------------------------------------------------------------------
    def load_visual_model(self) -> Any:
        """The visual ``GeometryModel`` of this robot (loaded once from the URDF).

        Raises
        ------
        RobotLoadError
            The robot has no URDF, or its meshes cannot be found (give ``package_dirs``).
        """
        if self.visual_model is None:
            from .visuals import visual_model_of

            self.visual_model = visual_model_of(self)
        return self.visual_model
