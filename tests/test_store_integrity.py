"""A study's store checks every batch file it reads and recomputes a damaged one, keeps logs,
never collides with --out, and a process deletes only its own temporary files."""

import json
import os
import shutil

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main
from afbdsc_nlink.errors import StoreWarning
from afbdsc_nlink.study import Uncertainty, sweep

#: Two batches of two runs: small enough to run many times, varied enough to differ.
STUDY = {"runs": 4, "batch_size": 2, "workers": 1, "progress": False, "t_settle": 0.1,
         "uncertainty": Uncertainty(inertia_scale=(1.0, 1.5))}  # fmt: skip
DURATION = 0.2
META = b"afbdsc_nlink.batch"


def run(store, **extra):
    return sweep("two_link", None, DURATION, store=store, **{**STUDY, **extra})


@pytest.fixture(scope="module")
def fresh():
    """The study computed without a store: what every resumed one must equal."""
    return sweep("two_link", None, DURATION, **STUDY)


@pytest.fixture
def store(tmp_path):
    """A store holding the whole study."""
    path = tmp_path / "store"
    run(path)
    return path


def same(a, b):
    pd.testing.assert_frame_equal(
        a.table.drop(columns="wall_time_s"), b.table.drop(columns="wall_time_s"), check_exact=True
    )


def rewrite(path, change=lambda frame: frame, meta=None):
    """Write ``path`` again with ``change`` applied to its rows, keeping its description."""
    table = pq.read_table(path)
    kept = table.schema.metadata if meta is None else meta
    out = pa.Table.from_pandas(change(table.to_pandas()), preserve_index=False)
    pq.write_table(out.replace_schema_metadata(kept), path)


def resumed_with_warning(store, fresh, words, **extra):
    """Rerun the study: one batch is recomputed with a warning naming ``words``."""
    with pytest.warns(StoreWarning, match=words):
        again = run(store, **extra)
    assert again.info["resumed_batches"] == 1
    same(fresh, again)
    return again


def test_a_batch_file_describes_its_study_batch_rows_and_digest(store):
    meta = json.loads(pq.read_table(store / "batch-00001.parquet").schema.metadata[META])
    key = json.loads((store / "study.json").read_text())["key"]
    assert meta["study"] == key and meta["batch"] == 1 and meta["rows"] == 2
    assert len(meta["digest"]) == 64 and meta["logs"] is None


def test_a_truncated_batch_file_is_computed_again_with_a_warning(store, fresh):
    path = store / "batch-00001.parquet"
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    resumed_with_warning(store, fresh, "batch-00001.parquet cannot be read")


def test_an_empty_batch_file_is_computed_again_with_a_warning(store, fresh):
    (store / "batch-00000.parquet").write_bytes(b"")
    resumed_with_warning(store, fresh, "batch-00000.parquet cannot be read")


def test_a_batch_file_with_a_missing_column_is_computed_again(store, fresh):
    rewrite(store / "batch-00001.parquet", lambda f: f.drop(columns="effort_ratio"))
    resumed_with_warning(store, fresh, r"other columns \(missing \['effort_ratio'\]")


def test_a_batch_file_with_a_missing_row_is_computed_again(store, fresh):
    rewrite(store / "batch-00001.parquet", lambda f: f.iloc[:1])
    resumed_with_warning(store, fresh, "has 1 rows, not the batch's 2")


def test_a_batch_file_whose_numbers_changed_is_computed_again(store, fresh):
    def nudge(frame):
        frame["rmse"] = frame["rmse"] * 2
        return frame

    rewrite(store / "batch-00000.parquet", nudge)
    resumed_with_warning(store, fresh, "does not match its digest")


def test_a_batch_file_with_a_column_of_another_type_is_computed_again(store, fresh):
    def as_float(frame):
        frame["diverged"] = frame["diverged"].astype(float)
        return frame

    rewrite(store / "batch-00000.parquet", as_float)
    resumed_with_warning(store, fresh, "column diverged of type float64")


def test_a_batch_file_without_its_description_is_computed_again(store, fresh):
    rewrite(store / "batch-00000.parquet", meta={})
    resumed_with_warning(store, fresh, "has no batch description")


