"""Where the command line writes, in one place: the run's folder, single files, memory.

The run's folder (:mod:`.run_folder`), single files written whole (:mod:`.files`) and the
memory check of a run's logs (:mod:`.memory`); see each module.
"""

from __future__ import annotations

from .files import atomic_file, check_file_target, write_text_atomic
from .memory import available_memory, check_log_fits, format_bytes
from .run_folder import MANIFEST, RunFolder, check_run_folder

__all__ = [
    "MANIFEST",
    "RunFolder",
    "atomic_file",
    "available_memory",
    "check_file_target",
    "check_log_fits",
    "check_run_folder",
    "format_bytes",
    "write_text_atomic",
]
