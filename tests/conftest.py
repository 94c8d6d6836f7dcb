"""Fixtures shared by the tests: the robots, a seeded generator, a short two-link track run, a
real Dask cluster on this machine."""

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

import afbdsc_nlink as A


@pytest.fixture(scope="session")
def two_link() -> A.Robot:
    return A.load_robot("two_link")


@pytest.fixture(scope="session")
def ur5() -> A.Robot:
    return A.load_robot("ur5")


@pytest.fixture(scope="session")
def panda() -> A.Robot:
    return A.load_robot("panda")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20220225)


@pytest.fixture
def run_track() -> Callable[..., tuple[int, Path]]:
    """``run_track(tmp_path, *extra)``: ``afbdsc-nlink track`` on the two-link arm for 1.1 s.

    Returns the exit status and the ``--out`` folder, ``tmp_path / "out"``.
    """
    from afbdsc_nlink.cli import main

    def run(tmp_path: Path, *extra: str) -> tuple[int, Path]:
        out = tmp_path / "out"
        argv = ["track", "--robot", "two_link", "--duration", "1.1", "--out", str(out), *extra]
        return main(argv), out

    return run


@contextlib.contextmanager
def _local_dask(processes: bool) -> Iterator[tuple[object, object]]:
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=processes, dashboard_address=":0",
            host="127.0.0.1", protocol="tcp://",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):  # fmt: skip
        yield cluster, client


@pytest.fixture(scope="session")
def local_dask() -> Callable[..., contextlib.AbstractContextManager[tuple[object, object]]]:
    """``with local_dask(processes=True) as (cluster, client):`` a real Dask cluster here.

    A scheduler and two single-thread workers on TCP (``processes=False``: in this process,
    as threads); skipped without the ``distributed`` package.
    """
    return _local_dask
