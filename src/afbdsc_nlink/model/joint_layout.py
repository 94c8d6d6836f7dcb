"""Where each joint's angle goes in Pinocchio's configuration, and what kind of joint it is.

A revolute or prismatic joint is one entry of ``q`` and of Pinocchio's configuration; a
continuous joint (``JointModelRUB*``, ``nq = 2``, ``nv = 1``) is one angle ``θ`` in ``q`` and
``(cos θ, sin θ)`` in the configuration. :class:`JointLayout` holds the index maps, built once
per model; :class:`~afbdsc_nlink.model.Robot` checks its arguments and calls it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import RobotLoadError

__all__ = ["JointLayout"]


@dataclass(frozen=True, eq=False)
class JointLayout:
    """The index maps between joint angles ``(n,)`` and Pinocchio's configuration ``(nq,)``.

    Attributes
    ----------
    n, nq : int
        Degrees of freedom (Pinocchio's ``nv``) and configuration length.
    plain_v, plain_q : (p,) int arrays
        Where the revolute and prismatic joints sit in ``q`` and in the configuration.
    cont_v, cos_q, sin_q : (c,) int arrays
        Where the continuous joints' angles sit in ``q``, their cosines and sines in the
        configuration.
    types : tuple of str
        ``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint, in the order of ``q``.
    continuous : tuple of str
        The names of the continuous joints.
    """

    n: int
    nq: int
    plain_v: np.ndarray
    plain_q: np.ndarray
    cont_v: np.ndarray
    cos_q: np.ndarray
    sin_q: np.ndarray
    types: tuple[str, ...]
    continuous: tuple[str, ...]

    @classmethod
    def of(cls, model: pin.Model, robot: str) -> JointLayout:
        """The layout of ``model``; a joint of another kind is refused naming ``robot``.

        Raises
        ------
        RobotLoadError
            A joint that is neither revolute, prismatic nor continuous (a free flyer, a
            spherical joint), named with its Pinocchio type.
        """
        plain_v: list[int] = []
        plain_q: list[int] = []
        cont_v: list[int] = []
        cont_q: list[int] = []
        types: list[str] = []
        continuous: list[str] = []
        for i in range(1, model.njoints):
            joint = model.joints[i]
            short = joint.shortname()
            if joint.nq == joint.nv:
                plain_v.extend(range(joint.idx_v, joint.idx_v + joint.nv))
                plain_q.extend(range(joint.idx_q, joint.idx_q + joint.nq))
                types.append("prismatic" if short.startswith("JointModelP") else "revolute")
            elif joint.nq == 2 and joint.nv == 1:
                cont_v.append(joint.idx_v)
                cont_q.append(joint.idx_q)
                types.append("continuous")
                continuous.append(str(model.names[i]))
            else:
                raise RobotLoadError(
                    f"Robot {robot!r}: joint {model.names[i]!r} ({short}) has "
                    f"nq = {joint.nq}, nv = {joint.nv}; expected revolute, prismatic or "
                    "continuous joints (lock it, or cut the arm out with chain=)"
                )
        cos_q = np.array(cont_q, dtype=np.intp)
        return cls(
            n=int(model.nv), nq=int(model.nq), plain_v=np.array(plain_v, dtype=np.intp),
            plain_q=np.array(plain_q, dtype=np.intp), cont_v=np.array(cont_v, dtype=np.intp),
            cos_q=cos_q, sin_q=cos_q + 1, types=tuple(types), continuous=tuple(continuous),
        )  # fmt: skip

    def configuration(self, q: np.ndarray) -> np.ndarray:
        """Configurations ``(..., nq)`` of float angles ``(..., n)`` (a copy when ``nq == n``)."""
        if self.nq == self.n:
            return q.copy()
        out = np.empty((*q.shape[:-1], self.nq))
        out[..., self.plain_q] = q[..., self.plain_v]
        angles = q[..., self.cont_v]
        out[..., self.cos_q] = np.cos(angles)
        out[..., self.sin_q] = np.sin(angles)
        return out

    def angles(self, configuration: np.ndarray) -> np.ndarray:
        """Angles ``(..., n)`` of float configurations ``(..., nq)``: ``atan2(sin, cos)``."""
        if self.nq == self.n:
            return configuration.copy()
        out = np.empty((*configuration.shape[:-1], self.n))
        out[..., self.plain_v] = configuration[..., self.plain_q]
        out[..., self.cont_v] = np.arctan2(
            configuration[..., self.sin_q], configuration[..., self.cos_q]
        )
        return out
