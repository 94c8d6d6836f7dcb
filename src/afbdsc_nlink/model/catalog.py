"""The robots that load by name: how many joints, and the arm cut out of the bigger ones.

:func:`list_robots` is the catalog of the names :func:`~afbdsc_nlink.model.load.load_robot`
takes that are arms a user would reach for: the built-in Table 1 arm, example-robot-data's
fixed-base arms, and an arm cut out (``chain``) of its humanoids, legged and mobile
manipulators and of the trees with two arms. ``tests/test_any_urdf_catalog.py`` loads every
entry and checks its ``n``; ``examples/robots_table.py`` tracks each one.

Left out, with the reason: the hands and the whole trees (Allegro hands and
``alex_psyonic_hands`` are refused for inertias that break the triangle inequality;
``alex_*_hands``, ``tiago_dual``, ``tiago_pro`` load but are not one arm: cut one out with
``chain``), the legged robots without an arm, the SDF-only ``cassie``.

``so100`` and ``so101`` are floating-base in example-robot-data: their 5-joint arm is cut out
up to the gripper link, the jaw joint locked. ``so100``'s jaw joint and gripper link share the
name ``gripper``, a clash the loader resolves (:func:`~afbdsc_nlink.model.robot.reduce_model`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .load import load_robot
from .robot import Robot
from .sources import DEFAULT_CHAINS, default_chain

__all__ = ["DEFAULT_CHAINS", "RobotInfo", "default_chain", "list_robots"]


@dataclass(frozen=True)
class RobotInfo:
    """One robot of the catalog.

    Attributes
    ----------
    name : str
        What :func:`load_robot` takes.
    n : int
        Joints of the loaded arm.
    chain : (str, str) or None
        The ``(root_link, tip_link)`` it needs (a floating base or a tree of several arms),
        None if it loads as it is.
    locked_joints : tuple of str
        Joints locked besides what the chain locks (mimic fingers), passed with ``chain``.
    continuous : int
        How many of its joints are continuous.
    """

    name: str
    n: int
    chain: tuple[str, str] | None = None
    locked_joints: tuple[str, ...] = ()
    continuous: int = 0

    @property
    def needs_chain(self) -> bool:
        """Whether ``load_robot(name)`` alone refuses it (or loads a whole tree)."""
        return self.chain is not None

    def load(self) -> Robot:
        """``load_robot`` with this entry's chain and locked joints."""
        if self.chain is None:
            return load_robot(self.name)
        return load_robot(self.name, chain=self.chain, locked_joints=self.locked_joints)


_CATALOG: tuple[RobotInfo, ...] = (
    RobotInfo("two_link", 2),
    RobotInfo("double_pendulum", 2),
    RobotInfo("double_pendulum_simple", 2),
    RobotInfo("double_pendulum_continuous", 2, continuous=2),
    RobotInfo("finger_edu", 3),
    RobotInfo("so100", 5, DEFAULT_CHAINS["so100"]),
    RobotInfo("so101", 5, DEFAULT_CHAINS["so101"]),
    RobotInfo("ur3", 6),
    RobotInfo("ur3_limited", 6),
    RobotInfo("ur3_gripper", 6),
    RobotInfo("ur5", 6),
    RobotInfo("ur5_limited", 6),
    RobotInfo("ur5_gripper", 6),
    RobotInfo("ur10", 6),
    RobotInfo("ur10_limited", 6),
    RobotInfo("kinova", 6, continuous=3),
    RobotInfo("bravo7_no_ee", 6, continuous=3),
    RobotInfo("bravo7_gripper", 6, DEFAULT_CHAINS["bravo7_gripper"], continuous=3),
    RobotInfo("anymal_kinova", 6, DEFAULT_CHAINS["anymal_kinova"]),
    RobotInfo("b1_z1", 6, DEFAULT_CHAINS["b1_z1"]),
    RobotInfo("panda", 7),
    RobotInfo("panda_collision", 7),
    RobotInfo("xarm7", 7),
    RobotInfo("z1", 7),
    RobotInfo("talos_arm", 7),
    RobotInfo("talos", 7, DEFAULT_CHAINS["talos"]),
    RobotInfo("g1", 7, DEFAULT_CHAINS["g1"]),
    RobotInfo("pr2", 7, DEFAULT_CHAINS["pr2"], continuous=2),
    RobotInfo("tiago", 7, DEFAULT_CHAINS["tiago"]),
    RobotInfo("baxter", 7, DEFAULT_CHAINS["baxter"]),
)


def list_robots() -> tuple[RobotInfo, ...]:
    """The robots that load by name, with ``n`` and the chain they need.

    Returns
    -------
    tuple of RobotInfo
        In order of ``n``, those of one ``n`` by family (an arm loaded as it is before the
        arms cut out of bigger robots); ``info.load()`` loads one (with its chain).

    Examples
    --------
    >>> [r.name for r in list_robots() if r.needs_chain][:3]
    ['so100', 'so101', 'bravo7_gripper']
    """
    return _CATALOG
