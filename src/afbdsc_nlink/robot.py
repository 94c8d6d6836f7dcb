"""The nominal robot model: any fixed-base URDF through Pinocchio.

``load_robot`` turns a URDF path, an example-robot-data name or ``"two_link"`` (the paper's
Table 1 arm, shipped with the package) into a :class:`Robot`, which gives the nominal
``M0(q)`` (CRBA) and ``h0(q, q̇)`` (RNEA at zero acceleration) of eq. 2 and the inverse and
forward dynamics the controllers and the simulator need.

Every model here has ``nq == nv == n``: revolute and prismatic joints only. Continuous
joints (``nq = 2``, ``nv = 1`` in Pinocchio), floating bases and mimic joints are refused with
an error that names the file and the joint.
"""

from __future__ import annotations

import contextlib
import difflib
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError, RobotLoadError

__all__ = [
    "BUILTIN_ROBOTS",
    "NominalModel",
    "Payload",
    "Robot",
    "builtin_urdf_path",
    "load_robot",
]

#: Robots shipped inside the package (name -> file in ``afbdsc_nlink/robots``).
BUILTIN_ROBOTS: dict[str, str] = {"two_link": "two_link.urdf"}

#: Gravity [m/s²] of the built-in robots (the paper's Table 1 uses g = 9.8).
_BUILTIN_GRAVITY = {"two_link": 9.8}

#: Joints locked by default when an example-robot-data arm is loaded by name.
_DEFAULT_LOCKED = {"panda": ("panda_finger_joint1", "panda_finger_joint2")}


@runtime_checkable
class NominalModel(Protocol):
    """What a controller and a plant need of a rigid-body model with ``n`` joints.

    All vectors are ``(n,)`` float arrays in SI units (rad, rad/s, N·m).
    """

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia ``M0(q)``, ``(n, n)`` symmetric [kg·m²]."""
        ...

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``h0(q, q̇) = C(q, q̇) q̇ + G(q)``, ``(n,)`` [N·m]."""
        ...

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)``, ``(n,)`` [N·m] (eq. 3 with ``u = q̈``)."""
        ...

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈ = M0(q)⁻¹ (τ − h0(q, q̇))``, ``(n,)`` [rad/s²]."""
        ...


@dataclass(frozen=True)
class Payload:
    """A point mass rigidly attached to a frame of the robot (for perturbed plants).

    Parameters
    ----------
    mass : float
        Mass [kg], > 0.
    frame : str or None
        Name of the frame it is attached to; ``None`` means the last joint's link (the flange).
    offset : sequence of 3 floats
        Position of the mass in that frame [m].
    """

    mass: float
    frame: str | None = None
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise InvalidInputError(f"Payload mass must be a finite number > 0 kg, got {self.mass}")
        off = tuple(float(x) for x in self.offset)
        if len(off) != 3 or not all(np.isfinite(off)):
            raise InvalidInputError(
                f"Payload offset must be 3 finite numbers [m], got {self.offset}"
            )
        object.__setattr__(self, "offset", off)


