"""What a study and a run may allocate: the machine's available memory, within ``ulimit -v``."""

import resource
import subprocess
import sys

import pytest

from afbdsc_nlink.study.limits import available_memory

#: An address-space limit far below this machine's memory, yet enough to import the package.
LIMIT = 2 * 2**30

READ = "from afbdsc_nlink.study.limits import available_memory as a; print(a())"


def _limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


@pytest.mark.skipif(sys.platform != "linux", reason="ulimit -v and /proc/meminfo")
def test_an_address_space_limit_bounds_the_memory_available():
    if (available_memory() or 0) <= LIMIT:
        pytest.skip("this machine has less memory available than the limit tried")
    out = subprocess.run([sys.executable, "-c", READ], capture_output=True, text=True,
                         preexec_fn=_limited, check=True)  # fmt: skip
    assert int(out.stdout) == LIMIT
