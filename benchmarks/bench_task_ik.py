"""Which inverse kinematics for a task path (our CLIK or pink's QP), and which timing (toppra).

For each target path (UR5 and Panda: a 10 cm circle and a 30 cm line at 0.1 m/s, sampled
every 10 ms), both solve the pose at every sample from the previous solution:

- ``clik``: :func:`afbdsc_nlink.sim.inverse_kinematics.solve_path` (Newton steps with a
  damped pseudo-inverse until ‖log6‖ < 1e-11);
- ``pink``: ``pink.solve_ik`` with a ``FrameTask`` (position and orientation cost 1), the
  URDF's configuration and velocity limits, the ``daqp`` QP solver, and ``dt`` the path's
  sample spacing, iterated at each sample as CLIK is (up to 200 QP steps, until the pose
  error is below 1e-11 or stops falling).

Prints, per path and solver, the wall time, the QP or Newton steps per sample, and the
largest position [m] and orientation [rad] error left at a sample. Then the time-optimal
parameterisation of the UR5 circle's joint path by toppra (URDF velocity limits, 5 rad/s²)
against the path's own timing at 0.1 m/s: its duration and the tool's speed along it. Needs
``pin-pink``, ``daqp`` and ``toppra`` (``pip install "afbdsc-nlink[task-bench]"``).

Run: ``python benchmarks/bench_task_ik.py``
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

import afbdsc_nlink as A
from afbdsc_nlink.sim.inverse_kinematics import solve_path

TOL = 1e-11
MAX_STEPS = 200


def samples(robot, path, dt=0.01):
    count = int(np.ceil(path.duration / dt)) + 1
    t = np.linspace(0.0, path.duration, count)
    q0 = np.array(A.default_reference(robot).offset)
    data = robot.model.createData()
    frame_id = robot.frame_id(robot.end_effector_frame())
    pin.forwardKinematics(robot.model, data, robot.configuration(q0))
    held = np.array(pin.updateFramePlacement(robot.model, data, frame_id).rotation)
    return path.position(t)[0], np.broadcast_to(held, (count, 3, 3)).copy(), q0, frame_id, dt


def run_pink(robot, positions, rotations, q0, frame_id, dt):
    import pink
    from pink.limits import ConfigurationLimit, VelocityLimit
    from pink.tasks import FrameTask

    model = robot.model
    frame = model.frames[frame_id].name
    configuration = pink.Configuration(model, model.createData(), np.array(q0))
    task = FrameTask(frame, position_cost=1.0, orientation_cost=1.0)
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    steps, pos_err, ang_err = [], [], []
    for p, R in zip(positions, rotations, strict=True):
        target = pin.SE3(R, p)
        task.set_target(target)
        best, count = np.inf, 0
        for count in range(1, MAX_STEPS + 1):  # noqa: B007 - the count is reported
            v = pink.solve_ik(configuration, [task], dt, solver="daqp", limits=limits)
            configuration.integrate_inplace(v, dt)
            error = float(np.linalg.norm(task.compute_error(configuration)))
            if error < TOL or error >= best:
                break
            best = error
        placement = configuration.get_transform_frame_to_world(frame)
        pos_err.append(np.linalg.norm(placement.translation - p))
        ang_err.append(np.linalg.norm(pin.log3(placement.rotation.T @ R)))
        steps.append(count)
    return np.mean(steps), max(pos_err), max(ang_err)


def main() -> None:
    for name in ("ur5", "panda"):
        robot = A.load_robot(name)
        p0 = A.frame_position(robot)
        for kind, path in (
            ("circle", A.TaskPath.circle(p0 - [0.1, 0, 0], 0.1, 0.1)),
            ("line", A.TaskPath.line(p0, p0 + [0, 0.3, 0], 0.1)),
        ):
            positions, rotations, q0, frame_id, dt = samples(robot, path)
            start = time.perf_counter()
            ik = solve_path(robot, frame_id, positions, rotations, q0)
            clik = time.perf_counter() - start
            print(
                f"{name:6s} {kind:6s} {len(positions)} samples  clik: {clik:6.2f} s, "
                f"{ik.iterations.mean():5.2f} steps/sample, max error "
                f"{ik.position_error.max():.1e} m, {ik.orientation_error.max():.1e} rad"
            )
            start = time.perf_counter()
            steps, pos, ang = run_pink(robot, positions, rotations, q0, frame_id, dt)
            took = time.perf_counter() - start
            print(
                f"{'':14s}{len(positions)} samples  pink: {took:6.2f} s, {steps:5.2f} "
                f"steps/sample, max error {pos:.1e} m, {ang:.1e} rad"
            )
    toppra_circle()


def toppra_circle() -> None:
    import toppra
    import toppra.algorithm
    import toppra.constraint

    from afbdsc_nlink.results.task_metrics import frame_path

    toppra.setup_logging("WARNING")
    robot = A.load_robot("ur5")
    path = A.TaskPath.circle(A.frame_position(robot) - [0.1, 0, 0], 0.1, 0.1, acceleration=50.0)
    ref = A.task_reference(robot, path)
    start = time.perf_counter()
    spline = toppra.SplineInterpolator(np.linspace(0.0, 1.0, ref.knots.size), ref.q_knots)
    vmax, amax = np.asarray(robot.velocity_limit), np.full(robot.n, 5.0)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.c_[-vmax, vmax]),
        toppra.constraint.JointAccelerationConstraint(np.c_[-amax, amax]),
    ]
    trajectory = toppra.algorithm.TOPPRA(
        constraints, spline, parametrizer="ParametrizeConstAccel"
    ).compute_trajectory()
    took = time.perf_counter() - start
    t = np.linspace(0.0, trajectory.duration, 2000)
    xyz = frame_path(robot, trajectory(t), robot.end_effector_frame())
    speed = np.linalg.norm(np.diff(xyz, axis=0), axis=1) / np.diff(t)
    print(
        f"ur5 circle, toppra: {took:.2f} s, {trajectory.duration:.3f} s long (the path at "
        f"0.1 m/s: {path.duration:.3f} s); tool speed mean {speed.mean():.3f}, max "
        f"{speed.max():.3f} m/s; joint acceleration piecewise constant"
    )


if __name__ == "__main__":
    main()
