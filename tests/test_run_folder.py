"""The library's run folder (``_outputs.RunFolder``): its manifest and its checks."""

import json
import os
from pathlib import Path

import pytest

from afbdsc_nlink._outputs import MANIFEST, RunFolder, check_run_folder
from afbdsc_nlink.errors import InvalidInputError


def test_a_manifest_never_lists_itself(tmp_path):
    folder = RunFolder(tmp_path / "out", "test")
    with folder as stage:
        (stage / "a.txt").write_text("a")
        (stage / MANIFEST).write_text("{}")  # as a save nested in a command writes one
    files = json.loads((tmp_path / "out" / MANIFEST).read_text())["files"]
    assert files == ["a.txt"]
    assert folder.files == ["a.txt"]


def test_the_last_check_is_of_the_folder_swapped_not_of_out_after_a_chdir(tmp_path, monkeypatch):
    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    monkeypatch.chdir(here)
    folder = RunFolder(Path("out"), "test")  # relative: here/out
    with pytest.raises(InvalidInputError, match=r"holds files this tool did not write \(notes"):
        with folder as stage:
            (stage / "a.txt").write_text("a")
            (here / "out").mkdir()
            (here / "out" / "notes.txt").write_text("put there while the run went on")
            os.chdir(there)  # there/out does not exist: a check of "out" would pass
    assert (here / "out" / "notes.txt").read_text() == "put there while the run went on"


def test_a_folder_without_a_manifest_of_exactly_the_earlier_files_is_replaced(tmp_path):
    for name in ("a.json", "b.json"):
        (tmp_path / name).write_text("an earlier version's output")
    earlier = frozenset({"a.json", "b.json"})
    assert check_run_folder(tmp_path, earlier=earlier) == tmp_path.resolve()


def test_a_folder_of_the_earlier_files_and_one_more_is_refused(tmp_path):
    for name in ("a.json", "b.json", "notes.txt"):
        (tmp_path / name).write_text("x")
    with pytest.raises(InvalidInputError, match=r"did not write \(a.json, b.json, notes.txt"):
        check_run_folder(tmp_path, earlier=frozenset({"a.json", "b.json"}))


@pytest.mark.parametrize("where", ["file", "cwd", "foreign"])
def test_a_refused_folder_is_the_errors_field_and_is_named_once(tmp_path, monkeypatch, where):
    out = tmp_path / "out"
    if where == "file":
        out.write_text("a file")
    elif where == "cwd":
        out.mkdir()
        monkeypatch.chdir(out)
    else:
        out.mkdir()
        (out / "notes.txt").write_text("mine")
    with pytest.raises(InvalidInputError) as caught:
        check_run_folder(out, "Tuning.save: folder")
    assert caught.value.field == "folder"
    assert str(caught.value).startswith(f"Tuning.save: folder {out} ")
    assert "folder folder" not in str(caught.value)
