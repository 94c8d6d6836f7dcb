"""A study's workers use the study's robot, loaded once at its start, never what its file
holds when a batch runs: a file changed or deleted during a study changes none of its rows."""

import pickle
from concurrent.futures import Executor, Future
from pathlib import Path

import pandas as pd
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.study import Uncertainty, sweep
from afbdsc_nlink.study.store import model_bytes

ROBOTS = Path(A.__file__).parent / "robots"
STUDY = {"runs": 4, "batch_size": 1, "t_settle": 0.1, "controllers": ("pd_gravity",),
         "uncertainty": Uncertainty(inertia_scale=(1.0, 1.5))}  # fmt: skip
DURATION = 0.2


@pytest.fixture
def urdf(tmp_path):
    """A copy of the two-link arm's URDF that a test may change."""
    path = tmp_path / "arm.urdf"
    path.write_text((ROBOTS / "two_link.urdf").read_text())
    return path


def heavier(path: Path) -> None:
    """Change the file: the first link twice as heavy."""
    text = path.read_text()
    assert '<mass value="1.0"/>' in text
    path.write_text(text.replace('<mass value="1.0"/>', '<mass value="2.0"/>'))


def same(a, b):
    pd.testing.assert_frame_equal(
        a.table.drop(columns="wall_time_s"), b.table.drop(columns="wall_time_s"), check_exact=True
    )


class Recording(Executor):
    """Runs each submitted batch here, after keeping what it was sent (the pickled task)."""

    def __init__(self):
        self.sent = []

    def submit(self, fn, /, *args, **kwargs):
        self.sent.extend(args)
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def test_every_task_carries_the_robot_loaded_at_the_start(urdf):
    executor = Recording()
    sweep(str(urdf), None, DURATION, executor=executor, progress=False, **STUDY)
    tasks = [pickle.loads(payload) for payload in executor.sent]
    expected = model_bytes(A.load_robot(urdf))
    assert len(tasks) == 4
    assert all(isinstance(t.robot, A.Robot) and model_bytes(t.robot) == expected for t in tasks)


def test_a_robot_file_changed_during_a_study_changes_none_of_its_rows(urdf):
    before = sweep(str(urdf), None, DURATION, workers=1, progress=False, **STUDY)

    def change_after_the_first_batch(done, total):
        if done == 1:
            heavier(urdf)

    during = sweep(
        str(urdf), None, DURATION, workers=1, progress=change_after_the_first_batch, **STUDY
    )
    same(before, during)


def test_a_robot_file_deleted_during_a_study_on_workers_changes_nothing(urdf):
    before = sweep(str(urdf), None, DURATION, workers=1, progress=False, **STUDY)

    def delete_after_the_first_batch(done, total):
        if done == 1:
            heavier(urdf)  # the batches left would have read another arm, or none
            urdf.unlink()

    during = sweep(
        str(urdf), None, DURATION, workers=2, progress=delete_after_the_first_batch, **STUDY
    )
    same(before, during)


def test_a_store_refuses_a_rerun_once_the_robot_file_changed(urdf, tmp_path):
    store = tmp_path / "store"
    sweep(str(urdf), None, DURATION, workers=1, progress=False, store=store, **STUDY)
    heavier(urdf)
    with pytest.raises(A.InvalidInputError, match="holds another study"):
        sweep(str(urdf), None, DURATION, workers=1, progress=False, store=store, **STUDY)


def test_a_store_written_while_the_file_changed_holds_only_the_studys_robot(urdf, tmp_path):
    store, original = tmp_path / "store", urdf.read_text()

    def change_after_two(done, total):
        if done == 2:
            heavier(urdf)

    first = sweep(str(urdf), None, DURATION, workers=1, progress=change_after_two, store=store,
                  **STUDY)  # fmt: skip
    urdf.write_text(original)  # the study's own robot again: its store is whole and unmixed
    again = sweep(str(urdf), None, DURATION, workers=1, progress=False, store=store, **STUDY)
    assert again.info["resumed_batches"] == 4
    same(sweep(str(urdf), None, DURATION, workers=1, progress=False, **STUDY), again)
    same(again, first)


def test_every_tune_task_carries_the_robot_loaded_at_the_start(urdf):
    from afbdsc_nlink.tuning import tune

    executor = Recording()
    tune(str(urdf), None, 1.2, trials=1, runs=2, torque_limit=None, executor=executor,
         progress=False, uncertainty=A.Uncertainty(inertia_scale=(0.8, 1.2)))  # fmt: skip
    tasks = [pickle.loads(payload) for payload in executor.sent]
    expected = model_bytes(A.load_robot(urdf))
    assert tasks and all(model_bytes(t.robot) == expected for t in tasks)
