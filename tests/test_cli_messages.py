"""The command line speaks in one line per message: a failure on stderr with a non-zero exit,
a warning as ``afbdsc-nlink COMMAND: warning: ...`` without a file name or source line."""

import json
import warnings

import pytest

import afbdsc_nlink as A
import afbdsc_nlink.tracking as tracking
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.main import one_line_warnings

SWEEP = ["sweep", "--robot", "two_link", "--runs", "3", "--duration", "1", "--t-settle", "0.1",
         "--workers", "1", "--quiet", "--controllers", "pd_gravity"]  # fmt: skip
#: Three plants that start 3000 rad away: every run asks far past the effort limits, diverges.
FAR = ["--q0-error", "3000,3001"]


def warning_lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if ": warning: " in line]


@pytest.mark.filterwarnings("always::afbdsc_nlink.errors.TorqueLimitWarning")
def test_a_warning_is_one_line_naming_the_command_and_its_category(tmp_path, capsys):
    assert main([*SWEEP, *FAR, "--out", str(tmp_path / "o")]) == 0
    (line,) = warning_lines(capsys.readouterr().err)
    assert line.startswith("afbdsc-nlink sweep: warning: runs asked two_link's joints")
    assert line.endswith("(TorqueLimitWarning)")


@pytest.mark.filterwarnings("always::afbdsc_nlink.errors.TorqueLimitWarning")
def test_a_warning_shows_no_file_name_and_no_source_line(tmp_path, capsys):
    assert main([*SWEEP, *FAR, "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert ".py:" not in err and "study = sweep(" not in err and "warnings.warn" not in err


@pytest.mark.filterwarnings("always::afbdsc_nlink.errors.StoreWarning")
def test_a_damaged_store_batch_is_one_warning_line(tmp_path, capsys):
    argv = [*SWEEP, "--out", str(tmp_path / "o"), "--store", str(tmp_path / "s")]
    assert main(argv) == 0
    (tmp_path / "s" / "batch-00000.parquet").write_bytes(b"junk")
    assert main(argv) == 0
    (line,) = warning_lines(capsys.readouterr().err)
    assert "batch-00000.parquet cannot be read" in line and line.endswith("(StoreWarning)")


@pytest.mark.filterwarnings("always::afbdsc_nlink.errors.TorqueLimitWarning")
def test_a_study_whose_runs_all_diverge_is_written_not_a_traceback(tmp_path, capsys):
    out = tmp_path / "o"
    assert main([*SWEEP, *FAR, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controllers"]["pd_gravity"]["diverged"] == 3
    assert "Traceback" not in capsys.readouterr().err


def test_warnings_the_filters_ignore_stay_ignored():
    with warnings.catch_warnings(), one_line_warnings("track"):
        warnings.simplefilter("ignore")
        warnings.warn("not shown", A.ShortRunWarning, stacklevel=1)  # raises if not ignored


def test_the_display_of_warnings_is_given_back_after_the_command():
    before = warnings.showwarning
    with one_line_warnings("sweep"):
        assert warnings.showwarning is not before
    assert warnings.showwarning is before


@pytest.fixture
def meshless_urdf(tmp_path, ur5):
    """UR5's URDF, whose meshes point into a package that does not exist."""
    path = tmp_path / "ur5_meshless.urdf"
    text = ur5.urdf_path.read_text()
    assert "package://" in text
    path.write_text(text.replace("package://", "package://no_such_package/"))
    return path


def test_a_robot_whose_meshes_are_missing_names_them_and_the_fix(meshless_urdf):
    robot = A.load_robot(meshless_urdf)
    with pytest.raises(A.RobotLoadError, match=r"could not be found.*package_dirs"):
        robot.load_visual_model()


def test_track_html_with_missing_meshes_fails_on_one_line_before_any_run(
    meshless_urdf, tmp_path, capsys, monkeypatch
):
    pytest.importorskip("meshcat")

    def no_run(*args, **kwargs):
        raise AssertionError("a run started before the meshes were checked")

    monkeypatch.setattr(tracking, "track", no_run)
    out = tmp_path / "o"
    argv = ["track", "--robot", str(meshless_urdf), "--duration", "1.1", "--out", str(out),
            "--controller", "pd_gravity", "--html", "anim.html"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("afbdsc-nlink track: error: Robot")
    assert "cannot be loaded" in err and not out.exists()


def test_a_warning_in_a_worker_process_is_one_line_too(capfd):
    from afbdsc_nlink.study.workers import local_pool

    with one_line_warnings("sweep"), local_pool(1) as pool:
        pool.submit(warnings.warn, "inside a worker", A.ShortRunWarning).result()
    err = capfd.readouterr().err
    assert "afbdsc-nlink sweep: warning: inside a worker (ShortRunWarning)" in err
    assert "warnings.warn" not in err and ".py:" not in err


def test_a_worker_keeps_pythons_display_when_the_parents_does_not_pickle(capfd):
    from afbdsc_nlink.study.workers import local_pool

    previous = warnings.showwarning
    warnings.showwarning = lambda *args, **kwargs: None  # a lambda does not pickle
    try:
        with local_pool(1) as pool:
            pool.submit(warnings.warn, "plain", UserWarning).result()
    finally:
        warnings.showwarning = previous
    assert "UserWarning: plain" in capfd.readouterr().err
