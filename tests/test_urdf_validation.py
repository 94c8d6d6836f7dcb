"""Physically impossible URDFs are refused at load, naming the file, the culprit and the fix.

One table of tiny hand-written URDFs, one row per mistake: each must raise a
``RobotLoadError`` whose message names the file, the offending link or joint and what was
expected. Valid arms (proper inertias, point masses, prismatic joints, massless frames carried
rigidly) and every robot we ship must still load.
"""

import os
import re

import numpy as np
import pytest

import afbdsc_nlink as A
from afbdsc_nlink.model.stderr import captured_stderr

LIMIT = '<limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>'
INERTIA = 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"'


def inertial(mass="1", inertia=INERTIA, origin='<origin xyz="0.2 0 0"/>'):
    """An ``<inertial>`` block (pass ``mass=None``/``inertia=None`` to leave a tag out)."""
    mass_tag = "" if mass is None else f'<mass value="{mass}"/>'
    inertia_tag = "" if inertia is None else f"<inertia {inertia}/>"
    return f"<inertial>{origin}{mass_tag}{inertia_tag}</inertial>"


def link(name, body=None):
    """A link; ``body`` defaults to a proper 1 kg inertial, ``""`` makes it massless."""
    return f'<link name="{name}">{inertial() if body is None else body}</link>'


def joint(name, parent, child, jtype="revolute", axis="0 0 1", origin="", limit=LIMIT):
    axis_tag = "" if axis is None else f'<axis xyz="{axis}"/>'
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
        f"{origin}{axis_tag}{limit}</joint>"
    )


def robot(*parts):
    return '<?xml version="1.0"?>\n<robot name="tiny">' + "".join(parts) + "</robot>\n"


def arm(l1=None, l2=None, j1="", j2="", axis1="0 0 1", axis2="0 1 0", extra=()):
    """A 2-joint arm base -j1-> l1 -j2-> l2; override a link body or a joint origin."""
    return robot(
        link("base", ""),
        link("l1", l1),
        link("l2", l2),
        joint("j1", "base", "l1", axis=axis1, origin=j1),
        joint("j2", "l1", "l2", axis=axis2, origin=j2 or '<origin xyz="0.4 0 0"/>'),
        *extra,
    )


def inertia(ixx, iyy, izz, ixy=0, ixz=0, iyz=0):
    return f'ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"'