@dataclass
class Robot:
    """A fixed-base arm with ``n`` revolute or prismatic joints, backed by Pinocchio.

    Build it with :func:`load_robot`. The methods are thin wrappers around Pinocchio's
    algorithms on a private ``pin.Data``; they return new arrays.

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
    """

    name: str
    model: pin.Model
    urdf_path: Path | None = None
    package_dirs: list[str] = field(default_factory=list)
    visual_model: Any = None
    locked_joints: tuple[str, ...] = ()
    _full_model: Any = field(default=None, repr=False)
    _locked_ids: tuple[int, ...] = field(default=(), repr=False)
    _locked_q: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.data = self.model.createData()
        # Pinocchio 4's CRBA fills both triangles, older releases only the upper one: probe
        # once at a generic configuration so that mass_matrix copies only when it must.
        probe = np.array(pin.crba(self.model, self.data, 0.3 + 0.1 * np.arange(self.model.nq)))
        self._crba_symmetric = self.model.nv == 1 or (
            np.array_equal(probe, probe.T) and bool(np.tril(probe, -1).any())
        )

    # --- description -------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the ``n`` actuated joints, in the order of q."""
        return [self.model.names[i] for i in range(1, self.model.njoints)]

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits, ``(n,)`` [rad or m] (``-inf`` where the URDF sets none)."""
        return np.array(self.model.lowerPositionLimit, dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits, ``(n,)`` [rad or m] (``+inf`` where the URDF sets none)."""
        return np.array(self.model.upperPositionLimit, dtype=float)

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort limits from the URDF, ``(n,)`` [N·m or N]."""
        return np.array(self.model.effortLimit, dtype=float)

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limits from the URDF, ``(n,)`` [rad/s or m/s]."""
        return np.array(self.model.velocityLimit, dtype=float)

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector of the world, ``(3,)`` [m/s²]."""
        return np.array(self.model.gravity.linear, dtype=float)

    def set_gravity(self, gravity: float | Sequence[float]) -> None:
        """Set gravity: a magnitude along −z [m/s²] or a 3-vector [m/s²]."""
        self.model.gravity.linear = _gravity_vector(gravity)

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, n={self.n}, joints={self.joint_names})"

    # --- dynamics (eq. 2 nominal terms) -------------------------------------------------
    # Pinocchio checks sizes itself; on failure we re-raise with a message that names the
    # argument and the expected shape (a try block costs nothing when nothing is raised).
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """``M0(q)`` by CRBA, ``(n, n)`` symmetric positive definite [kg·m²]."""
        try:
            M = pin.crba(self.model, self.data, q)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("mass_matrix", exc, q=q) from None
        return M if self._crba_symmetric else np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``h0(q, q̇)`` (Coriolis, centrifugal and gravity), ``(n,)`` [N·m]."""
        try:
            return pin.nonLinearEffects(self.model, self.data, q, dq)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("nonlinear_effects", exc, q=q, dq=dq) from None

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``G(q) = h0(q, 0)``, ``(n,)`` [N·m]."""
        try:
            return pin.computeGeneralizedGravity(self.model, self.data, q)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("gravity_torque", exc, q=q) from None

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """``M0(q) q̈ + h0(q, q̇)`` by RNEA, ``(n,)`` [N·m]."""
        try:
            return pin.rnea(self.model, self.data, q, dq, ddq)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("inverse_dynamics", exc, q=q, dq=dq, ddq=ddq) from None

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``M0(q)⁻¹ (τ − h0)`` by ABA, ``(n,)`` [rad/s²]."""
        try:
            return pin.aba(self.model, self.data, q, dq, tau)
        except (ValueError, TypeError) as exc:
            raise self._argument_error("forward_dynamics", exc, q=q, dq=dq, tau=tau) from None

    def _argument_error(self, method: str, exc: Exception, **args: object) -> InvalidInputError:
        for label, value in args.items():
            arr = np.asarray(value)
            if not isinstance(value, np.ndarray) or arr.shape != (self.n,):
                kind = f"{type(value).__name__} of shape {arr.shape}"
                return InvalidInputError(
                    f"Robot {self.name!r}.{method}: {label} must be a float numpy array of "
                    f"shape ({self.n},), got a {kind}"
                )
        first = str(exc).strip().splitlines()
        return InvalidInputError(
            f"Robot {self.name!r}.{method}: Pinocchio refused the arguments: "
            f"{first[-1] if first else type(exc).__name__}"
        )

    def frame_id(self, frame: str) -> int:
        """Index of a frame by name, with an error naming close matches if it is unknown."""
        names = [f.name for f in self.model.frames]
        if frame not in names:
            close = difflib.get_close_matches(frame, names, n=3)
            hint = f"; close matches: {close}" if close else ""
            raise InvalidInputError(f"Robot {self.name!r} has no frame {frame!r}{hint}")
        return int(self.model.getFrameId(frame))

    def end_effector_frame(self) -> str:
        """Name of the frame furthest down the chain (the last frame attached to the last joint)."""
        last = self.model.njoints - 1
        frames = [f for f in self.model.frames if f.parentJoint == last]
        return frames[-1].name

    # --- perturbed copies (for uncertain plants) ---------------------------------------
    def perturbed(
        self,
        inertia_scale: float = 1.0,
        payload: Payload | None = None,
    ) -> Robot:
        """A copy whose every link inertia is scaled and which may carry a payload.

        Parameters
        ----------
        inertia_scale : float
            Factor (> 0) applied to every link's mass and rotational inertia. Scaling all
            inertias by ``c`` scales ``M0`` and ``h0`` by exactly ``c``.
        payload : Payload or None
            A point mass added at a frame (default: at the last joint).

        Returns
        -------
        Robot
            A new robot; the visual model is shared.
        """
        if not (np.isfinite(inertia_scale) and inertia_scale > 0):
            raise InvalidInputError(
                f"inertia_scale must be a finite number > 0, got {inertia_scale}"
            )
        model = pin.Model(self.model)
        for i in range(1, model.njoints):
            inertia = model.inertias[i]
            model.inertias[i] = pin.Inertia(
                inertia.mass * inertia_scale, inertia.lever, inertia.inertia * inertia_scale
            )
        if payload is not None:
            if payload.frame is None:
                joint = model.njoints - 1
                placement = pin.SE3.Identity()
            else:
                frame = model.frames[self.frame_id(payload.frame)]
                joint = frame.parentJoint
                placement = frame.placement
            lever = placement.act(np.array(payload.offset))
            model.appendBodyToJoint(
                joint, pin.Inertia(payload.mass, lever, np.zeros((3, 3))), pin.SE3.Identity()
            )
        return Robot(
            name=f"{self.name}(perturbed)",
            model=model,
            urdf_path=self.urdf_path,
            package_dirs=self.package_dirs,
            visual_model=self.visual_model,
            locked_joints=self.locked_joints,
        )

    # --- visuals ----------------------------------------------------------------------
    def load_visual_model(self) -> Any:
        """The visual ``GeometryModel`` of this robot (loaded once from the URDF)."""
        if self.visual_model is None:
            if self.urdf_path is None:
                raise RobotLoadError(f"Robot {self.name!r} has no URDF to load visuals from")
            full = self._full_model if self._full_model is not None else self.model
            with _quiet_stderr():
                geom = pin.buildGeomFromUrdf(
                    full,
                    str(self.urdf_path),
                    pin.GeometryType.VISUAL,
                    package_dirs=self.package_dirs,
                )
            if self._locked_ids:
                _, geom = pin.buildReducedModel(full, geom, list(self._locked_ids), self._locked_q)
            self.visual_model = geom
        return self.visual_model


