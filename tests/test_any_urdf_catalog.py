"""``list_robots()`` and ``afbdsc-nlink robots``: every name listed loads, with the n listed."""

import warnings

import pytest

import afbdsc_nlink as A
from afbdsc_nlink.cli.main import main


@pytest.mark.parametrize("info", A.list_robots(), ids=lambda info: info.name)
def test_every_listed_robot_loads_with_its_n_and_no_warning(info):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = info.load()
    assert robot.n == info.n
    assert len(robot.continuous_joints) == info.continuous
    if info.chain is not None:
        assert robot.chain == info.chain and robot.flange == info.chain[1]


def test_floating_base_robots_listed_need_their_chain():
    floating = [i for i in A.list_robots() if i.name in ("talos", "g1", "b1_z1", "pr2")]
    assert len(floating) == 4
    for info in floating:
        assert info.needs_chain
        with pytest.raises(A.RobotLoadError, match=r"floating-base.*chain="):
            A.load_robot(info.name)


def test_the_robots_command_prints_every_name_and_its_chain(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for info in A.list_robots():
        assert info.name in out
    assert "--chain torso_2_link,arm_left_7_link" in out


def test_track_takes_chain_lock_and_package_dir(tmp_path, capsys):
    with warnings.catch_warnings():  # the command shows the library's warning as it is
        warnings.simplefilter("always", A.TorqueLimitWarning)
        code = main(
            ["track", "--robot", "talos", "--chain", "torso_2_link,arm_left_7_link",
             "--lock", "arm_left_7_joint", "--package-dir", str(tmp_path), "--duration", "1.05",
             "--out", str(tmp_path / "out")]
        )  # fmt: skip
    assert code == 0
    err = capsys.readouterr().err
    assert "n = 6 joints" in err and "above its effort limit" in err


def test_track_refuses_a_chain_that_is_not_two_links(tmp_path, capsys):
    code = main(["track", "--robot", "talos", "--chain", "torso_2_link", "--out", str(tmp_path)])
    assert code == 2
    assert "--chain 'torso_2_link' must be two link names ROOT,TIP" in capsys.readouterr().err


def test_track_prints_the_loaders_note_once(tmp_path, capsys):
    code = main(["track", "--robot", "double_pendulum", "--duration", "1.05",
                 "--out", str(tmp_path / "out")])  # fmt: skip
    assert code == 0
    assert capsys.readouterr().err.count("read as no position limit") == 1


def test_list_robots_is_in_order_of_n_and_lists_the_so_arms():
    ns = [info.n for info in A.list_robots()]
    assert ns == sorted(ns)
    names = {info.name: info for info in A.list_robots()}
    assert names["so100"].chain == ("base", "gripper")
    assert names["so101"].chain == ("base_link", "gripper_link")
    assert names["baxter"].locked_joints == ()  # the chain locks its grippers already


def test_robots_check_loads_each_robot_and_reports_it(capsys):
    assert main(["robots", "--check"]) == 0
    captured = capsys.readouterr()
    rows = {line.split()[0]: line for line in captured.out.splitlines()[1:]}
    for info in A.list_robots():
        assert f"loads (n = {info.n}," in rows[info.name]
    assert f"all {len(rows)} robots load" in captured.err


def test_robots_check_names_a_robot_that_does_not_load(monkeypatch, capsys):
    from afbdsc_nlink import model
    from afbdsc_nlink.model.catalog import RobotInfo

    listed = model.list_robots()
    missing = RobotInfo("no_such_arm", 6)
    monkeypatch.setattr(model, "list_robots", lambda: [*listed[:2], missing])
    assert main(["robots", "--check"]) == 1
    captured = capsys.readouterr()
    row = next(line for line in captured.out.splitlines() if line.startswith("no_such_arm"))
    assert "FAILED: RobotLoadError" in row
    assert "1 of 3 robots did not load" in captured.err
