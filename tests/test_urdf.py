"""URDF import (``hybridgait robots import``): a URDF of RABBIT written here from FROST's published
numbers (not FROST's file, and laid out differently: legs hanging down, hips apart across the
plane, feet as massless frames, ROS's newer transmissions) imports to the built-in ``rabbit``'s
mass matrix, gravity vector and impact map; what is not a planar biped is refused in one line."""

import numpy as np
import pytest

from strategies import TEST_ROBOTS

from hybridgait.cli import main
from hybridgait.model import load_robot

pytest.importorskip("urdf_parser_py", reason="urdf_parser_py is not installed (pip install -e '.[test]')")

# FROST's RABBIT (five_link_walker.urdf's numbers): kg, m from the joint nearer the hip, kg m^2
TORSO = dict(mass=12.0, com=0.24, inertia=1.33, length=0.63)
THIGH = dict(mass=6.8, com=0.11, inertia=0.47, length=0.4)
SHIN = dict(mass=3.2, com=0.24, inertia=0.2, length=0.4)
GEAR, ROTOR = 50.0, 3.32e-4


def _link(name, mass, com, inertia, down=True, across=0.0):
    z = -com if down else com
    return f"""
  <link name="{name}">
    <inertial>
      <origin xyz="{across} 0.01 {z}" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="0.2"/>
    </inertial>
  </link>"""


def _joint(name, parent, child, xyz, kind="continuous", axis="0 1 0"):
    return f"""
  <joint name="{name}" type="{kind}">
    <origin xyz="{xyz}" rpy="0 0 0"/>
    <axis xyz="{axis}"/>
    <parent link="{parent}"/>
    <child link="{child}"/>
  </joint>"""


def _transmission(joint):
    return f"""
  <transmission name="{joint}_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="{joint}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="{joint}_motor"><mechanicalReduction>{GEAR}</mechanicalReduction></actuator>
    <motorInertia>{ROTOR}</motorInertia>
  </transmission>"""


def rabbit_urdf(change=lambda text: text, across=None):
    """RABBIT as a URDF: the torso the root, its centre of mass 0.24 m above the hip; each leg's
    thigh and shin hang down (-z) from hips 0.1 m apart along the joints' axis (y); every centre
    of mass 0.01 m off the plane (along y); a massless foot frame at each shin's end. The
    inertias about x and z are not RABBIT's: none of this may change the planar robot. ``across``:
    each link's centre of mass that far forward (+x, REP 103's), ``{"torso": m, ...}``."""
    across = across or {}
    parts = ['<?xml version="1.0"?>\n<robot name="rabbit-urdf">',
             _link("torso", TORSO["mass"], TORSO["com"], TORSO["inertia"], down=False, across=across.get("torso", 0))
             .replace("</link>", f"""<visual><origin xyz="0 0 {TORSO['length'] / 2}"/>
      <geometry><cylinder length="{TORSO['length']}" radius="0.02"/></geometry></visual>
  </link>""")]
    for side, y in (("right", -0.05), ("left", 0.05)):
        parts += [_link(f"{side}_thigh", **{k: v for k, v in THIGH.items() if k != "length"},
                        across=across.get("thigh", 0)),
                  _link(f"{side}_shin", **{k: v for k, v in SHIN.items() if k != "length"},
                        across=across.get("shin", 0)),
                  f'\n  <link name="{side}_foot"/>',
                  _joint(f"{side}_hip", "torso", f"{side}_thigh", f"0 {y} 0"),
                  _joint(f"{side}_knee", f"{side}_thigh", f"{side}_shin", f"0 0 {-THIGH['length']}"),
                  _joint(f"{side}_ankle", f"{side}_shin", f"{side}_foot", f"0 0 {-SHIN['length']}", kind="fixed"),
                  _transmission(f"{side}_hip"), _transmission(f"{side}_knee")]
    return change("\n".join(parts + ["</robot>\n"]))


@pytest.fixture()
def imported(tmp_path):
    path = tmp_path / "rabbit.urdf"
    path.write_text(rabbit_urdf())
    out = tmp_path / "rabbit.toml"
    assert main(["robots", "import", str(path), "--legs", "right_thigh,left_thigh", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("reflected", [False, True])
def test_an_imported_rabbit_is_rabbit(imported, reflected):
    """At 20 random states the imported robot's mass matrix, gravity vector and impact map (post-
    impact state and impulse) are the built-in rabbit's to 1e-12 relative (both are the same
    tree's arithmetic on equal numbers: rounding, 1e-15, is the error budget)."""
    ours, theirs = load_robot(imported, reflected_inertia=reflected), load_robot("rabbit", reflected_inertia=reflected)
    assert ours.coordinates == theirs.coordinates and ours.n == 5 and ours.m == 4
    assert np.array_equal(ours.input_matrix(), theirs.input_matrix())
    assert_same_dynamics(ours, theirs, np.random.default_rng(0))


def assert_same_dynamics(ours, theirs, rng, states=20):
    """The mass matrix, gravity vector and impact map (post-impact state, impulse) at random
    states, to 1e-12 relative."""
    for _ in range(states):
        q, dq = rng.uniform(-0.6, 0.6, ours.n), rng.uniform(-2, 2, ours.n)
        pairs = [(ours.mass_matrix(q), theirs.mass_matrix(q)), (ours.gravity(q), theirs.gravity(q)),
                 *zip(ours.impact(q, dq), theirs.impact(q, dq))]
        for a, b in pairs:
            assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(b)))


