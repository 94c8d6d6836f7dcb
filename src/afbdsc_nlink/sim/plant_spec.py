"""One plant, described once: what every engine builds, from a draw and ``track``'s shorthands.

A run's plant is said in two vocabularies: an :class:`~afbdsc_nlink.sim.uncertainty.Uncertainty`
draw (``inertia_scale``, ``payload``, ``disturbance``, ``viscous_friction``, ...) and the
shorthands of ``track`` (``model_error``, ``disturbance``, ``friction``). :func:`plant_specs`
turns both into :class:`PlantSpec` (one per plant), and is the one place that refuses a
shorthand beside the draw's field it stands for; both engines (``pinocchio``:
:func:`~afbdsc_nlink.sim.plant.pinocchio_plants`, ``mujoco``:
:func:`~afbdsc_nlink.sim.mujoco_engine.mujoco_plants`) build their plants from the specs alone.

The rules of a run's start, beside it: :func:`start_offsets` (the draws' ``q0_error``, checked
once for a run and a study) and :func:`refuse_friction` (the engines that do not model our joint
friction say so in one message).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .._validate import choice
from ..errors import InvalidInputError
from ..model import NominalModel
from .disturbance import SineDisturbance
from .loop import DIVERGENCE_BOUND
from .uncertainty import (
    Friction,
    ModelError,
    PlantDraw,
    disturbance_function,
    friction_parts,
    model_error_parts,
)

__all__ = ["PlantSpec", "plant_specs", "refuse_friction", "start_offsets"]


@dataclass(frozen=True)
class PlantSpec:
    """One plant: a draw plus what only ``track``'s shorthands say (checked by :func:`plant_specs`).

    Attributes
    ----------
    draw : PlantDraw
        The sampled fields (a number ``disturbance`` shorthand is its amplitude here).
    model_error : float, (δM, δh), NominalModel or None
        ``track``'s ``model_error`` as given (None beside a draw's inertia scale or payload).
    shape : callable t -> (n,), optional
        The disturbance's shape, scaled by ``draw.disturbance``; None: the paper's ``sin 2t``.
    friction : (b, f_c) of n floats each, optional
        ``track``'s ``friction`` per joint [N·m·s/rad, N·m], replacing the draw's scalars
        (stored as tuples: a spec compares and hashes as plain data).
    disturbance_level : {"acceleration", "torque"}
        Where the disturbance enters (``f = M0(q) d`` or ``f = d``).
    """

    draw: PlantDraw = field(default_factory=PlantDraw)
    model_error: ModelError = None
    shape: Callable[[float], np.ndarray] | None = None
    friction: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    disturbance_level: Literal["acceleration", "torque"] = "acceleration"

    def __post_init__(self) -> None:
        if not isinstance(self.draw, PlantDraw):
            raise InvalidInputError(
                f"PlantSpec draw must be a PlantDraw, got {type(self.draw).__name__}",
                field="draw", value=self.draw,
            )  # fmt: skip
        choice("disturbance_level", self.disturbance_level, ("acceleration", "torque"))
        if self.friction is not None:
            b, fc = (tuple(float(x) for x in np.ravel(v)) for v in self.friction)
            object.__setattr__(self, "friction", (b, fc))

    @property
    def has_friction(self) -> bool:
        """Whether the plant's joints have friction (the shorthand's or the draw's)."""
        return self.friction is not None or bool(
            self.draw.viscous_friction or self.draw.coulomb_friction
        )


