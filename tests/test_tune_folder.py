"""``Tuning.save`` writes its folder as a whole: two tunes never mix, a user's files stay."""

import errno
import json

import pytest

import afbdsc_nlink as A
from afbdsc_nlink._outputs import MANIFEST
from afbdsc_nlink.tuning import Tuning, tune
from afbdsc_nlink.tuning import result as tuning_result

pytest.importorskip("optuna")

#: A tune of one trial on one short plant: what is saved matters here, not the gains.
TINY = {
    "duration": 0.3, "runs": 1, "t_settle": 0.1, "torque_limit": None, "workers": 1,
    "progress": False, "uncertainty": A.Uncertainty(inertia_scale=(0.9, 1.1)), "trials": 1,
}  # fmt: skip

#: What a save writes.
SAVED = {MANIFEST, "gains.json", "trials.parquet", "tuning.json"}


@pytest.fixture(scope="module")
def tuning():
    return tune("two_link", None, **TINY)


def contents(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def test_a_save_lists_what_it_wrote_in_its_manifest(tuning, tmp_path):
    out = tuning.save(tmp_path / "out")
    manifest = json.loads((out / MANIFEST).read_text())
    assert set(manifest["files"]) == SAVED - {MANIFEST}
    assert manifest["command"] == "Tuning.save"
    assert len(Tuning.load(out).table) == 1  # the manifest is no obstacle to load


def test_a_save_into_a_folder_of_other_files_is_refused_and_leaves_them(tuning, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(
        A.InvalidInputError,
        match=r"Tuning.save: folder .* holds files this tool did not write \(notes.txt.*"
        r"pass overwrite=True",
    ):
        tuning.save(tmp_path)
    assert contents(tmp_path) == {"notes.txt": b"mine"}


def test_overwrite_replaces_a_folder_of_other_files(tuning, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    tuning.save(out, overwrite=True)
    assert set(contents(out)) == SAVED


def test_a_save_over_a_previous_one_leaves_none_of_its_files(tuning, tmp_path):
    out = tuning.save(tmp_path / "out")
    (out / "report.md").write_text("the previous tune's report")  # as a command writes it
    manifest = json.loads((out / MANIFEST).read_text())
    (out / MANIFEST).write_text(
        json.dumps({**manifest, "files": [*manifest["files"], "report.md"]})
    )
    tuning.save(out)
    assert set(contents(out)) == SAVED


def test_a_save_that_fails_half_way_leaves_the_previous_folder_as_it_was(
    tuning, tmp_path, monkeypatch
):
    out = tuning.save(tmp_path / "out")
    before = contents(out)

    def disk_full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(tuning_result, "write_parquet_atomic", disk_full)  # the last file
    with pytest.raises(OSError, match="No space left"):
        tuning.save(out)
    assert contents(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no hidden folder left behind


def test_a_save_onto_a_file_is_refused(tuning, tmp_path):
    (tmp_path / "out").write_text("a file")
    with pytest.raises(A.InvalidInputError, match=r"Tuning.save: folder .* is a file"):
        tuning.save(tmp_path / "out")


def test_a_folder_an_earlier_version_saved_without_a_manifest_is_replaced(tuning, tmp_path):
    out = tuning.save(tmp_path / "out")
    (out / MANIFEST).unlink()  # what an earlier version of save left: the three files alone
    tuning.save(out)
    assert set(contents(out)) == SAVED


def test_a_save_refuses_a_folder_holding_its_tunes_sqlite_storage_even_with_overwrite(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "res").mkdir()
    stored = tune("two_link", None, **TINY, storage="sqlite:///res/study.db")
    with pytest.raises(A.InvalidInputError, match=r"storage .*study.db is inside") as caught:
        stored.save("res", overwrite=True)
    assert caught.value.field == "storage"
    assert sorted(p.name for p in (tmp_path / "res").iterdir()) == ["study.db"]
    assert len(Tuning.load(stored.save("saved")).table) == 1  # beside it: saved, loaded


def test_a_save_into_the_current_folder_is_refused_saying_why(tuning, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(A.InvalidInputError, match=r"is the current folder .* as a whole") as caught:
        tuning.save(".")
    assert caught.value.field == "folder"
    assert list(tmp_path.iterdir()) == []


def test_write_into_writes_the_three_files_into_an_open_folder(tuning, tmp_path):
    tuning.write_into(tmp_path)
    assert {p.name for p in tmp_path.iterdir()} == SAVED - {MANIFEST}
    assert len(Tuning.load(tmp_path).table) == 1
