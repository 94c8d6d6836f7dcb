"""A tune's storage: checked before Optuna sees it, shared by two processes, its password hidden."""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.tuning import Tuning, tune
from afbdsc_nlink.tuning.storage import STORAGE_ENV, checked_storage, masked

pytest.importorskip("optuna")

#: One trial of one 0.3 s plant of the two-link arm, in this process.
TINY = {
    "duration": 0.3, "runs": 1, "trials": 1, "t_settle": 0.1, "torque_limit": None,
    "workers": 1, "progress": False, "uncertainty": A.Uncertainty(inertia_scale=(0.9, 1.1)),
}  # fmt: skip

#: A password that must never be shown.
PASSWORD = "s3cret-Pw"

#: A MySQL URL where nothing listens (port 1), carrying the password.
MYSQL = f"mysql+pymysql://bob:{PASSWORD}@127.0.0.1:1/tunes"

#: Seconds any step may take on a loaded machine (a deadline, never a duration).
DEADLINE_S = 300.0


def refused(storage, match):
    with pytest.raises(A.InvalidInputError, match=match) as info:
        tune("two_link", None, storage=storage, **TINY)
    return str(info.value)


def test_a_folder_is_refused(tmp_path):
    refused(f"sqlite:///{tmp_path}", "is a folder, not a SQLite file")


def test_a_text_file_is_refused(tmp_path):
    path = tmp_path / "notes.db"
    path.write_text("my notes\n")
    refused(f"sqlite:///{path}", "is not a SQLite database")
    assert path.read_text() == "my notes\n"  # nothing a user has on disk is touched


#: A user who owns nothing here: root writes a read-only file, so the test asks as this one.
NOBODY = 65534


def test_a_read_only_file_is_refused(tmp_path):
    path = tmp_path / "tune.db"
    tune("two_link", None, storage=f"sqlite:///{path}", **TINY)
    path.chmod(0o444)
    if os.geteuid() != 0:
        refused(f"sqlite:///{path}", "is read-only")
        return
    # Root writes any file: ask in a forked child that has become another user (no exec: that
    # user may not reach this Python), as a user who was given the file read-only would.
    shared = Path(tempfile.mkdtemp(prefix="afbdsc-read-only-"))  # root's tmp_path is private
    shared.chmod(0o755)
    copy = shared / "tune.db"
    shutil.copyfile(path, copy)
    copy.chmod(0o444)
    read, write = os.pipe()
    child = os.fork()
    if child == 0:  # pragma: no cover - the child's outcome is what the parent asserts
        said = b"accepted"
        try:
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            checked_storage(f"sqlite:///{copy}")
        except A.InvalidInputError as exc:
            said = f"refused: {exc}".encode()
        except BaseException as exc:  # noqa: BLE001 - any other outcome is reported, not raised
            said = f"raised {type(exc).__name__}: {exc}".encode()
        os.write(write, said)
        os._exit(0)
    os.close(write)
    with os.fdopen(read, "rb") as pipe:
        said = pipe.read().decode()
    os.waitpid(child, 0)
    shutil.rmtree(shared)
    assert said.startswith("refused:") and "is read-only" in said, said


def test_a_missing_folder_is_refused(tmp_path):
    refused(f"sqlite:///{tmp_path / 'missing' / 'x.db'}", "its folder .*missing does not exist")


def test_an_unknown_scheme_is_refused():
    refused("redis://localhost/0", "has the scheme 'redis'")


def test_a_plain_path_is_refused_with_its_url(tmp_path):
    refused(str(tmp_path / "x.db"), "is not a URL; a SQLite file is 'sqlite:///")


@pytest.mark.parametrize("storage", [5, 2.5, ["sqlite:///x.db"], b"sqlite:///x.db"])
def test_a_storage_of_another_type_is_refused(storage):
    refused(storage, "storage must be a URL")


def test_a_missing_driver_is_refused_naming_it():
    refused(f"postgresql+nodriver://bob:{PASSWORD}@127.0.0.1:1/db", "no driver 'nodriver'")


def test_an_optuna_storage_object_is_used():
    import optuna

    storage = optuna.storages.InMemoryStorage()
    tuning = tune("two_link", None, storage=storage, **TINY)
    assert len(tuning.table) == 1 and storage.get_all_studies()


def test_the_command_line_refuses_a_missing_folder_in_one_line(tmp_path):
    argv = [sys.executable, "-m", "afbdsc_nlink", "tune", "--robot", "two_link",
            "--storage", "sqlite:///missing/x.db", "--out", str(tmp_path / "o"), "--trials", "1",
            "--runs", "1", "--duration", "0.3", "--t-settle", "0.1"]  # fmt: skip
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=DEADLINE_S)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "afbdsc-nlink tune: error: storage 'sqlite:///missing/x.db': its folder missing does not "
        "exist"
    ]


