"""Public arguments checked at the boundary, with a message naming the argument and the form
expected; a study too large for this machine refused with the figure before any work; study
files validated on reading and written into a folder created if needed."""

import json

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.study import Study, limits, sweep

SMALL = {"runs": 2, "t_settle": 0.1, "workers": 1, "progress": False}
DURATION = 0.2
STUDY_KEY = b"afbdsc_nlink.study"


@pytest.fixture(scope="module")
def study():
    return sweep("two_link", None, DURATION, **SMALL)


@pytest.mark.parametrize(
    ("tolerance", "shown"), [(float("nan"), "got nan"), (-0.1, "got -0.1"), ("0.1", "(str)")]
)
def test_summary_refuses_a_tolerance_that_is_not_a_finite_number_at_least_0(
    study, tolerance, shown
):
    with pytest.raises(A.InvalidInputError, match=r"tolerance must be a finite number >= 0 rad"):
        study.summary(tolerance)
    with pytest.raises(A.InvalidInputError, match=shown):
        study.summary(tolerance)


def test_sweep_refuses_a_progress_callback_of_one_argument():
    with pytest.raises(A.InvalidInputError, match=r"progress must be a callable\(done, total\)"):
        sweep("two_link", None, DURATION, **{**SMALL, "progress": lambda fraction: None})


def test_sweep_refuses_a_progress_that_is_neither_a_bool_nor_callable():
    with pytest.raises(A.InvalidInputError, match="progress must be True, False or a callable"):
        sweep("two_link", None, DURATION, **{**SMALL, "progress": "yes"})


def test_sweep_takes_a_progress_callback_with_an_optional_third_argument():
    calls = []

    def progress(done, total, extra=None):
        calls.append((done, total))

    sweep("two_link", None, DURATION, **{**SMALL, "progress": progress})
    assert calls[-1] == (2, 2)


def test_sweep_takes_a_generator_of_controller_names():
    names = (name for name in ("pd_gravity", "afbdsc"))
    study = sweep("two_link", None, DURATION, controllers=names, **SMALL)
    assert study.info["controllers"] == ["pd_gravity", "afbdsc"]


def test_a_study_too_large_for_this_machine_is_refused_with_both_figures(monkeypatch, tmp_path):
    monkeypatch.setattr(limits, "available_memory", lambda: 1_000_000)
    calls = []
    with pytest.raises(A.InvalidInputError, match=r"needs at least .* MB of memory.*has 1 MB"):
        sweep("two_link", None, DURATION, runs=10_000, t_settle=0.1, workers=1,
              progress=lambda done, total: calls.append(done), store=tmp_path / "s")  # fmt: skip
    assert calls == [] and not (tmp_path / "s").exists()  # refused before any work


def test_a_study_of_ten_billion_runs_is_refused_before_allocating():
    with pytest.raises(A.InvalidInputError, match="a study of 10000000000 runs"):
        sweep("two_link", None, DURATION, **{**SMALL, "runs": 10**10})


def test_the_memory_estimate_counts_the_logs():
    args = {"runs": 1000, "controllers": 2, "n": 7, "steps": 10_000, "batch": 128}
    without = limits.study_bytes(**args, log_samples=None)
    with_logs = limits.study_bytes(**args, log_samples=1001)
    assert with_logs - without == 1000 * 2 * 1001 * 2 * 7 * 8 * 2


def test_study_save_creates_its_folder(study, tmp_path):
    path = study.save(tmp_path / "a" / "b" / "study.parquet")
    pd.testing.assert_frame_equal(Study.load(path).table, study.table)


def test_study_save_refuses_a_folder_that_is_a_file(study, tmp_path):
    (tmp_path / "f").write_text("a file")
    with pytest.raises(A.InvalidInputError, match="is a file, not a folder"):
        study.save(tmp_path / "f" / "study.parquet")


def write_parquet(path, frame, description):
    table = pa.Table.from_pandas(frame, preserve_index=False)
    pq.write_table(table.replace_schema_metadata({STUDY_KEY: description}), path)