# (id, URDF text, culprit named in the message, what the message says was expected, locked)
CASES = [
    # 1. zero joint axis on a moving joint
    ("zero-axis-revolute", arm(axis1="0 0 0"), "j1", "non-zero direction", ()),
    ("zero-axis-second-joint", arm(axis2="0 0 0"), "j2", "non-zero direction", ()),
    (
        "zero-axis-prismatic",
        robot(
            link("base", ""), link("slider"), joint("slide", "base", "slider", "prismatic", "0 0 0")
        ),
        "slide",
        "non-zero direction",
        (),
    ),
    # 2. mass
    ("negative-mass", arm(l1=inertial(mass="-1")), "l1", "finite mass > 0 kg", ()),
    ("nan-mass", arm(l2=inertial(mass="nan")), "l2", "finite mass > 0 kg", ()),
    ("inf-mass", arm(l2=inertial(mass="inf")), "l2", "finite mass > 0 kg", ()),
    ("non-numeric-mass", arm(l1=inertial(mass="heavy")), "l1", "finite mass > 0 kg", ()),
    ("inertial-without-mass", arm(l1=inertial(mass=None)), "l1", "finite mass > 0 kg", ()),
    # 3. inertia tensor
    ("inertial-without-inertia", arm(l2=inertial(inertia=None)), "l2", "6 entries", ()),
    ("inertia-missing-entry", arm(l2=inertial(inertia='ixx="1" iyy="1" izz="1"')), "l2", "ixy", ()),
    (
        "nan-inertia",
        arm(l1=inertial(inertia=inertia(0.01, 0.01, 0.01, ixy="nan"))),
        "l1",
        "finite number",
        (),
    ),
    (
        "inf-inertia",
        arm(l2=inertial(inertia=inertia(0.01, 0.01, "inf"))),
        "l2",
        "finite number",
        (),
    ),
    (
        "negative-principal-moment",
        arm(l1=inertial(inertia=inertia(-0.01, 0.01, 0.01))),
        "l1",
        "not positive semidefinite",
        (),
    ),
    (
        "indefinite-off-diagonal",
        arm(l2=inertial(inertia=inertia(0.01, 0.01, 0.01, ixy=0.05))),
        "l2",
        "not positive semidefinite",
        (),
    ),
    (
        "triangle-inequality",
        arm(l1=inertial(inertia=inertia(1.0, 0.01, 0.01))),
        "l1",
        "triangle inequality",
        (),
    ),
    (
        "triangle-inequality-rotated",
        arm(l2=inertial(inertia=inertia(0.5, 0.5, 0.1, ixy=0.45))),
        "l2",
        "triangle inequality",
        (),
    ),
    # 4. non-finite origins and axes
    ("nan-joint-origin", arm(j1='<origin xyz="nan 0 0"/>'), "j1", "3 finite numbers", ()),
    (
        "inf-joint-rpy",
        arm(j2='<origin xyz="0.4 0 0" rpy="0 inf 0"/>'),
        "j2",
        "3 finite numbers",
        (),
    ),
    (
        "nan-inertial-origin",
        arm(l2=inertial(origin='<origin xyz="0.1 0 0" rpy="nan 0 0"/>')),
        "l2",
        "3 finite numbers",
        (),
    ),
    (
        "inf-visual-origin",
        arm(
            l1=inertial()
            + '<visual><origin xyz="0 -inf 0"/><geometry><sphere radius="0.1"/></geometry></visual>'
        ),
        "l1",
        "3 finite numbers",
        (),
    ),
    ("short-origin", arm(j1='<origin xyz="0 0"/>'), "j1", "3 finite numbers", ()),
    ("nan-axis", arm(axis1="0 nan 1"), "j1", "3 finite numbers", ()),
    (
        "inf-axis-on-fixed-joint",
        arm(
            extra=(
                link("tool", ""),
                joint("tool_joint", "l2", "tool", "fixed", "inf 0 0", limit=""),
            )
        ),
        "tool_joint",
        "3 finite numbers",
        (),
    ),
    # 5. a joint that moves no mass (M0 singular)
    ("massless-leaf-link", arm(l2=""), "j2", "locked_joints=['j2']", ()),
    (
        "zero-mass-zero-inertia",
        arm(l2=inertial(mass="0", inertia=inertia(0, 0, 0))),
        "j2",
        "moves no mass",
        (),
    ),
    (
        "massless-prismatic",
        robot(
            link("base", ""),
            link("l1"),
            link("carriage", ""),
            joint("j1", "base", "l1"),
            joint("slide", "l1", "carriage", "prismatic", "1 0 0"),
        ),
        "slide",
        "locked_joints=['slide']",
        (),
    ),
    (
        "coincident-axes",
        robot(
            link("base", ""),
            link("hub", ""),
            link("l1"),
            joint("j1", "base", "hub"),
            joint("j2", "hub", "l1"),
        ),
        "j2",
        "together move no mass",
        (),
    ),
    (
        "massless-with-other-joint-locked",
        robot(
            link("base", ""),
            link("l1"),
            link("l2", ""),
            link("l3", ""),
            joint("j1", "base", "l1"),
            joint("j2", "l1", "l2", axis="0 1 0", origin='<origin xyz="0.4 0 0"/>'),
            joint("j3", "l2", "l3", axis="0 1 0", origin='<origin xyz="0.4 0 0"/>'),
        ),
        "j2",
        "locked_joints=['j3', 'j2']",
        ("j3",),
    ),
    # 6. the URDF parser's own reason
    (
        "duplicate-link",
        robot(link("base", ""), link("l1"), link("l1"), joint("j1", "base", "l1")),
        "l1",
        "is not unique",
        (),
    ),
    (
        "duplicate-joint",
        robot(
            link("base", ""),
            link("l1"),
            link("l2"),
            joint("j1", "base", "l1"),
            joint("j1", "l1", "l2"),
        ),
        "j1",
        "is not unique",
        (),
    ),
    (
        "missing-parent-link",
        robot(link("base", ""), link("l1"), joint("j1", "ghost", "l1")),
        "ghost",
        "not found",
        (),
    ),
    (
        "missing-child-link",
        robot(link("base", ""), joint("j1", "base", "nowhere")),
        "nowhere",
        "not found",
        (),
    ),
    (
        "revolute-without-limit",
        robot(link("base", ""), link("l1"), joint("j1", "base", "l1", limit="")),
        "j1",
        "does not specify limits",
        (),
    ),
    (
        "unknown-joint-type",
        robot(link("base", ""), link("l1"), joint("j1", "base", "l1", "ball")),
        "j1",
        "no known type",
        (),
    ),
    (
        "cycle",
        robot(
            link("base", ""),
            link("l1"),
            joint("j1", "base", "l1"),
            joint("back", "l1", "base"),
        ),
        "back",
        "cycle",
        (),
    ),
    (
        "two-parents",
        robot(
            link("base", ""),
            link("l1"),
            link("l2"),
            joint("j1", "base", "l1"),
            joint("j2", "base", "l2"),
            joint("j3", "l1", "l2"),
        ),
        "l2",
        "child of several joints",
        (),
    ),
    (
        "two-roots",
        robot(link("base", ""), link("l1"), link("island"), joint("j1", "base", "l1")),
        "island",
        "Two root links",
        (),
    ),
]


