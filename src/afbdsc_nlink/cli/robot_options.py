"""The robot options every command that loads an arm takes, and the ``Robot`` they load.

:func:`add_robot_options` registers ``--robot``, ``--chain ROOT,TIP``, ``--lock JOINT,...``
and ``--package-dir DIR``; :func:`load_options` turns them into ``load_robot``'s keyword
arguments and :func:`load_robot_of` loads the arm. Building the options imports nothing
heavy; the readers import the library when a command runs.
"""

from __future__ import annotations

import argparse
import logging
import warnings
from typing import Any

from ..errors import InvalidInputError, MimicJointWarning
from .logs import CLI_LOGGER

__all__ = ["add_robot_options", "load_options", "load_robot_of"]

_log = logging.getLogger(CLI_LOGGER)


def add_robot_options(parser: argparse.ArgumentParser, *, default: str) -> None:
    """``--robot``, ``--chain ROOT,TIP``, ``--lock JOINT,...``, ``--package-dir DIR``."""
    group = parser.add_argument_group("robot")
    group.add_argument(
        "--robot",
        default=default,
        help=f"two_link, an example-robot-data name or a URDF path (default {default}; "
        "afbdsc-nlink robots lists ours)",
    )
    group.add_argument(
        "--chain",
        default=None,
        metavar="ROOT,TIP",
        help="cut an arm out of a bigger robot: keep the joints from link ROOT down to link "
        "TIP, lock the rest and weld ROOT to the world (floating-base robots need it; "
        "afbdsc-nlink robots lists ours; default: the whole robot)",
    )
    group.add_argument(
        "--lock",
        default=None,
        metavar="JOINT,...",
        help="joints to lock at their neutral position, comma-separated (default: none, "
        "Panda's fingers by name; mimic joints are always locked)",
    )
    group.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder where package:// URIs of the URDF are resolved (repeatable; default: "
        "none besides the URDF's own folder)",
    )


def load_options(args: argparse.Namespace) -> dict[str, Any]:
    """``load_robot`` options of ``--lock``, ``--chain`` and ``--package-dir``."""
    options: dict[str, Any] = {"package_dirs": list(args.package_dir)}
    if args.lock is not None:
        options["locked_joints"] = [j.strip() for j in args.lock.split(",") if j.strip()]
    if args.chain is not None:
        links = [link.strip() for link in args.chain.split(",")]
        if len(links) != 2 or not all(links):
            raise InvalidInputError(
                f"--chain {args.chain!r} must be two link names ROOT,TIP, e.g. "
                "--chain torso_2_link,arm_left_7_link"
            )
        options["chain"] = (links[0], links[1])
    return options


def load_robot_of(args: argparse.Namespace, program: str) -> Any:
    """The ``Robot`` of ``--robot``, ``--chain``, ``--lock``, ``--package-dir``.

    Its notes (the mimic joints locked, ...) are logged once each (INFO) as
    ``afbdsc-nlink PROGRAM: note: robot NAME: ...``, instead of as warnings.
    """
    from ..model import load_robot

    options = load_options(args)
    with warnings.catch_warnings():
        # The mimic joints locked are in the robot's notes, logged once below.
        warnings.simplefilter("ignore", MimicJointWarning)
        robot = load_robot(args.robot, **options)
    for note in robot.notes:
        _log.info("afbdsc-nlink %s: note: robot %s: %s", program, robot.name, note)
    return robot
