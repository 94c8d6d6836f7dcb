"""A URDF's kinematic tree as text: the path of a chain, candidate links, the base weld.

``load_robot(..., chain=(root_link, tip_link))`` keeps the moving joints on the path from
``root_link`` down to ``tip_link``, locks every other joint and welds ``root_link`` to the
world. The path is found here on the URDF's XML (before Pinocchio parses it, so that joints
off the path, a floating one included, are locked and never checked as moving joints);
:func:`weld_root` then moves the world of the reduced Pinocchio model to ``root_link``.
"""

from __future__ import annotations

import difflib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, RobotLoadError

__all__ = ["UrdfTree", "weld_root"]


@dataclass(frozen=True)
class UrdfTree:
    """The joints of a URDF as ``name -> (type, parent link, child link)``.

    Attributes
    ----------
    joints : dict of str to (str, str, str)
        Every joint naming both its links, in file order.
    links : tuple of str
        Every link name, in file order.
    """

    joints: dict[str, tuple[str, str, str]]
    links: tuple[str, ...]

    @classmethod
    def from_root(cls, root: ET.Element) -> UrdfTree:
        """Read the ``<joint>`` and ``<link>`` elements of a parsed URDF."""
        joints: dict[str, tuple[str, str, str]] = {}
        for joint in root.findall("joint"):
            parent, child = joint.find("parent"), joint.find("child")
            pname = parent.get("link") if parent is not None else None
            cname = child.get("link") if child is not None else None
            if pname is not None and cname is not None:
                joints[joint.get("name", "?")] = (joint.get("type", "?"), pname, cname)
        links = tuple(link.get("name", "?") for link in root.findall("link"))
        return cls(joints, links)

    def parent_joint(self) -> dict[str, str]:
        """Child link -> the joint that carries it."""
        return {child: name for name, (_, _, child) in self.joints.items()}

    def root_link(self) -> str | None:
        """The link no joint carries (None if there is not exactly one)."""
        carried = {child for _, _, child in self.joints.values()}
        roots = [link for link in self.links if link not in carried]
        return roots[0] if len(roots) == 1 else None

    def moving(self, name: str) -> bool:
        """Whether joint ``name`` is not ``fixed``."""
        return self.joints[name][0] != "fixed"

    def path(self, root_link: str, tip_link: str, urdf: Path) -> list[str]:
        """The joints from ``root_link`` down to ``tip_link``, root first (fixed ones too).

        Raises
        ------
        InvalidInputError
            A link is unknown (close matches named), or ``root_link`` is not an ancestor
            of ``tip_link``.
        RobotLoadError
            The links above ``tip_link`` form a cycle (the URDF is not a tree).
        """
        for label, link in (("root_link", root_link), ("tip_link", tip_link)):
            if link not in self.links:
                close = difflib.get_close_matches(link, self.links, n=3)
                hint = f"; close matches: {close}" if close else ""
                raise InvalidInputError(
                    f"chain {label} {link!r} is not a link of URDF {urdf}{hint}"
                )
        via = self.parent_joint()
        path: list[str] = []
        link = tip_link
        seen = {link}
        while link != root_link:
            joint = via.get(link)
            if joint is None:
                hint = ""
                if root_link in self.ancestors(tip_link) or tip_link in self.ancestors(root_link):
                    hint = f"; did you mean chain=({tip_link!r}, {root_link!r})?"
                raise InvalidInputError(
                    f"chain=({root_link!r}, {tip_link!r}): link {root_link!r} is not an "
                    f"ancestor of {tip_link!r} in URDF {urdf}; expected the root link first, "
                    f"then a link below it{hint}"
                )
            path.append(joint)
            link = self.joints[joint][1]
            if link in seen:
                raise self.cycle_error(link, urdf)
            seen.add(link)
        return path[::-1]

    def cycle_error(self, link: str, urdf: Path | None) -> RobotLoadError:
        """The refusal of a URDF in which the links above ``link`` come back to ``link``."""
        via = self.parent_joint()
        cycle, joints = [link], []
        current = link
        while current in via and len(cycle) <= len(self.links):
            joints.append(via[current])
            current = self.joints[via[current]][1]
            cycle.append(current)
            if current == link:
                break
        where = f"URDF {urdf}" if urdf is not None else "URDF"
        return RobotLoadError(
            f"{where}: joints {joints} form a cycle of links {' <- '.join(cycle)}; expected a "
            "tree (each link carried by at most one joint, none above itself)"
        )

    def check_tree(self, urdf: Path | None) -> None:
        """Refuse joints that form a cycle of links, attached to the root link or not.

        A cycle apart from the root is not refused by the URDF parser (it drops the links
        it cannot reach), and would make every walk up the tree loop.

        Raises
        ------
        RobotLoadError
            Naming the joints and links of the cycle.
        """
        via = self.parent_joint()
        done: set[str] = set()
        for start in self.links:
            walk: set[str] = set()
            link = start
            while link in via and link not in done:
                if link in walk:
                    raise self.cycle_error(link, urdf)
                walk.add(link)
                link = self.joints[via[link]][1]
            done |= walk

    def ancestors(self, link: str) -> list[str]:
        """The links above ``link``, nearest first."""
        via = self.parent_joint()
        out: list[str] = []
        while link in via and len(out) <= len(self.links):
            link = self.joints[via[link]][1]
            out.append(link)
        return out

    def candidates(self, keep: int = 8, urdf: Path | None = None) -> tuple[list[str], list[str]]:
        """``(root candidates, tip candidates)``: links where the tree branches, and leaves.

        A leaf carried by a fixed joint (a sensor or tool frame) stands for the moving link
        above it, so the tips listed end moving joints. A tree that does not branch (a
        single arm on a floating base) has its root link as the root candidate.

        Raises
        ------
        RobotLoadError
            Fixed joints form a cycle of links (the URDF is not a tree).
        """
        children: dict[str, list[str]] = {}
        for name, (_, parent, _child) in self.joints.items():
            children.setdefault(parent, []).append(name)
        branches = [link for link in self.links if len(children.get(link, ())) > 1]
        top = self.root_link()
        if not branches and top is not None:
            branches = [top]
        leaves = [link for link in self.links if link not in children]
        via = self.parent_joint()
        tips = []
        for leaf in leaves:
            link, seen = leaf, {leaf}
            while link in via and not self.moving(via[link]):
                link = self.joints[via[link]][1]
                if link in seen:
                    raise self.cycle_error(link, urdf)
                seen.add(link)
            if link in via and link not in tips:
                tips.append(link)
        return branches[:keep], tips[:keep]


def weld_root(model: pin.Model, base: pin.SE3) -> None:
    """Make the frame ``base`` (a link's placement in ``model``'s world) the new world, in place.

    Every joint and frame attached to the universe is re-expressed in ``base``, and gravity
    with them (``g' = Rᵀ g``): the dynamics of the joints are unchanged (a rigid change of
    the world frame), their world is now the root link of the chain.
    """
    world = base.inverse()
    for i in range(1, model.njoints):
        if model.parents[i] == 0:
            model.jointPlacements[i] = world * model.jointPlacements[i]
    for frame in model.frames:
        if frame.parentJoint == 0:
            frame.placement = world * frame.placement
    rotation = np.asarray(base.rotation, dtype=float)
    model.gravity.linear = rotation.T @ np.asarray(model.gravity.linear, dtype=float)
