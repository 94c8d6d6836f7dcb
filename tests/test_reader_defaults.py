"""For the reader: the gains on the command line, the effort-limit warning, the page's clock
and the wireframe ghost."""

import base64
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli import main
from afbdsc_nlink.cli import options as cli_options
from afbdsc_nlink.cli import track as track_cli
from afbdsc_nlink.cli.main import build_parser


def run_track(tmp_path: Path, *extra: str) -> tuple[int, Path]:
    out = tmp_path / "out"
    argv = ["track", "--robot", "two_link", "--duration", "1.1", "--out", str(out), *extra]
    return main(argv), out


def test_k1_flag_reaches_the_afbdsc_run(tmp_path):
    rc, out = run_track(tmp_path, "--k1", "200")
    assert rc == 0
    gains = A.TrackingResult.load(out / "result_afbdsc.npz").info["gains"]
    assert gains["k1"] == 200.0
    assert gains["k2"] == A.AfbdscGains().k2  # the others keep the paper's values


def test_gamma_sets_both_adaptation_gains_and_the_others_reach_bafc(tmp_path):
    rc, out = run_track(
        tmp_path, "--controller", "afbdsc,bafc,pd_gravity", "--gamma", "0.02", "--k2", "30",
        "--tau-f", "0.05", "--d0", "0.5",
    )  # fmt: skip
    assert rc == 0
    for name in ("afbdsc", "bafc"):
        gains = A.TrackingResult.load(out / f"result_{name}.npz").info["gains"]
        assert gains["gamma1"] == gains["gamma2"] == 0.02
        assert gains["k2"] == 30.0 and gains["d0"] == 0.5 and gains["tau_f"] == 0.05


def test_epsilon_flag_builds_the_settings(tmp_path):
    rc, out = run_track(tmp_path, "--robust", "tanh", "--epsilon", "0.2")
    assert rc == 0
    settings = A.TrackingResult.load(out / "result_afbdsc.npz").info["settings"]
    assert settings["epsilon"] == 0.2 and settings["robust"] == "tanh"


def test_epsilon_with_sign_and_gains_without_afbdsc_say_they_are_unused(tmp_path, capsys):
    rc, _ = run_track(tmp_path, "--epsilon", "0.2", "--k1", "150", "--controller", "pd_gravity")
    err = capsys.readouterr().err
    assert rc == 0
    assert "--epsilon is unused with --robust sign" in err
    assert "--k1, --epsilon only apply to the afbdsc and bafc controllers" in err


@pytest.mark.parametrize(
    ("flag", "value", "piece"),
    [
        ("--k1", "-1", "k1 must be finite and > 0"),
        ("--k2", "nan", "k2 must be finite and > 0"),
        ("--gamma", "0", "gamma1 must be finite and > 0"),
        ("--d0", "-0.5", "d0 must be finite and >= 0"),
        ("--tau-f", "1e-4", "shorter than the control period"),
        ("--epsilon", "0", "epsilon"),
    ],
)
def test_bad_gain_is_refused_with_the_flag_and_status_2(tmp_path, capsys, flag, value, piece):
    rc, out = run_track(tmp_path, flag, value)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert err[-1].startswith(f"afbdsc-nlink track: error: {flag} ")
    assert piece in err[-1]
    assert not out.exists()  # refused before anything is written


def test_gain_flags_help_gives_the_library_defaults():
    gains, settings = A.AfbdscGains(), A.AfbdscSettings()
    for flag, (names, default, text) in cli_options.GAIN_FLAGS.items():
        for name in names:
            source = settings if name == "epsilon" else gains
            assert getattr(source, name) == default, (flag, name)
        assert "[" in text or "no unit" in text  # every help names the unit
    parser = build_parser()
    sub = next(a for a in parser._actions if getattr(a, "choices", None) and "track" in a.choices)
    help_text = sub.choices["track"].format_help()
    for flag in cli_options.GAIN_FLAGS:
        assert flag in help_text
    assert "the paper's 100" in help_text and "Fig. 6(b)" in help_text


def fake(limit, tau, joints=("j1", "j2")):
    robot = SimpleNamespace(effort_limit=np.asarray(limit, dtype=float), joint_names=list(joints))
    tau = np.asarray(tau, dtype=float)
    result = SimpleNamespace(tau=tau, metrics={"max_abs_tau": np.abs(tau).max(axis=0).tolist()})
    return robot, result


