"""Imports stay lazy and leave the caller alone: the package, --version, the figure modules."""

import subprocess
import sys


def _run(code: str) -> str:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()


def test_importing_the_figure_modules_keeps_the_callers_matplotlib_backend():
    code = (
        "import matplotlib; matplotlib.use('pdf');"
        "import afbdsc_nlink.views.plots, afbdsc_nlink.views.paper_figures;"
        "print(matplotlib.get_backend())"
    )
    assert _run(code) == "pdf"


def test_version_and_help_import_nothing_heavy():
    code = (
        "import sys, contextlib, io\n"
        "from afbdsc_nlink.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try: main(['--version'])\n"
        "    except SystemExit: pass\n"
        "heavy = ('numpy', 'pinocchio', 'matplotlib', 'scipy')\n"
        "print(sorted(m for m in heavy if m in sys.modules))"
    )
    assert _run(code) == "[]"


def test_import_of_the_package_is_lazy():
    code = "import sys, afbdsc_nlink; print('pinocchio' in sys.modules)"
    assert _run(code) == "False"


def test_optuna_is_imported_only_when_a_tune_runs():
    code = (
        "import sys, afbdsc_nlink, afbdsc_nlink.tuning, afbdsc_nlink.tuning.gains_file\n"
        "from afbdsc_nlink.cli.main import build_parser\n"
        "build_parser()\n"
        "print('optuna' in sys.modules)"
    )
    assert _run(code) == "False"