def builtin_urdf_path(name: str) -> Path:
    """Path of a URDF shipped with the package (``"two_link"``)."""
    if name not in BUILTIN_ROBOTS:
        raise RobotLoadError(
            f"No built-in robot {name!r}; the built-in robots are {sorted(BUILTIN_ROBOTS)}"
        )
    return Path(str(resources.files("afbdsc_nlink") / "robots" / BUILTIN_ROBOTS[name]))


def load_robot(
    source: str | os.PathLike[str],
    *,
    locked_joints: Sequence[str] | None = None,
    locked_configuration: Sequence[float] | None = None,
    gravity: float | Sequence[float] | None = None,
    package_dirs: Sequence[str] = (),
) -> Robot:
    """Load a fixed-base arm as the nominal model of eq. 2.

    Parameters
    ----------
    source : str or path
        ``"two_link"`` (the paper's Table 1 arm, shipped with the package), an
        example-robot-data name (``"ur5"``, ``"panda"``, ...), or a path to a URDF file.
    locked_joints : sequence of str, optional
        Joints to lock (remove from the model) at ``locked_configuration``. Default: none,
        except Panda's two finger joints when Panda is loaded by name.
    locked_configuration : sequence of float, optional
        Full configuration ``(nq,)`` of the unreduced model at which joints are locked
        (default: Pinocchio's neutral configuration).
    gravity : float or sequence of 3 floats, optional
        Magnitude along −z [m/s²] or a vector. Default: 9.8 for the built-in arm (Table 1),
        otherwise 9.81 (Pinocchio's default).
    package_dirs : sequence of str
        Extra folders where ``package://`` URIs of a user URDF are resolved.

    Returns
    -------
    Robot

    Raises
    ------
    RobotLoadError
        The source is unknown, missing, malformed, floating-base, has mimic joints or
        continuous joints.
    """
    name, urdf, pkg_dirs, default_locked = _resolve_source(source)
    pkg_dirs = [*pkg_dirs, *map(str, package_dirs)]
    lock = tuple(default_locked if locked_joints is None else locked_joints)
    _check_urdf_text(urdf, set(lock))
    try:
        with _quiet_stderr():
            full_model = pin.buildModelFromUrdf(str(urdf))
    except (ValueError, RuntimeError) as exc:
        raise RobotLoadError(f"Pinocchio could not parse URDF {urdf}: {exc}") from exc
    model = full_model
    locked_ids: tuple[int, ...] = ()
    q_lock = pin.neutral(full_model)
    if lock:
        unknown = [j for j in lock if not full_model.existJointName(j)]
        if unknown:
            names = [full_model.names[i] for i in range(1, full_model.njoints)]
            raise InvalidInputError(
                f"Cannot lock joints {unknown}: robot {name!r} has joints {names}"
            )
        if locked_configuration is not None:
            q_lock = np.asarray(locked_configuration, dtype=float)
            if q_lock.shape != (full_model.nq,):
                raise InvalidInputError(
                    f"locked_configuration must have shape ({full_model.nq},), got {q_lock.shape}"
                )
        locked_ids = tuple(int(full_model.getJointId(j)) for j in lock)
        model = pin.buildReducedModel(full_model, list(locked_ids), q_lock)
    _check_model(model, urdf)
    if model.nv == 0:
        raise RobotLoadError(f"Robot {name!r} ({urdf}) has no joint left to control")

    grav = gravity if gravity is not None else _BUILTIN_GRAVITY.get(name, 9.81)
    model.gravity.linear = _gravity_vector(grav)
    if lock:
        full_model.gravity.linear = model.gravity.linear
    return Robot(
        name=name,
        model=model,
        urdf_path=urdf,
        package_dirs=pkg_dirs,
        locked_joints=lock,
        _full_model=full_model if lock else None,
        _locked_ids=locked_ids,
        _locked_q=q_lock if lock else None,
    )