def _write(tmp_path, name, text):
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return path


def test_the_table_has_at_least_twenty_distinct_cases():
    ids = [case[0] for case in CASES]
    assert len(ids) >= 20 and len(set(ids)) == len(ids)


@pytest.mark.parametrize(
    ("text", "culprit", "expected", "locked"),
    [case[1:] for case in CASES],
    ids=[case[0] for case in CASES],
)
def test_impossible_urdf_is_refused_naming_file_culprit_and_expectation(
    tmp_path, request, text, culprit, expected, locked
):
    path = _write(tmp_path, request.node.callspec.id, text)
    with pytest.raises(A.RobotLoadError) as info:
        A.load_robot(path, locked_joints=list(locked))
    message = str(info.value)
    assert str(path.name) in message
    without_file = message.replace(str(path), "<FILE>")
    assert re.search(rf"(?<![\w-]){re.escape(culprit)}(?![\w-])", without_file), message
    assert expected in message, message


def test_refusal_is_a_value_error(tmp_path):
    path = _write(tmp_path, "neg", arm(l1=inertial(mass="-2")))
    with pytest.raises(ValueError, match=r"neg\.urdf: link 'l1' has mass -2\.0"):
        A.load_robot(path)


def test_parser_reason_is_in_the_error_and_not_printed(tmp_path, capfd):
    path = _write(
        tmp_path,
        "nolimit",
        robot(link("base", ""), link("l1"), joint("j1", "base", "l1", limit="")),
    )
    with pytest.raises(A.RobotLoadError, match=r"Joint \[j1\] is of type REVOLUTE") as info:
        A.load_robot(path)
    assert "at line" not in str(info.value)  # urdfdom's source locations are dropped
    assert capfd.readouterr().err == ""


def test_captured_stderr_reads_fd_2_and_restores_it(capfd):
    with captured_stderr() as err:
        os.write(2, b"Error:   from C++\n")
    assert err.text == "Error:   from C++\n"
    assert capfd.readouterr().err == ""
    os.write(2, b"after\n")
    assert capfd.readouterr().err == "after\n"


def test_singular_mass_matrix_suggests_locking_the_joint(tmp_path):
    path = _write(tmp_path, "leaf", arm(l2=""))
    with pytest.raises(A.RobotLoadError, match=r"joint 'j2' moves no mass") as info:
        A.load_robot(path)
    assert "load_robot(..., locked_joints=['j2'])" in str(info.value)
    locked = A.load_robot(path, locked_joints=["j2"])  # the suggestion works
    assert locked.joint_names == ["j1"]


# --- source mistakes (item 7) --------------------------------------------------------------
SOURCES = [
    ("empty", lambda p: "", "expected a robot name such as 'two_link'"),
    ("directory", lambda p: p, "is a directory; expected a robot name or the path of a URDF"),
    ("urdf-text", lambda p: robot(link("base")), "looks like URDF text"),
    ("urdf-text-with-spaces", lambda p: "  \n<robot name='x'/>", "looks like URDF text"),
    ("robot-tag-inside", lambda p: 'x <robot name="x"></robot>', "looks like URDF text"),
    ("long-name", lambda p: "x" * 5000, "is too long (a name of 5000 characters)"),
    ("long-file-name", lambda p: str(p / ("a" * 300 + ".urdf")), "at most 255 characters"),
    ("long-path", lambda p: "/" + "ab/" * 2000 + "r.urdf", "cannot be used"),
]


@pytest.mark.parametrize(
    ("make", "expected"), [s[1:] for s in SOURCES], ids=[s[0] for s in SOURCES]
)
def test_wrong_kind_of_source_says_what_was_expected(tmp_path, make, expected):
    with pytest.raises(A.RobotLoadError, match=re.escape(expected)) as info:
        A.load_robot(make(tmp_path))
    assert len(str(info.value)) < 400  # a 5000-character source is not echoed whole


