"""``track --path FILE``: a task-space path file is the reference, measured where the tool is."""

import json

import afbdsc_nlink as A
from afbdsc_nlink.cli import main

#: A 2 cm circle beside UR5's tool at its home pose, slow enough to track in a 1 s run.
CIRCLE = {"kind": "circle", "centre": [-0.02, 0, 0], "radius": 0.02, "speed": 0.05,
          "relative": True}  # fmt: skip


def write(tmp_path, spec):
    file = tmp_path / "path.json"
    file.write_text(json.dumps(spec), encoding="utf-8")
    return file


def test_a_json_circle_on_ur5_is_tracked_and_its_task_metrics_written(tmp_path, capsys, ur5):
    file = write(tmp_path, CIRCLE)
    out = tmp_path / "o"
    rc = main(["track", "--robot", "ur5", "--path", str(file), "--duration", "1",
               "--t-settle", "0.2", "--controllers", "computed_torque", "--out", str(out),
               "-q"])  # fmt: skip
    assert rc == 0
    written = json.loads((out / "metrics.json").read_text())["computed_torque"]
    ref = A.task_reference(ur5, A.read_task_path(file, ur5))
    result = A.TrackingResult.load(out / "result_computed_torque.npz")
    expected = A.task_metrics(result, ref, ur5)
    assert {k: written[k] for k in expected} == expected
    assert "position RMSE [mm]" in capsys.readouterr().out


def test_the_reference_is_the_paths_ik(tmp_path, ur5):
    file = write(tmp_path, CIRCLE)
    out = tmp_path / "o"
    rc = main(["track", "--robot", "ur5", "--path", str(file), "--duration", "0.05",
               "--t-settle", "0", "--controllers", "computed_torque", "--out", str(out),
               "-q"])  # fmt: skip
    assert rc == 0
    result = A.TrackingResult.load(out / "result_computed_torque.npz")
    ref = A.task_reference(ur5, A.read_task_path(file, ur5))
    q_d, _, _ = ref.samples(result.t)
    assert (result.q_d == q_d).all()  # the same reference, sampled at the same times


def test_a_bad_path_file_is_one_line_naming_its_field(tmp_path, capsys):
    file = write(tmp_path, {**CIRCLE, "radius": -1})
    rc = main(["track", "--robot", "ur5", "--path", str(file), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("afbdsc-nlink track: error: --path") and "radius" in err
    assert not (tmp_path / "o").exists()


def test_a_path_beside_the_sines_options_is_refused(tmp_path, capsys):
    file = write(tmp_path, CIRCLE)
    rc = main(["track", "--robot", "ur5", "--path", str(file), "--amplitude", "0.2",
               "--out", str(tmp_path / "o")])  # fmt: skip
    assert rc == 2
    err = capsys.readouterr().err
    assert "--path" in err and "--amplitude" in err


def test_certify_checks_the_run_against_the_paths_reference(tmp_path, capsys, ur5):
    file = write(tmp_path, CIRCLE)
    out = tmp_path / "o"
    rc = main(["track", "--robot", "ur5", "--path", str(file), "--duration", "0.3",
               "--t-settle", "0.1", "--certify", "--out", str(out), "-q"])  # fmt: skip
    assert rc == 0
    result = A.TrackingResult.load(out / "result_afbdsc.npz")
    ref = A.task_reference(ur5, A.read_task_path(file, ur5))
    assert A.certify(result, reference=ref).report() in capsys.readouterr().out