#: A tune of one trial on the SQLite URL argv[1], started once the file argv[2] exists.
TOGETHER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    import afbdsc_nlink as A
    from afbdsc_nlink.tuning import tune

    Path(sys.argv[3]).write_text("ready")
    while not Path(sys.argv[2]).exists():
        time.sleep(0.001)
    tuning = tune("two_link", None, 0.3, trials=1, runs=1, t_settle=0.1, workers=1,
                  progress=False, torque_limit=None, storage=sys.argv[1],
                  uncertainty=A.Uncertainty(inertia_scale=(0.9, 1.1)))
    print(tuning.study.study_name)
    """
)


def test_two_tunes_started_together_on_a_new_sqlite_file_both_succeed(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    go = tmp_path / "go"
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", TOGETHER, storage, str(go), str(tmp_path / f"ready{i}")],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for i in range(2)
    ]
    try:
        deadline = time.monotonic() + DEADLINE_S
        while not all((tmp_path / f"ready{i}").exists() for i in range(2)):
            assert all(p.poll() is None for p in procs), [p.communicate() for p in procs]
            assert time.monotonic() < deadline, "the tunes never got ready"
            time.sleep(0.01)
        go.write_text("go")  # both start creating the study now
        outs = [p.communicate(timeout=DEADLINE_S) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.communicate()
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    assert "IntegrityError" not in "".join(err for _, err in outs)
    names = {out.strip() for out, _ in outs}
    assert len(names) == 1  # one study, shared


def test_masked_hides_the_password_of_postgresql_and_mysql_urls():
    assert masked(f"postgresql://bob:{PASSWORD}@db.example:5432/tunes") == (
        "postgresql://bob:***@db.example:5432/tunes"
    )
    assert PASSWORD not in masked(MYSQL)
    assert masked("sqlite:///tune.db") == "sqlite:///tune.db"
    assert masked(None) is None


def test_an_error_never_shows_the_password():
    pytest.importorskip("pymysql")
    message = refused(MYSQL, "cannot be opened")  # a real driver, a refused connection
    assert PASSWORD not in message and "bob:***@127.0.0.1" in message


def test_an_error_of_a_missing_driver_never_shows_the_password():
    message = refused(f"postgresql+nodriver://bob:{PASSWORD}@127.0.0.1:1/db", "no driver")
    assert PASSWORD not in message


def test_the_command_line_never_shows_the_password(tmp_path):
    pytest.importorskip("pymysql")
    argv = [sys.executable, "-m", "afbdsc_nlink", "tune", "--robot", "two_link",
            "--storage", MYSQL, "--out", str(tmp_path / "o"), "--trials", "1",
            "--runs", "1", "--duration", "0.3", "--t-settle", "0.1"]  # fmt: skip
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=DEADLINE_S)
    assert proc.returncode == 2, proc.stderr
    assert PASSWORD not in proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr


def saved_with_a_masked_url(tmp_path):
    """A tune on SQLite, saved as if its storage were a MySQL URL with a password."""
    db = f"sqlite:///{tmp_path / 'tune.db'}"
    tuning = tune("two_link", None, storage=db, **TINY)
    tuning.storage = MYSQL  # what a shared database's tune holds
    folder = tuning.save(tmp_path / "out")
    return db, folder


def test_tuning_json_holds_the_url_masked(tmp_path):
    _, folder = saved_with_a_masked_url(tmp_path)
    text = (folder / "tuning.json").read_text()
    assert PASSWORD not in text
    assert json.loads(text)["storage"] == "mysql+pymysql://bob:***@127.0.0.1:1/tunes"


def test_a_masked_storage_is_refused_without_the_url(tmp_path, monkeypatch):
    monkeypatch.delenv(STORAGE_ENV, raising=False)
    _, folder = saved_with_a_masked_url(tmp_path)
    with pytest.raises(A.InvalidInputError, match=STORAGE_ENV) as info:
        Tuning.load(folder)
    assert PASSWORD not in str(info.value) and "tuning.json" in str(info.value)


def test_load_takes_the_storage_from_the_caller(tmp_path, monkeypatch):
    monkeypatch.delenv(STORAGE_ENV, raising=False)
    db, folder = saved_with_a_masked_url(tmp_path)
    loaded = Tuning.load(folder, storage=db)
    assert loaded.study is not None and len(loaded.table) == 1


def test_load_takes_the_storage_from_the_environment(tmp_path, monkeypatch):
    db, folder = saved_with_a_masked_url(tmp_path)
    monkeypatch.setenv(STORAGE_ENV, db)
    loaded = Tuning.load(folder)
    assert loaded.study is not None and loaded.paper_values is not None
    assert PASSWORD not in repr(loaded)
