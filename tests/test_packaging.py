"""A non-editable install still finds the built-in URDF."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_ships_builtin_urdf_and_loads_it(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(wheels), str(ROOT)],
        check=True,
    )  # fmt: skip
    (wheel,) = wheels.glob("afbdsc_nlink-*.whl")
    assert "afbdsc_nlink/robots/two_link.urdf" in zipfile.ZipFile(wheel).namelist()
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target),
         str(wheel)],
        check=True,
    )  # fmt: skip
    code = (
        "import afbdsc_nlink as A; r = A.load_robot('two_link'); "
        "print(A.__file__); print(r.urdf_path); print(r.n)"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env,
        cwd=tmp_path,
    ).stdout.split()  # fmt: skip
    assert out[0].startswith(str(target)), out
    assert out[1].startswith(str(target)) and out[2] == "2", out


def test_python_dash_m_runs_the_command_line():
    out = subprocess.run(
        [sys.executable, "-m", "afbdsc_nlink", "robots"], capture_output=True, text=True,
        timeout=300, check=False,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "two_link" in out.stdout and "panda" in out.stdout
