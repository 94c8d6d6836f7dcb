"""A generated n-link serial chain (any n), for scaling studies.

``nlink_chain_urdf(n)`` writes the URDF of a vertical chain of ``n`` revolute joints whose axes
alternate between ``z`` (twist) and ``y`` (bend), so that the chain moves in 3-D and every
joint but the first carries gravity; ``load_chain(n)`` loads it as a :class:`Robot`. The
links are solid cylinders; by default the chain is 1 m long and weighs 10 kg whatever ``n``,
so that chains of different lengths are comparable arms, not ever larger ones.
"""

from __future__ import annotations

import hashlib
import math
import os
import secrets
import tempfile
from pathlib import Path

from ..errors import InvalidInputError
from .load import load_robot
from .provenance import RobotSource
from .robot import Robot

__all__ = ["load_chain", "nlink_chain_urdf"]

#: Largest chain we generate (the scaling study goes to 30).
MAX_LINKS = 200


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise InvalidInputError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def nlink_chain_urdf(
    n: int,
    *,
    length: float = 1.0,
    mass: float = 10.0,
    radius: float = 0.04,
    effort: float = 200.0,
    velocity: float = 3.0,
    name: str | None = None,
) -> str:
    """The URDF text of an ``n``-joint serial chain with alternating ``z``/``y`` axes.

    Parameters
    ----------
    n : int
        Number of revolute joints, 1 <= n <= 200.
    length : float
        Total length of the chain [m], split evenly between the links.
    mass : float
        Total mass [kg], split evenly; each link is a solid cylinder of ``radius`` [m] with
        its centre of mass at mid-length.
    radius : float
        Link radius [m] (inertia and visuals).
    effort, velocity : float
        Joint effort [N·m] and velocity [rad/s] limits written to the URDF; position limits
        are ±π rad.
    name : str, optional
        Robot name (default ``chain<n>``).

    Returns
    -------
    str
        A URDF document: ``base_link``, links ``link1..link<n>``, joints ``joint1..joint<n>``
        (joint ``i`` turns about ``z`` for odd ``i``, about ``y`` for even ``i``) and a fixed
        ``flange`` frame at the tip.
    """
    if not (isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= MAX_LINKS):
        raise InvalidInputError(f"n must be an integer in [1, {MAX_LINKS}], got {n!r}")
    length = _positive("length", length)
    mass = _positive("mass", mass)
    radius = _positive("radius", radius)
    effort = _positive("effort", effort)
    velocity = _positive("velocity", velocity)
    robot = name or f"chain{n}"
    l_i = length / n
    m_i = mass / n
    i_xx = m_i * (3.0 * radius**2 + l_i**2) / 12.0  # solid cylinder about its centre
    i_zz = m_i * radius**2 / 2.0
    colours = ("0.85 0.45 0.1 1", "0.2 0.4 0.8 1")
    parts = [f'<?xml version="1.0"?>\n<robot name="{robot}">']
    parts.append(
        '  <link name="base_link">\n'
        '    <visual><geometry><box size="0.2 0.2 0.05"/></geometry>'
        '<material name="base"><color rgba="0.3 0.3 0.3 1"/></material></visual>\n'
        "  </link>"
    )
    for i in range(1, n + 1):
        parent = "base_link" if i == 1 else f"link{i - 1}"
        z0 = 0.025 if i == 1 else l_i
        axis = "0 0 1" if i % 2 else "0 1 0"
        parts.append(
            f'  <joint name="joint{i}" type="revolute">\n'
            f'    <parent link="{parent}"/><child link="link{i}"/>\n'
            f'    <origin xyz="0 0 {z0:.9g}" rpy="0 0 0"/><axis xyz="{axis}"/>\n'
            f'    <limit lower="{-math.pi:.9f}" upper="{math.pi:.9f}" effort="{effort:g}" '
            f'velocity="{velocity:g}"/>\n'
            "  </joint>"
        )
        parts.append(
            f'  <link name="link{i}">\n'
            f'    <inertial><origin xyz="0 0 {l_i / 2:.9g}"/><mass value="{m_i:.9g}"/>'
            f'<inertia ixx="{i_xx:.9g}" ixy="0" ixz="0" iyy="{i_xx:.9g}" iyz="0" '
            f'izz="{i_zz:.9g}"/></inertial>\n'
            f'    <visual><origin xyz="0 0 {l_i / 2:.9g}"/><geometry>'
            f'<cylinder radius="{radius:.9g}" length="{l_i:.9g}"/></geometry>'
            f'<material name="c{i % 2}"><color rgba="{colours[i % 2]}"/></material></visual>\n'
            "  </link>"
        )
    parts.append(
        f'  <joint name="flange_joint" type="fixed">\n    <parent link="link{n}"/>'
        f'<child link="flange"/><origin xyz="0 0 {l_i:.9g}"/>\n  </joint>\n'
        '  <link name="flange"/>\n</robot>\n'
    )
    return "\n".join(parts)


def load_chain(n: int, *, gravity: float = 9.81, **kwargs: float | str) -> Robot:
    """Load the generated ``n``-joint chain as a :class:`Robot` (see :func:`nlink_chain_urdf`).

    The URDF is written once per set of parameters to a cache folder under the system's
    temporary directory (the visualiser reloads it from there).

    Parameters
    ----------
    n : int
        Number of joints.
    gravity : float
        Gravity along −z [m/s²].
    **kwargs
        Passed to :func:`nlink_chain_urdf` (``length``, ``mass``, ``radius``, ``effort``,
        ``velocity``, ``name``).

    Returns
    -------
    Robot
        Named ``chain<n>`` (or ``name``).
    """
    text = nlink_chain_urdf(n, **kwargs)  # type: ignore[arg-type]
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    folder = Path(tempfile.gettempdir()) / "afbdsc_nlink_chains"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"chain{n}_{digest}.urdf"
    if not path.is_file() or path.read_text() != text:
        # A temporary file of this process only: two processes writing the same chain never
        # write one file, and parallel loaders never see half a file.
        tmp = path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")
        try:
            tmp.write_text(text)
            tmp.replace(path)
        finally:
            tmp.unlink(missing_ok=True)
    robot = load_robot(path, gravity=gravity)
    robot.name = str(kwargs.get("name") or f"chain{n}")
    # Recorded by its parameters, not by the cached file (which a cleaner may delete).
    robot.source = RobotSource(
        kind="nlink_chain", gravity=robot.source.gravity if robot.source else None,
        parameters={"n": n, **kwargs},
    )  # fmt: skip
    return robot