def test_a_batch_description_that_is_not_json_is_computed_again(store, fresh):
    rewrite(store / "batch-00000.parquet", meta={META: b"{not json"})
    resumed_with_warning(store, fresh, "not a JSON object")


def test_a_batch_file_of_another_batch_is_computed_again(store, fresh):
    shutil.copyfile(store / "batch-00000.parquet", store / "batch-00001.parquet")
    resumed_with_warning(store, fresh, "holds batch 0")


def test_a_batch_file_of_another_study_is_computed_again(store, fresh, tmp_path):
    other = tmp_path / "other"
    sweep("two_link", None, DURATION, store=other, **{**STUDY, "seed": 1})
    shutil.copyfile(other / "batch-00001.parquet", store / "batch-00001.parquet")
    resumed_with_warning(store, fresh, "belongs to another study")


def test_the_recomputed_batch_replaces_the_damaged_file(store, fresh):
    (store / "batch-00001.parquet").write_bytes(b"junk")
    resumed_with_warning(store, fresh, "cannot be read")
    again = run(store)  # no warning: pytest turns one into an error
    assert again.info["resumed_batches"] == 2


def test_logs_come_back_on_resume(tmp_path):
    first = run(tmp_path / "s", log_every=20)
    again = run(tmp_path / "s", log_every=20)
    assert again.info["resumed_batches"] == 2
    assert list(again.logs) == list(first.logs) and len(first.logs) == 4
    for key, (t, q, tau) in first.logs.items():
        for mine, theirs in zip((t, q, tau), again.logs[key], strict=True):
            np.testing.assert_array_equal(mine, theirs)


def test_a_missing_logs_file_makes_its_batch_computed_again(tmp_path, fresh):
    store = tmp_path / "s"
    first = run(store, log_every=20)
    (store / "batch-00001.logs.npz").unlink()
    words = "has no logs file batch-00001.logs.npz"
    again = resumed_with_warning(store, fresh, words, log_every=20)
    assert set(again.logs) == set(first.logs)


def test_a_damaged_logs_file_makes_its_batch_computed_again(tmp_path, fresh):
    store = tmp_path / "s"
    run(store, log_every=20)
    path = store / "batch-00000.logs.npz"
    path.write_bytes(path.read_bytes()[:100])
    resumed_with_warning(store, fresh, "batch-00000.logs.npz that cannot be read", log_every=20)


def test_another_process_temporary_file_is_left_alone(store):
    theirs = store / ".batch-00001.parquet.4242-0badcafe.tmp"
    theirs.write_bytes(b"a write in progress")
    again = run(store)
    assert again.info["resumed_batches"] == 2
    assert theirs.read_bytes() == b"a write in progress"


def test_a_folder_holding_only_temporary_files_is_a_new_store(tmp_path, fresh):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / ".study.json.4242-0badcafe.tmp").write_text("{")
    same(fresh, run(folder))


def test_a_failed_batch_write_leaves_no_temporary_file(tmp_path, monkeypatch):
    def half_then_fail(table, where, **kwargs):
        with open(where, "wb") as f:
            f.write(b"PAR1 half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(pq, "write_table", half_then_fail)
    store = tmp_path / "s"
    with pytest.raises(OSError, match="No space left"):
        run(store)
    assert sorted(os.listdir(store)) == ["study.json"]


CLI = ["sweep", "--robot", "two_link", "--runs", "2", "--duration", "0.2", "--t-settle", "0.1",
       "--workers", "1", "--quiet"]  # fmt: skip


def test_a_store_inside_out_is_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*CLI, "--out", str(out), "--store", str(out / "store")]) == 2
    err = capsys.readouterr().err
    assert "--store" in err and "is inside --out" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_out_inside_a_store_is_refused_before_any_run(tmp_path, capsys):
    store = tmp_path / "store"
    assert main([*CLI, "--out", str(store / "out"), "--store", str(store)]) == 2
    assert "is inside --store" in capsys.readouterr().err
    assert not store.exists()


def test_a_store_beside_out_resumes_from_the_command_line(tmp_path, capsys):
    argv = [*CLI, "--out", str(tmp_path / "out"), "--store", str(tmp_path / "store")]
    assert main(argv) == 0
    assert main(argv) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    every = len(A.CONTROLLERS)  # the default: every controller, one batch each, all read back
    assert summary["study"]["resumed_batches"] == every
