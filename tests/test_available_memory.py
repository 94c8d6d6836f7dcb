"""What a study and a run may allocate: the machine's available memory, within ``ulimit -v``."""

import resource
import subprocess
import sys

import pytest

from afbdsc_nlink import _memory
from afbdsc_nlink.study.limits import available_memory

#: An address-space limit far below this machine's memory, yet enough to import the package.
LIMIT = 2 * 2**30

#: How far the address space in use may move between two reads in the child [bytes]: a few
#: arenas of Python's allocator (256 KiB each) for the list and text the reads make.
SLACK = 2**20

READ = (
    "from afbdsc_nlink.study.limits import available_memory as a;"
    "from afbdsc_nlink._memory import _address_space_in_use as used;"
    "u = used(); print(a(), u)"
)


def _limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


@pytest.mark.skipif(sys.platform != "linux", reason="ulimit -v and /proc/meminfo")
def test_an_address_space_limit_bounds_the_memory_available_less_what_is_in_use():
    if (available_memory() or 0) <= LIMIT:
        pytest.skip("this machine has less memory available than the limit tried")
    out = subprocess.run([sys.executable, "-c", READ], capture_output=True, text=True,
                         preexec_fn=_limited, check=True)  # fmt: skip
    available, used = (int(v) for v in out.stdout.split())
    assert used > 0  # the interpreter and numpy hold address space
    assert abs(available - (LIMIT - used)) <= SLACK


def test_the_address_space_in_use_is_read_from_vmsize(tmp_path):
    status = tmp_path / "status"
    status.write_text("Name:\tpython\nVmPeak:\t  999 kB\nVmSize:\t  1234 kB\nVmRSS:\t 10 kB\n")
    assert _memory._address_space_in_use(str(status)) == 1234 * 1024


def test_an_unreadable_status_leaves_the_address_space_in_use_unknown(tmp_path):
    assert _memory._address_space_in_use(str(tmp_path / "none")) is None