def test_centres_of_mass_off_their_links_import_across_them(tmp_path):
    """RABBIT's URDF with its centres of mass moved forward or back of their links (+x, the
    walking direction) imports with ``com_across``: the dynamics of the tests' robot file
    ``offset-walker`` (RABBIT's links, the same offsets, its hip mass set to none)."""
    path, out = tmp_path / "offset.urdf", tmp_path / "offset.toml"
    path.write_text(rabbit_urdf(across={"torso": 0.05, "thigh": -0.03, "shin": 0.02}))
    assert main(["robots", "import", str(path), "--legs", "right_thigh,left_thigh", "--out", str(out)]) == 0
    for reflected in (False, True):
        ours = load_robot(out, reflected_inertia=reflected)
        theirs = load_robot(TEST_ROBOTS[0], reflected_inertia=reflected, M_H=0.0)
        assert np.any(ours.coefficients_across)
        assert_same_dynamics(ours, theirs, np.random.default_rng(2))


@pytest.mark.parametrize("change, legs, message", [
    (lambda t: t.replace('<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>', 1), None, "the robot is not planar"),
    (lambda t: t.replace('name="left_knee" type="continuous"', 'name="left_knee" type="prismatic"'), None,
     "is prismatic"),
    (lambda t: t.replace('<mass value="6.8"/>', '<mass value="6.9"/>', 1), None, "differ"),
    (lambda t: t.replace('<link name="right_foot"/>', '').replace(
        _joint("right_ankle", "right_shin", "right_foot", f"0 0 {-SHIN['length']}", kind="fixed"), ""),
     None, "no foot"),
    (lambda t: t, "right_thigh,right_thigh", "legs: expected the first links of the two legs"),
    (lambda t: t, "right_thigh,left_shin", "does not hang from the root link"),
    (lambda t: t, "right_thigh,nowhere", "no link named 'nowhere'"),
    (lambda t: "<robot", None, "not a URDF file"),
    (lambda t: t.replace("<mechanicalReduction>50.0", "<mechanicalReduction>fifty", 1), None, "not a URDF file"),
])
def test_what_is_not_a_planar_biped_is_refused_in_one_line(tmp_path, capsys, change, legs, message):
    path = tmp_path / "bad.urdf"
    path.write_text(rabbit_urdf(change))
    code = main(["robots", "import", str(path), "--legs", legs or "right_thigh,left_thigh"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_arguments_are_refused(tmp_path, capsys):
    path = tmp_path / "rabbit.urdf"
    path.write_text(rabbit_urdf())
    for args, message in [(["--foot", "0,0"], "--foot: expected X,Y,Z"),
                          (["--forward", "0,1,0"], "lies along the joints' axis"),
                          (["--forward", "1,nan,0"], "--forward: expected X,Y,Z"),
                          (["--out", str(tmp_path)], "is a folder"),
                          (["--out", str(tmp_path / "nowhere" / "r.toml")], "does not exist"),
                          ([], None)]:
        target = str(tmp_path / "missing.urdf") if message is None else str(path)
        assert main(["robots", "import", target, "--legs", "right_thigh,left_thigh", *args]) == 2
        err = capsys.readouterr().err
        assert (message or "no such file") in err and len(err.strip().splitlines()) == 1


COMPASS = """<?xml version="1.0"?>
<robot name="compass">
  <link name="hip"><inertial><mass value="10"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="leg_a"><inertial><origin xyz="0 0 -0.5"/><mass value="5"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="leg_b"><inertial><origin xyz="0 0 -0.5"/><mass value="5"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="hip_a" type="continuous"><parent link="hip"/><child link="leg_a"/><axis xyz="0 1 0"/></joint>
  <joint name="hip_b" type="continuous"><parent link="hip"/><child link="leg_b"/><axis xyz="0 1 0"/></joint>
</robot>
"""


def test_a_passive_compass_gait_with_a_hip_mass_is_the_compass_gait(tmp_path):
    """A root whose centre of mass is the hip is the hip's point mass; no transmission, no
    actuator; the feet given by --foot (in each leg's frame): Drake's compass gait, exactly."""
    path, out = tmp_path / "compass.urdf", tmp_path / "compass.toml"
    path.write_text(COMPASS)
    assert main(["robots", "import", str(path), "--legs", "leg_a,leg_b", "--foot", "0,0,-1", "--out", str(out)]) == 0
    ours, theirs = load_robot(out), load_robot("compass-gait")
    assert ours.m == 0 and ours.n == 2
    assert_same_dynamics(ours, theirs, np.random.default_rng(1))