def plant_specs(
    nominal: NominalModel,
    draws: Sequence[PlantDraw] | None,
    *,
    model_error: ModelError = None,
    disturbance: Any = None,
    disturbance_level: Literal["acceleration", "torque"] = "acceleration",
    friction: Friction | tuple[float, float] | None = None,
) -> tuple[PlantSpec, ...]:
    """The plants that draws and/or ``track``'s shorthands describe, one :class:`PlantSpec` each.

    ``draws=None`` is one plant of the shorthands alone. One draw may come with them: a number
    ``disturbance`` is the draw's amplitude of the paper's ``sin 2t``, a function the
    disturbance itself (its amplitude 1) or, with a draw, its shape scaled by the draw's
    amplitude (as in a study's batch). Many draws (a study's batch) take a disturbance function
    at most.

    Raises
    ------
    InvalidInputError
        A shorthand beside the draw's field it stands for (naming both, ``.field`` the
        shorthand), a bad shorthand, or a shorthand of one run beside many draws.
    """
    choice("disturbance_level", disturbance_level, ("acceleration", "torque"))
    n = int(nominal.n)
    if draws is not None and len(draws) != 1:
        shorthands = {"model_error": model_error, "friction": friction, "disturbance": disturbance}
        given = [k for k, v in shorthands.items() if v is not None and not callable(v)]
        if given:  # a disturbance function is the batch's shape
            raise InvalidInputError(
                "a batch of plants is described by its draws; model_error, friction and a "
                "disturbance amplitude belong to one run",
                field=given[0], value=shorthands[given[0]],
            )  # fmt: skip
        return tuple(PlantSpec(d, None, disturbance, None, disturbance_level) for d in draws)
    draw = None if draws is None else draws[0]
    fields: dict[str, float] = {} if draw is None else dict(vars(draw))
    error = model_error_parts(model_error)  # validated: δ, (δM, δh) > −1, or a model
    if error is not None:
        if fields.get("inertia_scale", 1.0) != 1.0 or fields.get("payload", 0.0) != 0.0:
            raise InvalidInputError(
                "Give either model_error or the uncertainty's inertia_scale/payload, not both",
                field="model_error", value=model_error,
            )  # fmt: skip
        if isinstance(error, NominalModel) and int(error.n) != n:
            raise InvalidInputError(
                f"true_model has n = {error.n} joints, the nominal model has {n}",
                field="model_error", value=model_error,
            )  # fmt: skip
    shape = None
    if disturbance is not None:
        function = disturbance_function(disturbance, n)  # a number: the paper's sine
        if isinstance(function, SineDisturbance) and not callable(disturbance):
            if fields.get("disturbance", 0.0) != 0.0:
                raise InvalidInputError(
                    "Give either disturbance or the uncertainty's disturbance amplitude, not "
                    "both",
                    field="disturbance", value=disturbance,
                )  # fmt: skip
            fields["disturbance"] = float(function.amplitude[0])
        else:
            shape = function
            if draw is None:  # a function alone is the disturbance itself
                fields["disturbance"] = 1.0
            # with a draw, a function is the shape and the draw's amplitude scales it (0: none)
    parts = friction_parts(friction, n)  # (b, f_c) (n,) each, validated
    if parts is not None and (
        fields.get("viscous_friction", 0.0) or fields.get("coulomb_friction", 0.0)
    ):
        raise InvalidInputError(
            "Give either friction or the uncertainty's viscous/coulomb friction, not both",
            field="friction", value=friction,
        )  # fmt: skip
    per_joint = None if parts is None else (tuple(parts[0].tolist()), tuple(parts[1].tolist()))
    return (PlantSpec(PlantDraw(**fields), model_error, shape, per_joint, disturbance_level),)


def refuse_friction(engine: str, field: str, value: Any) -> None:
    """Refuse joint friction on ``engine``, which does not model it (its registry entry says so).

    Raises
    ------
    InvalidInputError
        Always, with ``.field`` = ``field`` (``"friction"``, ``"uncertainty.viscous_friction"``).
    """
    raise InvalidInputError(
        f"friction is modelled by the pinocchio engine's plant only, not by {engine!r}; use "
        "engine='pinocchio' (MuJoCo's own dof_damping/frictionloss are not mapped); got "
        f"{field} = {value!r}",
        field=field, value=value,
    )  # fmt: skip


def start_offsets(
    q_d0: np.ndarray, draws: Sequence[PlantDraw], q0: Any = None, *, bound: float | None = None
) -> np.ndarray:
    """Each run's ``q0_error`` ``(R,)`` [rad]: ``q(0) = q_d(0) + q0_error``, checked once.

    Parameters
    ----------
    q_d0 : (n,)
        The reference at ``t = 0`` [rad].
    draws : sequence of R PlantDraw
    q0 : (n,), optional
        A run's own ``q(0)``: refused beside a draw's ``q0_error``.
    bound : float, optional
        The divergence bound ``|q| <`` [rad] (default :data:`DIVERGENCE_BOUND`, the loop's).

    Raises
    ------
    InvalidInputError
        ``q0`` beside a ``q0_error`` (``.field`` ``"q0"``), or a ``q(0)`` outside the bound
        (``.field`` ``"uncertainty.q0_error"``).
    """
    limit = DIVERGENCE_BOUND if bound is None else bound
    offsets = np.array([d.q0_error for d in draws], dtype=float)
    if q0 is not None and np.any(offsets != 0.0):
        raise InvalidInputError(
            "Give either q0 or the uncertainty's q0_error, not both", field="q0", value=q0
        )
    start = np.abs(np.asarray(q_d0, dtype=float)[None, :] + offsets[:, None])
    if np.any(start >= limit):
        i = int(np.argmax(np.max(start, axis=1)))
        which = f"run {i}: " if len(draws) > 1 else ""  # one run: nothing to tell apart
        raise InvalidInputError(
            f"{which}q0_error = {offsets[i]:g} rad puts q(0) outside the divergence bound "
            f"|q| < {limit:g} (raise divergence_bound if meant)",
            field="uncertainty.q0_error", value=offsets[i],
        )  # fmt: skip
    return offsets
