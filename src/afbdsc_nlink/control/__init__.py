"""The controller layer: the paper's AFBDSC (eqs. 16–26), BAFC, and the baselines.

The baselines are computed torque, PD + gravity, Slotine–Li adaptive control on the arm's
inertial parameters (:class:`SlotineLi`) and boundary-layer sliding mode
(:class:`SlidingMode`).

The law is :mod:`~afbdsc_nlink.control.law`, one array function per equation; the classes
hold parameters and state and call it; :data:`CONTROLLERS` builds any of them by name.
"""

from .afbdsc import AFBDSC, BAFC
from .base import Controller, ReferenceSample
from .baselines import ComputedTorque, PDGravity
from .gains import AfbdscGains, AfbdscSettings
from .law import LawParameters, LawState
from .registry import CONTROLLERS, make_controller
from .sliding_mode import SlidingMode, SlidingModeGains
from .slotine_li import SlotineLi, SlotineLiGains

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
    "SlidingMode",
    "SlidingModeGains",
    "SlotineLi",
    "SlotineLiGains",
    "make_controller",
]