def test_study_load_refuses_a_description_that_is_not_json(study, tmp_path):
    path = tmp_path / "s.parquet"
    write_parquet(path, study.table, b"{not json")
    with pytest.raises(A.InvalidInputError, match="its description is not JSON"):
        Study.load(path)


def test_study_load_refuses_a_description_that_is_not_an_object(study, tmp_path):
    path = tmp_path / "s.parquet"
    write_parquet(path, study.table, b"[1, 2]")
    with pytest.raises(A.InvalidInputError, match="a JSON list, expected an object"):
        Study.load(path)


def test_study_load_refuses_a_table_without_the_study_columns(study, tmp_path):
    path = tmp_path / "s.parquet"
    write_parquet(path, study.table.drop(columns="diverged"), json.dumps(study.info).encode())
    with pytest.raises(A.InvalidInputError, match=r"lacks the columns \['diverged'\]"):
        Study.load(path)


def test_study_load_refuses_a_t_settle_that_is_not_a_number(study, tmp_path):
    path = tmp_path / "s.parquet"
    write_parquet(path, study.table, json.dumps({**study.info, "t_settle": "soon"}).encode())
    with pytest.raises(A.InvalidInputError, match="its t_settle is 'soon'"):
        Study.load(path)


def test_load_robot_takes_one_package_folder_as_a_string(tmp_path):
    robot = A.load_robot("two_link", package_dirs=str(tmp_path))
    assert str(tmp_path) in robot.package_dirs and "/" not in robot.package_dirs


def test_load_robot_takes_one_package_folder_as_a_path(tmp_path):
    assert str(tmp_path) in A.load_robot("two_link", package_dirs=tmp_path).package_dirs


def test_load_robot_refuses_package_dirs_that_are_not_folders():
    with pytest.raises(A.InvalidInputError, match="package_dirs must be a folder or a sequence"):
        A.load_robot("two_link", package_dirs=3)


def test_a_xacro_file_is_refused_as_a_xacro_file(tmp_path):
    path = tmp_path / "arm.urdf.xacro"
    path.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="arm"/>')
    with pytest.raises(A.RobotLoadError, match=r"is a xacro file .*expand it first"):
        A.load_robot(path)


def test_a_scenario_takes_none_for_its_mappings(two_link):
    spec = A.RunSpec(two_link, None, 1.2, controller_options=None, info=None)
    assert spec.specs[0].options == {} and spec.info == {}


@pytest.mark.parametrize("name", ["controller_options", "info"])
def test_a_scenario_refuses_a_mapping_field_that_is_not_a_mapping(two_link, name):
    with pytest.raises(A.InvalidInputError, match=f"{name} must be a mapping, got list"):
        A.RunSpec(two_link, None, 1.2, **{name: [1, 2]})


@pytest.mark.parametrize("n", [2.5, -1, 0, True])
def test_sine_reference_refuses_an_n_that_is_not_a_positive_integer(n):
    with pytest.raises(A.InvalidInputError, match="n must be an integer >= 1"):
        A.SineReference([0.3, 0.5], 1.0, n=n)


def test_an_absurd_armature_is_blamed_on_the_armature_not_the_urdf(two_link):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    with pytest.raises(A.InvalidInputError, match=r"armature 1e\+30 kg·m² is over"):
        MujocoPlant(two_link, armature=1e30)


def test_a_large_but_real_armature_passes_the_engines_check(two_link):
    pytest.importorskip("mujoco")
    from afbdsc_nlink.sim.mujoco_plant import MujocoPlant

    assert MujocoPlant(two_link, armature=1e3).armature.tolist() == [1e3, 1e3]


def test_sweep_refuses_an_uncertainty_of_another_type():
    with pytest.raises(A.InvalidInputError, match=r"uncertainty must be an Uncertainty\(...\)"):
        sweep("two_link", None, DURATION, **SMALL, uncertainty={"payload": 1.0})
