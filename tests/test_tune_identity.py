"""A tune study's key: the robot's dynamics and the reference by value; a killed trial 0 reruns."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.tuning import Tuning, tune

optuna = pytest.importorskip("optuna")

#: One 0.3 s plant of the two-link arm, in this process.
TINY = {
    "duration": 0.3, "runs": 1, "t_settle": 0.1, "torque_limit": None, "workers": 1,
    "progress": False, "uncertainty": A.Uncertainty(inertia_scale=(0.9, 1.1)),
}  # fmt: skip

#: Seconds any step may take on a loaded machine (a deadline, never a duration).
DEADLINE_S = 300.0


def sine(t):
    return 0.1 * np.sin(t) * np.ones(2)


def names(storage):
    return sorted(s.study_name for s in optuna.get_all_study_summaries(storage))


def test_the_same_call_with_a_function_reference_resumes(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    first = tune("two_link", sine, trials=1, storage=storage, **TINY)
    again = tune("two_link", lambda t: 0.1 * np.sin(t) * np.ones(2), trials=2, storage=storage,
                 **TINY)  # fmt: skip
    assert again.study.study_name == first.study.study_name
    assert len(again.table) == 2 and names(storage) == [first.study.study_name]


def test_the_same_call_with_samples_resumes(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    t = np.linspace(0.0, 0.3, 31)
    q = 0.1 * np.sin(t)[:, None] * np.ones(2)
    first = tune("two_link", (t, q), trials=1, storage=storage, **TINY)
    again = tune("two_link", (t.copy(), q.copy()), trials=2, storage=storage, **TINY)
    assert again.study.study_name == first.study.study_name and len(again.table) == 2


def test_another_reference_is_another_study(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    tune("two_link", sine, trials=1, storage=storage, **TINY)
    tune("two_link", lambda t: 0.2 * np.sin(t) * np.ones(2), trials=1, storage=storage, **TINY)
    assert len(names(storage)) == 2


def test_the_key_holds_no_memory_address(tmp_path):
    tuning = tune("two_link", sine, trials=1, **TINY)
    text = json.dumps(tuning.config)
    assert not re.search(r"0x[0-9a-f]{6,}", text), text
    assert tuning.config["reference_digest"] and tuning.config["robot_digest"]


def edited_copy(tmp_path, mass_added):
    """The two-link URDF copied to tmp_path/arm.urdf, its first mass raised by ``mass_added``."""
    path = tmp_path / "arm.urdf"
    text = A.load_robot("two_link").urdf_path.read_text()
    text = re.sub(
        r'<mass value="([0-9.]+)"',
        lambda m: f'<mass value="{float(m.group(1)) + mass_added}"',
        text,
        count=1,
    )
    path.write_text(text)  # fmt: skip
    return path


def test_an_edited_urdf_at_the_same_path_is_another_study(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    path = edited_copy(tmp_path, 0.0)
    tune(str(path), None, trials=1, storage=storage, **TINY)
    edited_copy(tmp_path, 2.0)
    tune(str(path), None, trials=1, storage=storage, **TINY)
    assert len(names(storage)) == 2
    for name in names(storage):
        assert len(optuna.load_study(study_name=name, storage=storage).trials) == 1


def test_an_edited_urdf_under_a_given_study_name_is_refused(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    path = edited_copy(tmp_path, 0.0)
    tune(str(path), None, trials=1, storage=storage, study_name="arm", **TINY)
    edited_copy(tmp_path, 2.0)
    with pytest.raises(A.InvalidInputError, match="holds a study 'arm' of another tune"):
        tune(str(path), None, trials=1, storage=storage, study_name="arm", **TINY)


def test_two_robots_of_one_name_and_other_dynamics_are_two_studies(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    light = A.load_robot("two_link")
    heavy = A.load_robot(str(edited_copy(tmp_path, 2.0)))
    heavy.name = light.name
    tune(light, None, trials=1, storage=storage, **TINY)
    tune(heavy, None, trials=1, storage=storage, **TINY)
    assert len(names(storage)) == 2


#: A tune of one 20 s plant on the SQLite URL argv[1]: trial 0 runs long enough to be killed.
LONG = textwrap.dedent(
    """
    import sys
    import afbdsc_nlink as A
    from afbdsc_nlink.tuning import tune

    tune("two_link", None, 20.0, trials=1, runs=1, t_settle=0.1, workers=1, progress=False,
         torque_limit=None, storage=sys.argv[1],
         uncertainty=A.Uncertainty(inertia_scale=(0.9, 1.1)))
    """
)


def running_trials(storage):
    try:
        summaries = optuna.get_all_study_summaries(storage)
    except Exception:  # the file is being created
        return []
    out = []
    for s in summaries:
        study = optuna.load_study(study_name=s.study_name, storage=storage)
        out += [t for t in study.trials if t.state == optuna.trial.TrialState.RUNNING]
    return out


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_a_tune_killed_in_the_papers_trial_runs_it_again_on_resume(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    proc = subprocess.Popen([sys.executable, "-c", LONG, storage], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)  # fmt: skip
    try:
        deadline = time.monotonic() + DEADLINE_S
        while not running_trials(storage):  # trial 0, the paper's gains, has started
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "trial 0 never started"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=DEADLINE_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    (killed,) = running_trials(storage)
    assert killed.number == 0 and killed.user_attrs.get("paper")
    resumed = tune("two_link", None, 20.0, trials=1, runs=1, t_settle=0.1, workers=1,
                   progress=False, torque_limit=None, storage=storage,
                   uncertainty=A.Uncertainty(inertia_scale=(0.9, 1.1)))  # fmt: skip
    table = resumed.table
    done = table[(table["state"] == "COMPLETE")]
    assert list(done["paper"]) == [True]
    assert resumed.paper_values is not None
    assert resumed.best_gains == A.AfbdscGains()


def test_a_finished_papers_trial_is_not_queued_again(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    tune("two_link", None, trials=1, storage=storage, **TINY)
    study = optuna.load_study(study_name=names(storage)[0], storage=storage)
    assert [t.user_attrs.get("paper") for t in study.trials] == [True]
    again = tune("two_link", None, trials=2, storage=storage, **TINY)
    assert list(again.table["paper"]) == [True, False]


def test_load_of_a_folder_whose_storage_was_deleted_names_the_file(tmp_path):
    db = tmp_path / "tune.db"
    tuning = tune("two_link", None, trials=1, storage=f"sqlite:///{db}", **TINY)
    folder = tuning.save(tmp_path / "out")
    db.unlink()
    with pytest.raises(A.InvalidInputError, match=r"tuning.json: its storage .* is gone"):
        Tuning.load(folder)
    assert not db.exists()  # load never creates an empty database in its place


def test_load_of_a_truncated_tuning_json_names_the_file(tmp_path):
    folder = tune("two_link", None, trials=1, **TINY).save(tmp_path / "out")
    path = folder / "tuning.json"
    path.write_text(path.read_text()[:40])
    with pytest.raises(A.InvalidInputError, match=r"tuning.json is not a tune's description"):
        Tuning.load(folder)


@pytest.mark.parametrize("doc", ["[1, 2]", '{"config": {}}', '{"space": 3}'])
def test_load_of_a_foreign_tuning_json_names_the_file(tmp_path, doc):
    folder = tune("two_link", None, trials=1, **TINY).save(tmp_path / "out")
    (folder / "tuning.json").write_text(doc)
    with pytest.raises(A.InvalidInputError, match=r"tuning.json is not a tune's description"):
        Tuning.load(folder)


def test_load_of_a_damaged_trials_file_names_it(tmp_path):
    folder = tune("two_link", None, trials=1, **TINY).save(tmp_path / "out")
    (folder / "trials.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(A.InvalidInputError, match=r"trials.parquet cannot be read"):
        Tuning.load(folder)


def test_a_copied_folder_loads(tmp_path):
    db = tmp_path / "tune.db"
    tuning = tune("two_link", None, trials=1, storage=f"sqlite:///{db}", **TINY)
    folder = tuning.save(tmp_path / "out")
    shutil.copytree(folder, tmp_path / "copy")
    assert len(Tuning.load(tmp_path / "copy").table) == 1
