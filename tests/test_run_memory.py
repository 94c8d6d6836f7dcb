"""A run's log is checked against the machine's memory before numpy allocates it."""

import re

import pytest

import afbdsc_nlink as A
from afbdsc_nlink._memory import check_log_memory, log_bytes
from afbdsc_nlink.cli import main

#: 1e9 s at the default dt = 1 ms: 1e12 samples of 104 bytes (n = 2), ~95 TiB, more than any
#: machine this runs on has (24 GiB here).
HUGE = 1e9


def test_a_horizon_past_2_53_periods_names_the_duration():
    with pytest.raises(A.InvalidInputError, match=r"more than 2\^53") as info:
        A.track("two_link", None, 1e20)
    assert info.value.field == "duration"


def test_a_log_larger_than_the_memory_names_log_every_and_the_stride_that_fits():
    with pytest.raises(A.InvalidInputError, match=r"the logs of this run would take .* TiB") as e:
        A.track("two_link", None, HUGE)
    assert e.value.field == "timing.log_every"
    assert "log_every=" in str(e.value) and "more than half the memory available" in str(e.value)


def test_the_stride_the_message_gives_fits():
    steps, free = 10**9, 10**9  # 1 GB available: 0.5 GB for the logs
    with pytest.raises(A.InvalidInputError) as info:
        check_log_memory(steps, 1, 2, available=free)
    stride = int(str(info.value).split("log_every=")[1].split()[0])
    check_log_memory(steps, stride, 2, available=free)  # the advice is enough
    with pytest.raises(A.InvalidInputError):  # and about the least that is
        check_log_memory(steps, int(stride * 0.99), 2, available=free)


def test_the_log_bytes_count_every_logged_array():
    # t, theta_norm (2) and five vectors of n; one flag per joint under a torque limit
    assert log_bytes(10, 1, 3) == (12, 8 * (5 * 3 + 3))
    assert log_bytes(10, 5, 3, limited=True) == (4, 8 * (5 * 3 + 3) + 3)


def test_the_command_names_the_flag_of_the_library_check(tmp_path, capsys):
    argv = ["track", "--robot", "two_link", "--duration", str(HUGE), "--quiet"]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("afbdsc-nlink track: error: --log-every: the logs of this run")
    assert re.search(r"--log-every \d+ or more", err) and "a shorter --duration" in err
    assert not (tmp_path / "o").exists()


def test_reproduce_refuses_a_horizon_whose_runs_would_not_fit_naming_the_horizon(tmp_path):
    from afbdsc_nlink.paper import reproduce

    with pytest.raises(A.InvalidInputError, match=r"choose a horizon of at most") as info:
        reproduce(tmp_path / "out", horizon=1e8, html=False)
    assert info.value.field == "horizon"
