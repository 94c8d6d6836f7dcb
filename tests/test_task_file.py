"""Task paths read from a file: a CSV of timed poses or a JSON line or circle, bad files named."""

import json
import math

import numpy as np
import pytest

import afbdsc_nlink as A


def _csv(tmp_path, text, name="path.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_a_csv_of_positions_is_a_path_through_its_samples(tmp_path, ur5):
    rows = "\n".join(f"{0.5 * k},0.4,{0.1 + 0.01 * k},0.4" for k in range(6))
    path = A.read_task_path(_csv(tmp_path, "# a line in y\nt,x,y,z\n" + rows + "\n"), ur5)
    assert path.kind == "samples" and path.duration == 2.5
    p, _ = path.position(np.array([0.0, 1.0, 2.5]))
    np.testing.assert_allclose(p, [[0.4, 0.10, 0.4], [0.4, 0.12, 0.4], [0.4, 0.15, 0.4]])
    assert path.rotation(np.array([0.0])) is None


def test_a_csv_with_quaternions_gives_orientations(tmp_path, ur5):
    s, c = math.sin(math.pi / 8), math.cos(math.pi / 8)  # 45° about z
    rows = [f"{k},0.4,0.1,0.4,0,0,{s if k == 3 else 0},{c if k == 3 else 1}" for k in range(4)]
    path = A.read_task_path(_csv(tmp_path, "\n".join(rows)), ur5)
    R = path.rotation(np.array([3.0]))[0]
    assert math.degrees(math.atan2(R[1, 0], R[0, 0])) == pytest.approx(45.0, abs=1e-9)


@pytest.mark.parametrize(
    "text, words",
    [
        ("t,x,y\n0,1,2\n", r"path.csv:1: the header must be t,x,y,z"),
        ("0,0,0,0\n1,0,0,0\n2,0,0\n", r"path.csv:3: expected 4 columns, got 3"),
        ("0,0,0,0\n1,0,nan,0\n", r"path.csv:2: column 'y' must be a finite number"),
        ("0,0,0,0\n1,0,x,0\n", r"path.csv:2: column 'y' must be a finite number, got 'x'"),
        ("0,0,0,0\n1,0,0,0\n1,0,0,0\n", r"path.csv:3: times must increase strictly"),
        ("0,0,0,0\n1,0,0,0\n", r"needs at least 4, got 2"),
        ("\n".join(f"{k},0,0,0,0,0,0,3" for k in range(4)), r"row 0 .* of norm 3"),
    ],
)
def test_a_bad_csv_is_refused_naming_the_line_and_field(tmp_path, ur5, text, words):
    with pytest.raises(A.InvalidInputError, match=words):
        A.read_task_path(_csv(tmp_path, text), ur5)


def _json(tmp_path, spec):
    path = tmp_path / "path.json"
    path.write_text(json.dumps(spec), encoding="utf-8")
    return path


def test_a_json_line_is_the_line(tmp_path, ur5):
    spec = {"kind": "line", "start": [0.4, 0.1, 0.4], "end": [0.4, 0.4, 0.4], "speed": 0.1}
    path = A.read_task_path(_json(tmp_path, spec), ur5)
    expected = A.TaskPath.line([0.4, 0.1, 0.4], [0.4, 0.4, 0.4], 0.1)
    t = np.linspace(0.0, expected.duration, 50)
    assert np.array_equal(path.position(t)[0], expected.position(t)[0])


def test_a_relative_json_circle_is_about_the_tool_at_home(tmp_path, ur5):
    spec = {"kind": "circle", "centre": [-0.1, 0, 0], "radius": 0.1, "speed": 0.1,
            "relative": True}  # fmt: skip
    path = A.read_task_path(_json(tmp_path, spec), ur5)
    start, _ = path.position(np.array([0.0]))
    np.testing.assert_allclose(start[0], A.frame_position(ur5), atol=1e-15)


@pytest.mark.parametrize(
    "spec, words",
    [
        ({"kind": "spiral"}, r"field 'kind' must be 'line' or 'circle', got 'spiral'"),
        ({"kind": "line", "start": [0, 0, 0], "speed": 0.1}, r"field 'end' is missing"),
        ({"kind": "line", "start": [0, 0], "end": [1, 0, 0], "speed": 0.1}, r"'start' must be"),
        ({"kind": "circle", "centre": [0, 0, 0], "radius": 0.1, "speed": "fast"}, r"'speed'"),
        ({"kind": "circle", "centre": [0, 0, 0], "radius": 0.1, "speed": 1, "radios": 1},
         r"unknown field\(s\) \['radios'\]"),
        ({"kind": "line", "start": [0, 0, 0], "end": [1, 0, 0], "speed": 0.1, "frame": "tol0"},
         r"no frame 'tol0'; close matches"),
    ],
)  # fmt: skip
def test_a_bad_json_is_refused_naming_the_field(tmp_path, ur5, spec, words):
    with pytest.raises(A.InvalidInputError, match=words):
        A.read_task_path(_json(tmp_path, spec), ur5)


def test_a_file_that_is_neither_is_refused(tmp_path, ur5):
    with pytest.raises(A.InvalidInputError, match="expected a .csv"):
        A.read_task_path(_csv(tmp_path, "0,0,0,0", name="path.txt"), ur5)
    with pytest.raises(A.InvalidInputError, match="does not exist"):
        A.read_task_path(tmp_path / "missing.csv", ur5)
    (tmp_path / "broken.json").write_text("{", encoding="utf-8")
    with pytest.raises(A.InvalidInputError, match=r"broken.json:1: not valid JSON"):
        A.read_task_path(tmp_path / "broken.json", ur5)
