"""Inverse kinematics along a path: closed-loop IK (CLIK) on Pinocchio, sample after sample.

Each pose of the path is solved by Newton steps with a damped pseudo-inverse, started from
the solution at the previous sample (the first from the start configuration), so that the
joint path is continuous and, on a redundant arm, stays near the start's branch. With the
orientation (6 task rows), the error is ``log6(ᶠM_d)`` of the frame's pose to the desired
one in the frame's local coordinates and the Jacobian ``−Jlog6(ᶠM_d⁻¹) J_local``, as in
Pinocchio's own IK example; without it (3 rows), the world position error and the rows of
``J`` in world-aligned axes. The damping ``λ = λ₀ + μ‖e‖²`` (Levenberg–Marquardt) vanishes
as the error does, so a converged solution is the exact one, and each step is capped at
:data:`MAX_STEP`, so that a far start does not jump across the workspace.

Why this and not pink's QP: ``docs/task_space.md`` ("Which inverse kinematics") gives the
measurement; in short, along a dense path both reach the pose, this one to 1e-12 m in a few
Newton steps per sample without a QP solver, and a joint-limit constraint would only hide
the refusal the reference must make when a limit is in the way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model import Robot

__all__ = ["MAX_STEP", "IkSolution", "frame_position", "solve_path"]

#: Largest joint step of one Newton iteration [rad or m]: a far first pose is approached in
#: several steps instead of one that the linearisation cannot predict.
MAX_STEP = 0.5

#: Damping of the pseudo-inverse: ``λ = DAMPING_FLOOR + DAMPING_GAIN ‖e‖²``. The floor keeps
#: ``J Jᵀ + λI`` invertible at a singularity; it moves a converged solution by ~λ/σ² (1e-12
#: against σ² ≥ 1e-4 where a path is accepted: far below the tolerance).
DAMPING_FLOOR = 1e-12
DAMPING_GAIN = 1e-3


@dataclass(frozen=True)
class IkSolution:
    """Joint positions along a path and how well they reach it.

    Attributes
    ----------
    q : (K, n)
        Joint positions [rad or m] at the path's samples.
    position_error : (K,)
        Distance from the frame to the desired position [m] at the solution.
    orientation_error : (K,)
        Angle from the frame's orientation to the desired one [rad] (0 without orientation).
    sigma_min : (K,)
        Smallest of the ``min(rows, n)`` singular values of the frame's Jacobian (6 or 3
        rows, world-aligned) at the solution [m/rad for its translation rows, 1 for its
        rotation rows]: 0 where the arm loses a direction it had.
    iterations : (K,)
        Newton iterations taken at each sample.
    """

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    sigma_min: np.ndarray
    iterations: np.ndarray


def frame_position(
    robot: Robot, q: np.ndarray | None = None, frame: str | None = None
) -> np.ndarray:
    """Where a frame is in the world ``(3,)`` [m] at ``q`` ``(n,)`` [rad or m].

    ``q`` defaults to the robot's home pose (the middle of its limits without one), where a
    task reference's IK starts by default; ``frame`` to the tool frame. A convenient origin
    for a path: ``TaskPath.circle(frame_position(robot) - [0.1, 0, 0], 0.1, 0.1)``.
    """
    from .reference_input import default_reference

    q = np.array(default_reference(robot).offset if q is None else q, dtype=float)
    frame_id = robot.frame_id(frame if frame is not None else robot.end_effector_frame())
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.configuration(q))
    return np.array(pin.updateFramePlacement(robot.model, data, frame_id).translation)


def solve_path(
    robot: Robot,
    frame_id: int,
    positions: np.ndarray,
    rotations: np.ndarray | None,
    q_start: np.ndarray,
    *,
    tolerance: float = 1e-11,
    max_iterations: int = 200,
) -> IkSolution:
    """Solve the IK at every sample of a path, each from the previous solution.

    Parameters
    ----------
    robot : Robot
        The arm (its nominal model: the kinematics are not uncertain).
    frame_id : int
        The frame that follows the path.
    positions : (K, 3)
        Desired positions of the frame in the world [m].
    rotations : (K, 3, 3) or None
        Desired orientations; None: position only (3 task rows).
    q_start : (n,)
        Where the first sample's iterations start [rad or m].
    tolerance : float
        Stop a sample when ``‖e‖`` is below this [m and rad].
    max_iterations : int
        Newton iterations per sample at most; a sample that does not converge keeps its best
        iterate and its error says how far it stays.

    Returns
    -------
    IkSolution
    """
    model, data = robot.model, robot.model.createData()
    K, n = positions.shape[0], robot.n
    rows = 6 if rotations is not None else 3
    out_q = np.empty((K, n))
    pos_err, ang_err = np.empty(K), np.zeros(K)
    sigma, iters = np.empty(K), np.zeros(K, dtype=int)
    q = np.array(q_start, dtype=float)
    eye = np.eye(rows)
    for k in range(K):
        desired = pin.SE3(rotations[k] if rotations is not None else np.eye(3), positions[k])
        best_q, best = q.copy(), np.inf
        for it in range(max_iterations + 1):
            err, J = _error_and_jacobian(robot, model, data, q, frame_id, desired, rotations)
            norm = float(np.linalg.norm(err))
            if norm < best:
                best_q, best = q.copy(), norm
            if norm < tolerance or it == max_iterations:
                break
            damping = DAMPING_FLOOR + DAMPING_GAIN * norm * norm
            step = -J.T @ np.linalg.solve(J @ J.T + damping * eye, err)
            size = float(np.max(np.abs(step)))
            if size > MAX_STEP:
                step *= MAX_STEP / size
            q = q + step
        q = best_q
        iters[k] = it
        c = robot.configuration(q)
        pin.forwardKinematics(model, data, c)
        placement = pin.updateFramePlacement(model, data, frame_id)
        pos_err[k] = float(np.linalg.norm(placement.translation - positions[k]))
        if rotations is not None:
            ang_err[k] = float(np.linalg.norm(pin.log3(placement.rotation.T @ rotations[k])))
        J_world = pin.computeFrameJacobian(model, data, c, frame_id, pin.LOCAL_WORLD_ALIGNED)
        J_task = J_world if rotations is not None else J_world[:3]
        sigma[k] = float(np.linalg.svd(J_task, compute_uv=False)[-1])
        out_q[k] = q
    return IkSolution(out_q, pos_err, ang_err, sigma, iters)


def _error_and_jacobian(
    robot: Robot,
    model: pin.Model,
    data: pin.Data,
    q: np.ndarray,
    frame_id: int,
    desired: pin.SE3,
    rotations: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Task error ``e`` (6 or 3,) and its Jacobian ``∂e/∂q`` (6 or 3, n) at ``q``."""
    c = robot.configuration(q)
    pin.forwardKinematics(model, data, c)
    placement = pin.updateFramePlacement(model, data, frame_id)
    if rotations is not None:
        iMd = placement.actInv(desired)
        err = pin.log6(iMd).vector
        J = pin.computeFrameJacobian(model, data, c, frame_id, pin.LOCAL)
        return err, -pin.Jlog6(iMd.inverse()) @ J
    err = placement.translation - desired.translation
    J = pin.computeFrameJacobian(model, data, c, frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    return err, J
