"""Arms with a payload, each a model of its own, stepped by ABA: :class:`PayloadArms`.

The arms are stacked side by side in Pinocchio models of at most :data:`STACK_ARMS` arms
(:func:`stacked_model`, each arm a subtree of the universe), so one ABA call steps a block;
each arm's ``q̈`` is its own model's to the last bit. A model ``pin.appendModel`` refuses, or
one arm alone, takes one ``pin.aba`` call per arm.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..model.batch import ABA_CONVENTION

__all__ = ["STACK_ARMS", "PayloadArms", "stacked_model"]

#: Payload arms per stacked model. One ABA call per block: 6 Panda arms took 3.7 µs per
#: arm against 3.5 µs for 32 in one model, and 4.2 µs for blocks of 4, while the memory of
#: a stack's Data grows faster than its arm count (6 arms: 6 MB; 32: 0.7 GB; 64: 5 GB) —
#: measured on this project's 2-core machine (docs/performance.md).
STACK_ARMS = 6


class PayloadArms:
    """``K`` arms, each with a model of its own, whose ``q̈`` one call gives.

    Parameters
    ----------
    models, datas : sequence of pin.Model, sequence of pin.Data
        One per arm, all of one robot's joints (``nq`` configuration and ``nv`` velocity
        coordinates each); the Datas may be shared.
    """

    def __init__(self, models: Sequence[pin.Model], datas: Sequence[pin.Data]) -> None:
        self.models = list(models)
        self.datas = list(datas)
        #: ``(rows, model, data)`` per block of arms, or None: one call per arm.
        self.stacks: list[tuple[slice, pin.Model, pin.Data]] | None = None
        if len(self.models) > 1:
            try:  # blocks of STACK_ARMS arms: a stack's Data grows faster than its arm count
                self.stacks = [
                    (rows, *stacked_model(self.models[rows]))
                    for rows in _blocks(len(self.models), STACK_ARMS)
                ]
            except (ValueError, RuntimeError):  # a model appendModel refuses: arm by arm
                self.stacks = None
        # Each block's slices of the flat (K nq,) configurations and (K nv,) velocities.
        nq, nv = (self.models[0].nq, self.models[0].nv) if self.models else (0, 0)
        self._flat = [
            (slice(r.start * nq, r.stop * nq), slice(r.start * nv, r.stop * nv), m, d)
            for r, m, d in self.stacks or ()
        ]

    def __len__(self) -> int:
        return len(self.models)

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``q̈`` ``(K, nv)`` of every arm at ``q`` ``(K, nq)``, ``q̇`` ``(K, nv)`` under ``τ``.

        A block's arguments are slices of the flat arrays (one reshape of each, not a copy
        per block), and its ``q̈`` goes into one flat output: the values of one call per
        block's rows, so the same bits.
        """
        if len(self.models) == 1:  # one arm: its own call, no list to convert
            return pin.aba(self.models[0], self.datas[0], q[0], dq[0], tau[0], ABA_CONVENTION)[None]
        if self.stacks is None:
            arms = zip(self.models, self.datas, q, dq, tau, strict=True)
            return np.array([pin.aba(m, d, *x, ABA_CONVENTION) for m, d, *x in arms])
        qf = np.ascontiguousarray(q).reshape(-1)
        vf = np.ascontiguousarray(dq).reshape(-1)
        ff = np.ascontiguousarray(tau).reshape(-1)
        out = np.empty(vf.size)
        for rows_q, rows_v, model, data in self._flat:
            out[rows_v] = pin.aba(model, data, qf[rows_q], vf[rows_v], ff[rows_v], ABA_CONVENTION)
        return out.reshape(dq.shape)


def _blocks(count: int, size: int) -> list[slice]:
    """``count`` rows in consecutive blocks of at most ``size``."""
    return [slice(i, min(i + size, count)) for i in range(0, count, size)]


def stacked_model(models: Sequence[pin.Model]) -> tuple[pin.Model, pin.Data]:
    """``K`` arms side by side in one model, each a subtree of the universe, and its Data.

    The configuration is the arms' configurations one after the other (``(K nq,)``), and so
    are the velocity and the torque: one ABA call of the stacked model gives every arm's
    ``q̈``. Each arm's bodies keep their own inertias (``pin.appendModel`` merges the fixed
    bodies again, in an order that rounds one link's inertia differently) and the arms'
    gravity (``appendModel`` gives Pinocchio's default 9.81 m/s²), so each arm's
    ``q̈`` is its own model's to the last bit: its subtree shares no arithmetic with the
    others (tested).
    """
    copies = []
    for k, model in enumerate(models):
        copy = pin.Model(model)
        for i in range(len(copy.frames)):  # appendModel refuses repeated frame names, and
            frame = copy.frames[i]  # a URDF may name a joint's frame as a body's (z1)
            frame.name = f"arm{k}/{i}/{frame.name}"
            copy.frames[i] = frame
        for i in range(1, len(copy.names)):
            copy.names[i] = f"arm{k}/{copy.names[i]}"
        copies.append(copy)
    while len(copies) > 1:  # pairwise, in order: K log K joints copied, not K²
        pairs = zip(copies[::2], copies[1::2], strict=False)
        merged = [pin.appendModel(a, b, 0, pin.SE3.Identity()) for a, b in pairs]
        copies = merged + ([copies[-1]] if len(copies) % 2 else [])
    stack = copies[0]
    stack.gravity = models[0].gravity  # appendModel's result has Pinocchio's default 9.81
    if any(not np.array_equal(m.gravity.vector, stack.gravity.vector) for m in models):
        raise InvalidInputError("arms stacked in one model must share one gravity")
    offset = 0
    for model in models:
        for j in range(1, model.njoints):
            stack.inertias[offset + j] = model.inertias[j]
        offset += model.njoints - 1
    return stack, stack.createData()
