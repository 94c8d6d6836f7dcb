"""The controller layer: the paper's AFBDSC (eqs. 16–26), BAFC, and the baselines.

The law is :mod:`~afbdsc_nlink.control.law`, one array function per equation; the classes
hold parameters and state and call it; :data:`CONTROLLERS` builds any of them by name.
"""

from .afbdsc import AFBDSC, BAFC
from .base import Controller, ReferenceSample
from .baselines import ComputedTorque, PDGravity
from .gains import AfbdscGains, AfbdscSettings
from .law import LawParameters, LawState
from .registry import CONTROLLERS, make_controller

__all__ = [
    "AFBDSC",
    "BAFC",
    "CONTROLLERS",
    "AfbdscGains",
    "AfbdscSettings",
    "ComputedTorque",
    "Controller",
    "LawParameters",
    "LawState",
    "PDGravity",
    "ReferenceSample",
    "make_controller",
]