# --- helpers --------------------------------------------------------------------------------
def _gravity_vector(gravity: float | Sequence[float]) -> np.ndarray:
    try:
        g = np.atleast_1d(np.asarray(gravity, dtype=float))
    except (TypeError, ValueError):
        g = np.full(4, np.nan)  # refused below with the value in the message
    if g.shape == (1,):
        g = np.array([0.0, 0.0, -g[0]])
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InvalidInputError(
            f"gravity must be a finite magnitude [m/s²] or a 3-vector, got {gravity!r}"
        )
    return g


def _erd_names() -> list[str]:
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - a runtime dependency
        return []
    return sorted(ROBOTS)


def _resolve_source(source: str | os.PathLike[str]) -> tuple[str, Path, list[str], tuple[str, ...]]:
    """Return (name, urdf path, package dirs, default locked joints) for a source."""
    if not isinstance(source, str | os.PathLike):
        raise InvalidInputError(
            f"Robot source must be a name or a URDF path, got {type(source).__name__}"
        )
    text = os.fspath(source)
    if text in BUILTIN_ROBOTS:
        return text, builtin_urdf_path(text), [], ()
    looks_like_path = text.endswith((".urdf", ".xml")) or os.sep in text or "/" in text
    if looks_like_path:
        path = Path(text).expanduser()
        if not path.is_file():
            raise RobotLoadError(f"URDF file {path} does not exist")
        return path.stem, path.resolve(), [str(path.resolve().parent)], ()
    erd = _erd_names()
    if text in erd:
        from example_robot_data.robots_loader import ROBOTS

        loader = ROBOTS[text]()
        if getattr(loader, "free_flyer", False):
            raise RobotLoadError(
                f"example-robot-data robot {text!r} is floating-base; afbdsc-nlink controls "
                "fixed-base arms only"
            )
        urdf = Path(loader.df_path)
        dirs = _erd_package_dirs(urdf)
        return text, urdf, dirs, _DEFAULT_LOCKED.get(text, ())
    candidates = [*BUILTIN_ROBOTS, *erd]
    close = difflib.get_close_matches(text, candidates, n=3, cutoff=0.5)
    hint = f"; did you mean {close}?" if close else ""
    raise RobotLoadError(
        f"Unknown robot {text!r}: not a built-in robot {sorted(BUILTIN_ROBOTS)}, not an "
        f"example-robot-data name and not a URDF file{hint}"
    )


def _erd_package_dirs(urdf: Path) -> list[str]:
    """Folders that resolve example-robot-data's ``package://`` URIs."""
    for parent in urdf.parents:
        if parent.name == "robots":
            return [str(parent), str(parent.parent), str(parent.parent.parent)]
    return [str(urdf.parent)]


def _check_urdf_text(urdf: Path, locked: set[str]) -> None:
    """Refuse malformed XML, floating roots, mimic and continuous joints by reading the file.

    Joints in ``locked`` are removed from the model, so their type does not matter.
    """
    try:
        root = ET.parse(urdf).getroot()
    except ET.ParseError as exc:
        raise RobotLoadError(f"URDF {urdf} is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise RobotLoadError(f"URDF {urdf} has root element <{root.tag}>, expected <robot>")
    for joint in root.iter("joint"):
        jname = joint.get("name", "?")
        jtype = joint.get("type", "?")
        if jname in locked:
            continue
        if jtype == "floating":
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is floating; afbdsc-nlink controls fixed-base "
                "arms only"
            )
        if jtype == "planar":
            raise RobotLoadError(f"URDF {urdf}: joint {jname!r} is planar, which is not supported")
        if jtype == "continuous":
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} is continuous (Pinocchio gives it nq = 2, nv = 1); "
                "give it a 'revolute' type with limits to use it here"
            )
        if joint.find("mimic") is not None:
            raise RobotLoadError(
                f"URDF {urdf}: joint {jname!r} mimics another joint; mimic joints are not "
                "supported (lock it or remove the mimic tag)"
            )


def _check_model(model: pin.Model, urdf: Path) -> None:
    if model.nq != model.nv:
        raise RobotLoadError(
            f"URDF {urdf}: model has nq = {model.nq} != nv = {model.nv} (continuous or "
            "floating joints); only revolute and prismatic joints are supported"
        )
    for i in range(1, model.njoints):
        if model.joints[i].nv != 1:
            raise RobotLoadError(
                f"URDF {urdf}: joint {model.names[i]!r} ({model.joints[i].shortname()}) has "
                f"{model.joints[i].nv} degrees of freedom; only 1-dof joints are supported"
            )


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence the C++ parser's stderr; our own error says what went wrong."""
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        yield
        return
    sys.stderr.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
