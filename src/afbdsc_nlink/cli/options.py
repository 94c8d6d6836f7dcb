"""The set of options ``track``, ``sweep`` and ``tune`` share, in the order ``--help`` lists them.

The robot (:mod:`.robot_options`), the controllers and their gains (:mod:`.controller_options`),
the timing, plant and signals (:mod:`.run_options`) each have a module: an ``add_*`` function
registers an option group, a reader turns the parsed options into what the library takes.
:func:`add_shared_options` adds them in the order ``--help`` lists them, so every command that
runs an arm spells them the same way. Building them imports no numpy: ``--help`` stays instant.
"""

from __future__ import annotations

import argparse

from .controller_options import add_controller_options, add_gain_options
from .robot_options import add_robot_options
from .run_options import add_plant_options, add_timing_options

__all__ = ["add_shared_options"]


def add_shared_options(
    parser: argparse.ArgumentParser,
    *,
    robot: str,
    controllers: str,
    batched_only: bool = False,
    log_every: bool = False,
) -> None:
    """Every shared group, in the order ``--help`` lists them (``log_every``: a run's flag)."""
    add_robot_options(parser, default=robot)
    add_controller_options(parser, default=controllers, batched_only=batched_only)
    add_gain_options(parser)
    add_timing_options(parser, log_every=log_every)
    add_plant_options(parser)
