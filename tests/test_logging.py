"""The library logs through `logging.getLogger("afbdsc_nlink")`; the command line sets its level."""

import logging
import subprocess
import sys

import pytest

import afbdsc_nlink as A
from afbdsc_nlink import _log
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli.logs import StderrHandler


def test_the_library_installs_only_a_null_handler():
    handlers = logging.getLogger("afbdsc_nlink").handlers
    assert handlers and all(isinstance(h, logging.NullHandler) for h in handlers)


def test_module_loggers_are_children_of_the_library_logger():
    library = logging.getLogger("afbdsc_nlink")
    for logger in (_log.get_logger("afbdsc_nlink.tuning.search"), _log.get_logger("x")):
        ancestors = []
        while logger.parent is not None:
            logger = logger.parent
            ancestors.append(logger)
        assert library in ancestors
    assert _log.get_logger("x").name == "afbdsc_nlink.x"


def test_importing_the_library_prints_nothing_and_logs_nothing_unasked():
    code = (
        "import logging, afbdsc_nlink as A\n"
        "logging.getLogger('afbdsc_nlink').info('shown only if configured')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "" and out.stderr == ""


def test_a_tune_logs_one_info_record_per_trial(caplog):
    pytest.importorskip("optuna")
    u = A.Uncertainty(inertia_scale=(0.9, 1.1))
    with caplog.at_level(logging.INFO, logger="afbdsc_nlink"):
        A.tune("two_link", None, 1.05, uncertainty=u, runs=1, trials=2, workers=1)
    lines = [r for r in caplog.records if r.name == "afbdsc_nlink.tuning.search"]
    assert len(lines) == 2 and all(r.levelno == logging.INFO for r in lines)
    assert lines[0].getMessage().startswith("tune: trial 0 (1/2)")


def test_a_tune_without_progress_logs_nothing(caplog):
    pytest.importorskip("optuna")
    u = A.Uncertainty(inertia_scale=(0.9, 1.1))
    with caplog.at_level(logging.DEBUG, logger="afbdsc_nlink"):
        A.tune("two_link", None, 1.05, uncertainty=u, runs=1, trials=1, workers=1,
               progress=False)  # fmt: skip
    assert not [r for r in caplog.records if r.name == "afbdsc_nlink.tuning.search"]


TRACK = ["track", "--robot", "two_link", "--duration", "1.1", "--controllers", "pd_gravity"]


def test_the_command_line_shows_progress_by_default(tmp_path, capsys):
    assert main([*TRACK, "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "robot two_link: n = 2" in err and "wrote " in err and "100%" in err


@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_leaves_only_warnings_and_errors(tmp_path, capsys, where):
    out = str(tmp_path / "o")
    argv = ["--quiet", *TRACK, "--out", out] if where == "before" else [*TRACK, "--out", out, "-q"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert "RMSE" in captured.out  # the result itself is still printed


def test_verbose_shows_the_librarys_debug_records(capsys, monkeypatch):
    from afbdsc_nlink.cli import robots

    def logging_command(args):
        logging.getLogger("afbdsc_nlink.somewhere").debug("a detail")
        logging.getLogger("afbdsc_nlink.somewhere").info("progress")
        return 0

    monkeypatch.setattr(robots, "run", logging_command)  # the parser is built with it
    assert main(["robots"]) == 0
    err = capsys.readouterr().err
    assert "progress" in err and "a detail" not in err
    assert main(["-v", "robots"]) == 0
    assert "a detail" in capsys.readouterr().err
    assert main(["robots", "--verbose"]) == 0
    assert "a detail" in capsys.readouterr().err
    assert main(["robots", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_the_command_line_gives_the_logger_back_as_it_was(tmp_path):
    logger = logging.getLogger("afbdsc_nlink")
    before = (logger.level, list(logger.handlers))
    assert main(["robots"]) == 0
    assert (logger.level, list(logger.handlers)) == before


def test_a_library_warning_record_is_one_prefixed_line(capsys):
    handler = StderrHandler("sweep")
    record = logging.LogRecord("afbdsc_nlink.study", logging.WARNING, "", 0, "a\n  b", (), None)
    handler.emit(record)
    assert capsys.readouterr().err == "afbdsc-nlink sweep: warning: a b\n"


def test_a_record_is_written_in_command_line_syntax(capsys):
    handler = StderrHandler("track")
    text = "cut an arm out with chain=(root_link, tip_link)"
    handler.emit(logging.LogRecord("afbdsc_nlink.cli", logging.INFO, "", 0, text, (), None))
    assert capsys.readouterr().err == "cut an arm out with --chain ROOT,TIP\n"


def test_an_announcement_nobody_logs_is_written_on_stderr(capsys):
    logger = logging.getLogger("afbdsc_nlink.announce_test")
    _log.announce(logger, "open %s", "http://127.0.0.1:7000")
    assert "open http://127.0.0.1:7000" in capsys.readouterr().err


def test_an_announcement_a_handler_shows_is_only_logged(capsys, caplog):
    logger = logging.getLogger("afbdsc_nlink.announce_test")
    with caplog.at_level(logging.INFO, logger="afbdsc_nlink"):
        _log.announce(logger, "open %s", "http://127.0.0.1:7000")
    assert capsys.readouterr().err == ""
    assert caplog.records[-1].getMessage() == "open http://127.0.0.1:7000"


def test_verbose_shows_the_options_a_command_ran_with(capsys):
    assert main(["-v", "robots"]) == 0
    assert "afbdsc-nlink robots: options {" in capsys.readouterr().err