def test_effort_warning_names_joint_peak_and_limit(capsys):
    robot, res = fake([87.0, np.inf], [[10.0, 500.0], [-89.2, 1.0]])
    track_cli._warn_effort(robot, {"afbdsc": res, "pd_gravity": fake([87, 87], [[1, 1]])[1]})
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert "warning" in lines[0] and "afbdsc asks 89.2 N·m of joint j1 (limit 87 N·m)" in lines[0]
    assert "pd_gravity" not in lines[0] and "--torque-limit urdf" in lines[0]


def test_no_effort_warning_within_or_without_limits(capsys):
    track_cli._warn_effort(*_as_call(fake([87.0, 87.0], [[86.0, -87.0]])))
    track_cli._warn_effort(*_as_call(fake([np.inf, 0.0], [[1e6, 1e6]])))
    assert capsys.readouterr().err == ""


def _as_call(pair):
    robot, res = pair
    return robot, {"afbdsc": res}


def test_panda_over_its_effort_limit_warns_once_unless_limited(tmp_path, capsys):
    argv = ["track", "--robot", "panda", "--payload", "8", "--duration", "1.1", "--log-every",
            "10"]  # fmt: skip
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    (line,) = [x for x in err.splitlines() if "effort limits" in x]
    assert re.search(r"afbdsc asks [0-9.]+ N·m of joint panda_joint\d \(limit 87 N·m\)", line)
    assert main([*argv, "--out", str(tmp_path / "b"), "--torque-limit", "urdf"]) == 0
    assert "effort limits" not in capsys.readouterr().err


def test_metrics_table_says_what_its_columns_mean(tmp_path, capsys):
    rc, _ = run_track(tmp_path)
    text = capsys.readouterr().out
    assert rc == 0
    for piece in ("e = q - q_d", "RMSE after 1 s:", "max|τ|:", "TV(τ) after 1 s:", "metrics.json"):
        assert piece in text


def test_bare_html_name_goes_into_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    pytest.importorskip("meshcat")
    rc, out = run_track(tmp_path, "--html", "anim.html")
    assert rc == 0 and (out / "anim.html").is_file() and not (tmp_path / "anim.html").exists()


def page_commands(html: Path) -> list[dict]:
    umsgpack = pytest.importorskip("umsgpack")
    block = html.read_text(encoding="utf-8").split("var commands = [", 1)[1].split("];", 1)[0]
    return [
        umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'"([A-Za-z0-9+/=]+)"', block)
    ]


@pytest.mark.parametrize("name", ["two_link", "ur5"])
def test_page_has_a_clock_and_a_wireframe_ghost(name, request, tmp_path):
    pytest.importorskip("meshcat")
    robot = request.getfixturevalue(name)
    t = np.linspace(0.5, 1.5, 11)
    q = np.tile(0.1 * np.arange(robot.n), (t.size, 1)) + 0.3 * t[:, None]
    zeros = np.zeros_like(q)
    result = A.TrackingResult(t, q, zeros, q + 0.01, zeros, zeros, np.zeros(t.size))
    html = result.animate(robot=robot, html=tmp_path / "page.html", speed=2.0, fps=10)
    text = html.read_text(encoding="utf-8")
    assert '<div id="clock"' in text and "viewer.animator.time" in text
    assert "var start = 0.5, speed = 2.0, end = 1.5;" in text
    objects = [c for c in page_commands(html) if c["type"] == "set_object"]
    ghost = [c for c in objects if c["path"].startswith("/meshcat/reference/")]
    robot_parts = [c for c in objects if c["path"].startswith("/meshcat/robot/")]
    assert ghost and robot_parts
    assert all(c["object"]["materials"][0]["wireframe"] for c in ghost)
    for c in robot_parts:  # the robot itself stays solid
        assert not any(m.get("wireframe") for m in c["object"].get("materials", []))


def test_track_warns_once_when_the_torque_exceeds_the_effort_limits(panda):
    import warnings

    import afbdsc_nlink as A

    ref = A.default_reference(panda)
    start = ref(0.0).q + 0.05  # a 50 mrad start: the transient asks more than the URDF allows
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        A.track(panda, ref, 1.2, q0=start)
    over = [w for w in caught if issubclass(w.category, A.TorqueLimitWarning)]
    assert len(over) == 1 and "effort limit" in str(over[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error", A.TorqueLimitWarning)
        A.track(panda, ref, 1.2, q0=start, torque_limit="urdf")


def test_a_reference_that_jumps_warns_about_its_acceleration(two_link):
    import numpy as np
    import pytest

    import afbdsc_nlink as A

    def step(t):
        return np.array([0.0 if t < 0.5 else 0.1, 0.0])

    with pytest.warns(A.ReferenceAccelerationWarning, match="is q_d smooth"):
        A.track(two_link, step, 1.2, torque_limit=[1e6, 1e6])
