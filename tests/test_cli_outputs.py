"""The command line's outputs: bad paths are one line, a run's folder is replaced as a whole."""

import errno
import json
import os
import signal
import subprocess
import sys
import types

import pytest

import afbdsc_nlink as A
import afbdsc_nlink.paper as paper
import afbdsc_nlink.tracking as tracking
import afbdsc_nlink.views.plots as plots
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.run_folder import MANIFEST

SHORT = ["--robot", "two_link", "--duration", "1.1"]


def one_line_error(capsys, command: str, stdout: list[str] | None = None) -> str:
    """The last stderr line, checked to be the one-line error of ``command``.

    What was printed on stdout meanwhile is appended to ``stdout``.
    """
    captured = capsys.readouterr()
    if stdout is not None:
        stdout.append(captured.out)
    assert "Traceback" not in captured.err
    last = captured.err.strip().splitlines()[-1]
    assert last.startswith(f"afbdsc-nlink {command}: error: "), captured.err
    return last


def snapshot(folder) -> dict[str, bytes]:
    """Every file under ``folder`` with its bytes."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def leftovers(parent) -> list[str]:
    """Hidden staging or old folders the swap should not leave behind."""
    return [p.name for p in parent.iterdir() if "afbdsc-new" in p.name or "afbdsc-old" in p.name]


def make_file(tmp, name="a_file"):
    (tmp / name).write_text("not a folder\n")
    return tmp / name


def make_foreign(tmp):
    (tmp / "mine").mkdir()
    (tmp / "mine" / "thesis.tex").write_text("precious\n")
    return tmp / "mine"


# (id, command line built from tmp, the command, a piece of the one-line message)
BAD_PATHS = [
    ("track-out-is-a-file", lambda t: ["track", *SHORT, "--out", str(make_file(t))],
     "track", "is a file, expected a folder"),
    ("track-out-through-a-file", lambda t: ["track", *SHORT, "--out", f"{make_file(t)}/sub"],
     "track", "a_file is a file, not a folder"),
    ("track-out-under-proc", lambda t: ["track", *SHORT, "--out", "/proc/afbdsc-none/x"],
     "track", "--out /proc/afbdsc-none/x: cannot create the folder"),
    ("track-out-foreign", lambda t: ["track", *SHORT, "--out", str(make_foreign(t))],
     "track", "holds files this tool did not write (thesis.tex"),
    ("track-html-is-a-folder", lambda t: ["track", *SHORT, "--out", str(t / "o"), "--html",
                                          str(t)], "track", "is a folder, expected a file name"),
    ("track-html-under-proc", lambda t: ["track", *SHORT, "--out", str(t / "o"), "--html",
                                         "/proc/x.html"], "track", "--html /proc/x.html: cannot"),
    ("track-html-through-a-file", lambda t: ["track", *SHORT, "--out", str(t / "o"), "--html",
                                             f"{make_file(t)}/x.html"], "track", "not a folder"),
    ("track-html-overwrites-output", lambda t: ["track", *SHORT, "--out", str(t / "o"), "--html",
                                                "metrics.json"], "track", "would overwrite"),
    ("track-huge-horizon", lambda t: ["track", *SHORT, "--duration", "1e9", "--out",
                                      str(t / "o")], "track", "TiB"),
    ("track-inertia-scale-0", lambda t: ["track", *SHORT, "--inertia-scale", "0", "--out",
                                         str(t / "o")], "track",
     "--inertia-scale: Uncertainty inertia_scale must be > 0"),
    ("reproduce-out-is-a-file", lambda t: ["reproduce", "--out", str(make_file(t))],
     "reproduce", "is a file, expected a folder"),
    ("reproduce-out-under-proc", lambda t: ["reproduce", "--out", "/proc/afbdsc-none"],
     "reproduce", "--out /proc/afbdsc-none: cannot write in /proc"),
    ("reproduce-out-foreign", lambda t: ["reproduce", "--out", str(make_foreign(t))],
     "reproduce", "pass --overwrite"),
    ("reproduce-huge-horizon", lambda t: ["reproduce", "--horizon", "1e8", "--out",
                                          str(t / "o")], "reproduce", "--horizon of at most"),
    ("bench-out-under-proc", lambda t: ["bench", "--quick", "--out", "/proc/bench.json"],
     "bench", "--out /proc/bench.json: cannot write in /proc"),
    ("bench-out-through-a-file", lambda t: ["bench", "--quick", "--out",
                                            f"{make_file(t)}/b.json"], "bench", "not a folder"),
    ("bench-out-is-a-folder", lambda t: ["bench", "--quick", "--out", str(t)],
     "bench", "is a folder, expected a file name"),
]  # fmt: skip


@pytest.mark.parametrize(
    ("argv", "command", "piece"), [c[1:] for c in BAD_PATHS], ids=[c[0] for c in BAD_PATHS]
)
def test_bad_path_is_one_line_and_status_2(tmp_path, capsys, argv, command, piece):
    before = sorted(os.listdir(tmp_path))
    args = argv(tmp_path)
    created = sorted(set(os.listdir(tmp_path)) - set(before))
    assert main(args) == 2
    stdout: list[str] = []
    line = one_line_error(capsys, command, stdout)
    assert piece in line
    assert "==" not in stdout[0]  # bench: refused before any benchmark ("== step ==")
    assert sorted(os.listdir(tmp_path)) == sorted([*before, *created])  # nothing left behind


def test_huge_horizon_says_the_size_and_the_log_every_that_fits(tmp_path, capsys):
    assert main(["track", *SHORT, "--duration", "1e9", "--out", str(tmp_path / "o")]) == 2
    line = one_line_error(capsys, "track")
    assert "the logs of this run would take" in line and "--log-every" in line
    assert not (tmp_path / "o").exists()


def test_current_folder_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["track", *SHORT, "--out", "."]) == 2
    assert "is the current folder" in one_line_error(capsys, "track")


def test_rerun_replaces_the_outputs_as_a_whole(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--controller", "afbdsc,pd_gravity", "--out", str(out)]) == 0
    assert (out / "result_pd_gravity.npz").is_file()
    assert main(["track", *SHORT, "--controller", "afbdsc", "--out", str(out)]) == 0
    assert not (out / "result_pd_gravity.npz").exists()
    assert not (out / "tracking_pd_gravity.png").exists()
    assert set(json.loads((out / "metrics.json").read_text())) == {"afbdsc"}
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["command"] == "track" and manifest["arguments"]["controllers"] == "afbdsc"
    assert sorted(manifest["files"]) == sorted(p for p in snapshot(out) if p != MANIFEST)
    assert leftovers(tmp_path) == []
    assert f"wrote {out}/" in capsys.readouterr().err


def test_foreign_file_is_refused_without_overwrite_and_replaced_with_it(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--out", str(out)]) == 0
    (out / "notes.txt").write_text("mine\n")
    before = snapshot(out)
    assert main(["track", *SHORT, "--out", str(out)]) == 2
    assert "notes.txt" in one_line_error(capsys, "track")
    assert snapshot(out) == before
    assert main(["track", *SHORT, "--out", str(out), "--overwrite"]) == 0
    assert not (out / "notes.txt").exists() and (out / "result_afbdsc.npz").is_file()
    assert leftovers(tmp_path) == []


def test_empty_existing_folder_is_accepted(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    assert main(["track", *SHORT, "--out", str(out)]) == 0
    assert (out / "result_afbdsc.npz").is_file()


def test_interrupted_run_leaves_the_old_outputs_intact(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--controller", "afbdsc,pd_gravity", "--out", str(out)]) == 0
    before = snapshot(out)
    real_track = tracking.track
    calls = []

    def track_then_interrupt(*args, **kwargs):
        calls.append(args[0].specs[0].name)  # track(scenario): its one controller
        if len(calls) == 2:  # the first controller's files are written by now
            raise KeyboardInterrupt
        return real_track(*args, **kwargs)

    monkeypatch.setattr(tracking, "track", track_then_interrupt)
    assert main(["track", *SHORT, "--controller", "computed_torque,afbdsc", "--out",
                 str(out)]) == 130  # fmt: skip
    assert calls == ["computed_torque", "afbdsc"]
    assert "interrupted" in capsys.readouterr().err
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


def test_interrupted_first_run_leaves_nothing(tmp_path, monkeypatch):
    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(tracking, "track", interrupt)
    assert main(["track", *SHORT, "--out", str(tmp_path / "run")]) == 130
    assert os.listdir(tmp_path) == []


def test_disk_full_half_way_is_one_line_and_keeps_the_old_outputs(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--out", str(out)]) == 0
    before = snapshot(out)

    def full(result, path, **kwargs):
        path.write_bytes(b"half a figure")
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(plots, "plot_tracking", full)
    assert main(["track", *SHORT, "--out", str(out)]) == 2
    line = one_line_error(capsys, "track")
    assert "No space left on device" in line and "tracking_afbdsc.png" in line
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


def test_programming_error_is_not_swallowed(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise TypeError("a bug")

    monkeypatch.setattr(plots, "plot_tracking", broken)
    with pytest.raises(TypeError, match="a bug"):
        main(["track", *SHORT, "--out", str(tmp_path / "run")])
    assert os.listdir(tmp_path) == []


def test_diverging_controller_still_ends_with_a_complete_folder(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["track", "--controller", "computed_torque", "--dt", "0.2", "--duration",
                 "2", "--out", str(out)])  # fmt: skip
    assert code == 3
    err = capsys.readouterr().err
    assert f"saved in {out / 'result_computed_torque_partial.npz'}" in err
    manifest = json.loads((out / MANIFEST).read_text())
    assert "result_computed_torque_partial.npz" in manifest["files"]
    assert A.TrackingResult.load(out / "result_computed_torque_partial.npz").t.size >= 1
    assert leftovers(tmp_path) == []


def test_html_without_the_viewer_is_refused_before_the_runs(tmp_path, capsys, monkeypatch):
    import afbdsc_nlink.views.meshcat._imports as imports

    def missing():
        raise A.MissingExtraError("The browser view needs meshcat, which is not installed")

    monkeypatch.setattr(imports, "import_meshcat", missing)
    monkeypatch.setattr(tracking, "track", None)  # a run would fail: it must not start
    assert main(["track", *SHORT, "--out", str(tmp_path / "o"), "--html", "a.html"]) == 2
    assert "meshcat" in one_line_error(capsys, "track")
    assert os.listdir(tmp_path) == []


@pytest.fixture
def fake_viewer(monkeypatch):
    """The viewer replaced by one that writes a small page (meshcat need not be installed)."""
    import afbdsc_nlink.views.meshcat as meshcat_view
    import afbdsc_nlink.views.meshcat._imports as imports

    pages = []

    def animate(result, robot=None, *, html=None, **kwargs):
        html.write_text("<html>animation</html>", encoding="utf-8")
        pages.append(html)
        return html

    monkeypatch.setattr(imports, "import_meshcat", lambda: (None, None))
    monkeypatch.setattr(meshcat_view, "animate", animate)
    return pages


def test_bare_html_name_goes_into_the_run_folder(tmp_path, monkeypatch, fake_viewer, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["track", *SHORT, "--out", "o", "--html", "anim.html"]) == 0
    assert (tmp_path / "o" / "anim.html").is_file() and not (tmp_path / "anim.html").exists()
    assert "anim.html" in json.loads((tmp_path / "o" / MANIFEST).read_text())["files"]
    assert "wrote the animation to o/anim.html" in capsys.readouterr().err


def test_html_with_a_folder_is_written_there_whole(tmp_path, monkeypatch, fake_viewer):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "anim.html").write_text("old page")
    assert main(["track", *SHORT, "--out", "o", "--html", "./anim.html"]) == 0
    assert (tmp_path / "anim.html").read_text() == "<html>animation</html>"
    assert fake_viewer[0].name != "anim.html"  # written to a temporary name, then renamed
    assert sorted(os.listdir(tmp_path)) == ["anim.html", "o"]


def test_html_path_inside_out_is_part_of_the_run_folder(tmp_path, fake_viewer):
    out = tmp_path / "o"
    assert main(["track", *SHORT, "--out", str(out), "--html", str(out / "a.html")]) == 0
    assert "a.html" in json.loads((out / MANIFEST).read_text())["files"]
    assert leftovers(tmp_path) == []


def test_interrupted_html_keeps_the_old_page(tmp_path, monkeypatch, fake_viewer):
    import afbdsc_nlink.views.meshcat as meshcat_view

    page = tmp_path / "page" / "anim.html"
    page.parent.mkdir()
    page.write_text("old page")

    def interrupted(result, robot=None, *, html=None, **kwargs):
        html.write_text("<html>half")
        raise KeyboardInterrupt

    monkeypatch.setattr(meshcat_view, "animate", interrupted)
    assert main(["track", *SHORT, "--out", str(tmp_path / "o"), "--html", str(page)]) == 130
    assert page.read_text() == "old page" and os.listdir(page.parent) == ["anim.html"]
    assert not (tmp_path / "o").exists()


def fake_reproduce(names, interrupt=False):
    """A stand-in for ``paper.reproduce`` that writes ``names`` (and may then be interrupted)."""

    def reproduce(out, **kwargs):
        for name in names:
            (out / name).parent.mkdir(parents=True, exist_ok=True)
            (out / name).write_text(name)
        if interrupt:
            raise KeyboardInterrupt
        return types.SimpleNamespace(models=(), notes=[], run_time_s=0.0, html=None)

    return reproduce


def test_reproduce_reruns_replace_the_folder_and_an_interrupt_keeps_it(tmp_path, monkeypatch):
    out = tmp_path / "paper"
    argv = ["reproduce", "--out", str(out), "--horizon", "1.5", "--quiet"]
    monkeypatch.setattr(paper, "reproduce", fake_reproduce(["report.md", "runs/p/a.npz"]))
    assert main(argv) == 0
    assert set(snapshot(out)) == {"report.md", "runs/p/a.npz", MANIFEST}
    monkeypatch.setattr(paper, "reproduce", fake_reproduce(["report.md"]))
    assert main(argv) == 0
    assert set(snapshot(out)) == {"report.md", MANIFEST}
    before = snapshot(out)
    monkeypatch.setattr(paper, "reproduce", fake_reproduce(["x.png"], interrupt=True))
    assert main(argv) == 130
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


def test_bench_writes_its_json_whole(tmp_path, capsys):
    out = tmp_path / "b.json"
    out.write_text("old\n")
    code = main(["bench", "--quick", "--benchmarks-dir", str(tmp_path), "--out", str(out)])
    assert code == 2 and "No benchmarks in" in one_line_error(capsys, "bench")
    assert out.read_text() == "old\n"
    assert sorted(os.listdir(tmp_path)) == ["b.json"]


@pytest.fixture
def python_ctrl_c():
    """Ctrl-C handled by Python's default handler, whatever an earlier test left installed."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture
def ignored_ctrl_c():
    """Ctrl-C ignored (as under ``nohup``), for the test's duration."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.usefixtures("ignored_ctrl_c")
def test_an_ignored_ctrl_c_during_the_swap_stays_ignored(tmp_path, monkeypatch):
    out = tmp_path / "run"
    real_rename = os.rename

    def rename_after_ctrl_c(src, dst):
        if ".afbdsc-new." in os.fspath(src):
            signal.raise_signal(signal.SIGINT)
        real_rename(src, dst)

    monkeypatch.setattr(os, "rename", rename_after_ctrl_c)
    assert main(["track", *SHORT, "--controller", "afbdsc", "--out", str(out)]) == 0
    monkeypatch.undo()
    assert (out / "result_afbdsc.npz").is_file() and leftovers(tmp_path) == []


@pytest.mark.usefixtures("python_ctrl_c")
def test_ctrl_c_during_the_swap_is_held_until_the_new_folder_is_in_place(tmp_path, monkeypatch):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--controller", "afbdsc,pd_gravity", "--out", str(out)]) == 0
    real_rename = os.rename

    def rename_after_ctrl_c(src, dst):
        if ".afbdsc-new." in os.fspath(src):  # the swap itself, no other rename of the run
            # Delivered to this thread and handled before raise_signal returns (os.kill
            # may hand it to another thread, to be handled at some later moment).
            signal.raise_signal(signal.SIGINT)
        real_rename(src, dst)

    monkeypatch.setattr(os, "rename", rename_after_ctrl_c)
    assert main(["track", *SHORT, "--controller", "afbdsc", "--out", str(out)]) == 130
    monkeypatch.undo()
    assert (out / "result_afbdsc.npz").is_file() and not (out / "result_pd_gravity.npz").exists()
    assert "result_afbdsc.npz" in json.loads((out / MANIFEST).read_text())["files"]
    assert leftovers(tmp_path) == []


def test_metrics_table_says_what_its_columns_mean(run_track, tmp_path, capsys):
    rc, _ = run_track(tmp_path)
    text = capsys.readouterr().out
    assert rc == 0
    for piece in ("e = q - q_d", "RMSE after 1 s:", "max|τ|:", "TV(τ) after 1 s:", "metrics.json"):
        assert piece in text


def test_bare_html_name_goes_into_out(run_track, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    pytest.importorskip("meshcat")
    rc, out = run_track(tmp_path, "--html", "anim.html")
    assert rc == 0 and (out / "anim.html").is_file() and not (tmp_path / "anim.html").exists()


HELD_UNDER_THE_DEFAULT_ACTION = """
import signal, sys
from pathlib import Path
from afbdsc_nlink._outputs import _sigint_deferred
signal.signal(signal.SIGINT, signal.SIG_DFL)
with _sigint_deferred():
    signal.raise_signal(signal.SIGINT)
    Path(sys.argv[1]).write_text("the block finished")
sys.exit(0)
"""


def test_ctrl_c_held_under_the_default_action_ends_the_process_once_the_block_is_done(tmp_path):
    flag = tmp_path / "flag"
    code = [sys.executable, "-c", HELD_UNDER_THE_DEFAULT_ACTION, str(flag)]
    proc = subprocess.run(code, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == -signal.SIGINT, proc.stderr
    assert flag.read_text() == "the block finished"
