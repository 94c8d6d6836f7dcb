"""The command line: ``afbdsc-nlink track | sweep | tune | reproduce | bench | robots``.

See ``docs/command_line.md``: the options the commands share, ``--json``, ``-v``/``--quiet``.
"""

from .main import main

__all__ = ["main"]
