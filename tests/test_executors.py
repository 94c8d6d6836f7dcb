"""Where batches and runs go: any concurrent.futures.Executor (Dask's get_executor() too), a
Dask Client or an address; the wrong kind and an address where nothing listens refused at once."""

import concurrent.futures as cf
import socket

import numpy as np
import pandas as pd
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.study import Uncertainty, sweep
from afbdsc_nlink.tuning.pool import BatchExecutor

distributed = pytest.importorskip("distributed")

STUDY = {"runs": 4, "batch_size": 2, "t_settle": 0.1, "progress": False,
         "controllers": ("afbdsc", "pd_gravity"),
         "uncertainty": Uncertainty(inertia_scale=(1.0, 1.5))}  # fmt: skip
DURATION = 0.2
REF = A.SineReference([0.3, 0.5], 1.0)


@pytest.fixture(scope="module")
def client(local_dask):
    """A real Dask cluster in this process (threads), on TCP: a scheduler and two workers."""
    with local_dask(processes=False) as (_, c):
        yield c


@pytest.fixture(scope="module")
def here():
    return sweep("two_link", None, DURATION, workers=1, **STUDY)


@pytest.fixture
def dead_address():
    """``tcp://127.0.0.1:PORT`` of a port bound by this test and never listened on."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    yield f"tcp://127.0.0.1:{sock.getsockname()[1]}"
    sock.close()


def same(a, b):
    pd.testing.assert_frame_equal(
        a.table.drop(columns="wall_time_s"), b.table.drop(columns="wall_time_s"), check_exact=True
    )


def test_a_sweep_on_dasks_concurrent_futures_executor_is_the_same_table(client, here):
    same(here, sweep("two_link", None, DURATION, executor=client.get_executor(), **STUDY))


def test_a_sweep_on_a_dask_client_is_the_same_table(client, here):
    same(here, sweep("two_link", None, DURATION, executor=client, **STUDY))


def test_a_sweep_on_a_scheduler_address_is_the_same_table(client, here):
    address = client.scheduler.address
    same(here, sweep("two_link", None, DURATION, executor=address, **STUDY))


def test_a_sweep_on_a_thread_pool_is_the_same_table(here):
    with cf.ThreadPoolExecutor(2) as pool:
        same(here, sweep("two_link", None, DURATION, executor=pool, **STUDY))


def test_a_sweep_refuses_an_address_where_nothing_listens_before_writing(dead_address, tmp_path):
    store = tmp_path / "store"
    with pytest.raises(A.InvalidInputError, match="Cannot reach the Dask scheduler at"):
        sweep("two_link", None, DURATION, executor=dead_address, store=store, **STUDY)
    assert not store.exists()


def test_a_refused_address_names_the_host_and_port(dead_address):
    port = dead_address.rsplit(":", 1)[1]
    with pytest.raises(A.InvalidInputError, match=f"127.0.0.1:{port}"):
        sweep("two_link", None, DURATION, executor=dead_address, **STUDY)


def test_a_tune_refuses_an_address_where_nothing_listens(dead_address):
    with (
        pytest.raises(A.InvalidInputError, match="Cannot reach the Dask scheduler"),
        BatchExecutor(dead_address, None),
    ):
        pass


@pytest.mark.parametrize(
    ("executor", "words"),
    [
        ("localhost:8786", "is not a scheduler address"),
        ("tcp://:8786", "names no host"),
        ("tcp://127.0.0.1:port", "is not a scheduler address"),
        (3, "executor must be None, a concurrent.futures.Executor"),
        (object(), "got object"),
    ],
)
def test_a_sweep_refuses_an_executor_of_the_wrong_kind(executor, words):
    with pytest.raises(A.InvalidInputError, match=words):
        sweep("two_link", None, DURATION, executor=executor, **STUDY)


def test_a_tune_refuses_an_executor_of_the_wrong_kind():
    with pytest.raises(A.InvalidInputError, match="executor must be None"):
        BatchExecutor(3.5, None).__enter__()


def test_a_tune_counts_the_workers_of_dasks_concurrent_futures_executor(client):
    with BatchExecutor(client.get_executor(), None) as (executor, count):
        assert isinstance(executor, cf.Executor) and count >= 1


@pytest.fixture(scope="module")
def specs(two_link):
    return [A.RunSpec(two_link, REF, 1.2, model_error=d, disturbance=0.5) for d in (0.1, 0.3)]


def same_runs(a, b):
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.q, y.q) and x.metrics == y.metrics


def test_run_many_on_a_dask_client_gives_the_same_bits(client, specs):
    same_runs(A.run_many(specs), A.run_many(specs, client))


def test_run_many_on_dasks_concurrent_futures_executor_gives_the_same_bits(client, specs):
    same_runs(A.run_many(specs), A.run_many(specs, client.get_executor()))


@pytest.mark.parametrize("executor", ["tcp://127.0.0.1:8786", 4, object()])
def test_run_many_refuses_an_executor_of_the_wrong_kind_before_any_run(specs, executor):
    with pytest.raises(A.InvalidInputError, match="executor must be None"):
        A.run_many(specs, executor)


def test_run_many_refuses_a_progress_that_is_not_callable(specs):
    with pytest.raises(A.InvalidInputError, match="progress must be a callable"):
        A.run_many(specs, progress="yes")