def test_directory_error_lists_the_urdfs_inside(tmp_path):
    _write(tmp_path, "my_arm", arm())
    with pytest.raises(A.RobotLoadError, match=r"it holds \['my_arm.urdf'\]"):
        A.load_robot(tmp_path)


# --- what still loads ----------------------------------------------------------------------
def test_one_joint_arm_with_proper_inertia_loads(tmp_path):
    path = _write(tmp_path, "one", robot(link("base", ""), link("l1"), joint("j1", "base", "l1")))
    r = A.load_robot(path)
    assert r.n == 1
    assert r.mass_matrix(np.zeros(1))[0, 0] == pytest.approx(0.005 + 1.0 * 0.2**2)


def test_two_joint_arm_with_proper_inertias_loads(tmp_path):
    r = A.load_robot(_write(tmp_path, "two", arm()))
    assert r.joint_names == ["j1", "j2"]
    assert np.linalg.eigvalsh(r.mass_matrix(np.array([0.3, -0.4])))[0] > 0


def test_prismatic_joint_loads_and_moves_its_mass(tmp_path):
    text = robot(
        link("base", ""),
        link("carriage", inertial(mass="2.5")),
        joint("slide", "base", "carriage", "prismatic", "1 0 0"),
    )
    r = A.load_robot(_write(tmp_path, "prismatic", text))
    assert r.mass_matrix(np.zeros(1))[0, 0] == pytest.approx(2.5)


def test_fixed_joint_carrying_a_massless_link_loads(tmp_path):
    tool = (link("tool", ""), joint("tool_joint", "l2", "tool", "fixed", None, limit=""))
    r = A.load_robot(_write(tmp_path, "tool", arm(extra=tool)))
    assert r.n == 2 and r.frame_id("tool") > 0


def test_massless_link_between_moving_joints_loads_when_its_subtree_has_mass(tmp_path):
    text = arm(
        l2="",
        extra=(
            link("l3", inertial(mass="0.5")),
            joint("weld", "l2", "l3", "fixed", None, '<origin xyz="0.3 0 0"/>', limit=""),
        ),
    )
    assert A.load_robot(_write(tmp_path, "weld", text)).n == 2


def test_point_masses_and_thin_rods_load(tmp_path):
    text = arm(
        l1=inertial(inertia=inertia(0, 0, 0)),  # a point mass, like the built-in Table 1 arm
        l2=inertial(inertia=inertia(0, 0.01, 0.01)),  # a thin rod along x (a zero moment)
    )
    assert A.load_robot(_write(tmp_path, "points", text)).n == 2


def test_flat_plate_on_the_triangle_bound_with_rounded_values_loads(tmp_path):
    # izz = ixx + iyy exactly for a plate; 4 significant digits break it by 1e-4 relative
    text = arm(l1=inertial(inertia=inertia(0.01235, 0.02346, 0.03582)))
    assert A.load_robot(_write(tmp_path, "plate", text)).n == 2


def test_mass_matrix_singular_at_the_neutral_pose_only_loads(tmp_path):
    # j1 turns about z; at q2 = 0 the point mass sits on that axis, elsewhere it does not
    text = robot(
        link("base", ""),
        link("l1", ""),
        link("l2", inertial(inertia=inertia(0, 0, 0), origin='<origin xyz="0 0 0.5"/>')),
        joint("j1", "base", "l1"),
        joint("j2", "l1", "l2", axis="0 1 0"),
    )
    r = A.load_robot(_write(tmp_path, "on_axis", text))
    assert np.linalg.eigvalsh(r.mass_matrix(np.zeros(2)))[0] == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.eigvalsh(r.mass_matrix(np.array([0.0, 0.5])))[0] > 1e-3


def test_locked_joints_and_links_welded_to_the_world_are_not_checked(tmp_path):
    text = robot(
        link("base", inertial(mass="-1")),  # never moves: its mass is not in M0
        link("l1"),
        link("finger"),
        joint("j1", "base", "l1"),
        joint("finger_joint", "l1", "finger", "prismatic", "0 0 0"),  # locked below
    )
    r = A.load_robot(_write(tmp_path, "locked", text), locked_joints=["finger_joint"])
    assert r.joint_names == ["j1"]


@pytest.mark.parametrize(
    ("source", "n"),
    [("two_link", 2), ("ur5", 6), ("panda", 7), (2, 2), (7, 7), (30, 30)],
)
def test_every_shipped_robot_still_loads(source, n):
    r = A.load_chain(source) if isinstance(source, int) else A.load_robot(source)
    assert r.n == n
