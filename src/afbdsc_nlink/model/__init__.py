"""The robot model layer: what the controller knows of the arm (eq. 2's nominal ``M0``, ``h0``).

* :class:`NominalModel`, the protocol every model implements;
* :class:`Robot` on Pinocchio, :func:`load_robot` for URDFs, example-robot-data names and the
  built-in Table 1 arm (``chain=`` cuts an arm out of a bigger robot), :func:`list_robots`
  (the names that load), :class:`Payload`, the generated chain :func:`load_chain`;
* :class:`PrintedTwoLink`, the paper's printed two-link model in closed form;
* :class:`ScaledModel`, a relative model error ``ΔM = δM·M0``, ``Δh = δh·h0``.
"""

from .catalog import RobotInfo, list_robots
from .chain import load_chain, nlink_chain_urdf
from .load import BUILTIN_ROBOTS, builtin_urdf_path, load_robot
from .protocol import NominalModel
from .robot import Payload, Robot
from .scaled import ScaledModel
from .two_link import TABLE1, PrintedTwoLink, TwoLinkParameters

__all__ = [
    "BUILTIN_ROBOTS",
    "TABLE1",
    "NominalModel",
    "Payload",
    "PrintedTwoLink",
    "Robot",
    "RobotInfo",
    "ScaledModel",
    "TwoLinkParameters",
    "builtin_urdf_path",
    "load_chain",
    "list_robots",
    "load_robot",
    "nlink_chain_urdf",
]
