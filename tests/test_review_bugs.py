"""Bugs found in review of the first build, one test each."""

import subprocess
import sys

import numpy as np

import afbdsc_nlink as A


def test_a_constant_two_joint_tuple_is_a_constant_reference(two_link):
    ref = A.sim.as_reference((0.1, 0.2), 2)
    assert isinstance(ref, A.SineReference)
    np.testing.assert_array_equal(ref(3.0).q, [0.1, 0.2])
    np.testing.assert_array_equal(ref(3.0).dq, [0.0, 0.0])


def test_samples_given_as_a_pair_are_still_samples():
    t = np.linspace(0, 1, 11)
    ref = A.sim.as_reference((t, np.column_stack([t, 2 * t])), 2)
    assert isinstance(ref, A.SampledReference)


def test_step_accepts_lists(two_link):
    ctrl = A.AFBDSC(two_link)
    ref = A.SineReference([0.3, 0.5], 1.0)(0.0)
    tau = ctrl.step(0.0, [0.0, 0.0], [0.3, 0.5], (list(ref.q), list(ref.dq), list(ref.ddq)))
    assert tau.shape == (2,) and np.all(np.isfinite(tau))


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


def test_cli_constants_agree_with_the_library():
    from afbdsc_nlink.cli import reproduce as cli_reproduce

    assert tuple(A.CONTROLLERS) == A.controller_names()
    assert cli_reproduce.MODELS == A.paper.MODELS
    assert cli_reproduce.PAPER_HORIZON == A.paper.PAPER_HORIZON


def test_track_all_goes_on_after_one_controller_diverges(tmp_path):
    import json

    from afbdsc_nlink.cli import main

    out = tmp_path / "out"
    # At dt = 20 ms BAFC's discrete loop is unstable on the two-link arm; the others track.
    rc = main(["track", "--robot", "two_link", "--controller", "all", "--dt", "0.02",
               "--duration", "1.2", "--out", str(out)])  # fmt: skip
    assert rc == 3
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == set(A.CONTROLLERS)
    assert metrics["bafc"]["diverged_at"] > 0
    for name in ("afbdsc", "computed_torque", "pd_gravity"):
        assert "rmse_after_1s" in metrics[name]
        assert (out / f"tracking_{name}.png").is_file() and (out / f"result_{name}.npz").is_file()
    assert (out / "result_bafc_partial.npz").is_file() and (out / "errors.png").is_file()
