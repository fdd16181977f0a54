"""Robot files: every built-in one loads; a file that no robot can be is refused with a message
naming the problem; parameters are arithmetic on names, nothing else."""

import numpy as np
import pytest

from hybridgait.model import InvalidParameter, builtin_robots, load_robot
from hybridgait.model.expressions import ExpressionError, evaluate

LEG = '[[leg]]\nname = "leg"\nlength = 1.0\nmass = 5.0\ncom = 0.5\n'


def write(tmp_path, text):
    path = tmp_path / "robot.toml"
    path.write_text(text)
    return path


def test_the_built_in_robots():
    assert set(builtin_robots()) >= {"compass-gait", "three-link", "book-three-link", "rabbit", "rabbit-wgk2003"}
    for name in builtin_robots():
        robot = load_robot(name)
        assert robot.B.shape == (robot.n, robot.m) and robot.relabel.shape == (robot.n, robot.n)
        assert np.array_equal(robot.relabel @ robot.relabel, np.eye(robot.n))


def test_a_compass_gait_in_five_lines(tmp_path):
    robot = load_robot(write(tmp_path, 'name = "mine"\n[hip]\nmass = 10.0\n' + LEG))
    assert robot.coordinates == ("stance leg", "swing leg") and robot.m == 0
    assert robot.total_mass == pytest.approx(20.0)
    assert np.allclose(robot.swing_foot_position([0.2, -0.2]), [2 * np.sin(0.2), 0.0])


@pytest.mark.parametrize("text, words", [
    ('name = "x"\n', ["[[leg]]"]),
    ('name = "x"\ncolour = "red"\n' + LEG, ["unknown key", "colour"]),
    ('name = "x"\n' + LEG.replace("mass = 5.0", "mass = -5.0"), ["mass", "negative"]),
    ('name = "x"\n' + LEG.replace("length = 1.0", "length = 0.0"), ["length", "positive"]),
    ('name = "x"\n' + LEG.replace("com = 0.5", "com = 1.5"), ["com", "beyond"]),
    ('name = "x"\n' + LEG.replace("com = 0.5", 'com = "r / 2"'), ["unknown parameter", "r"]),
    ('name = "x"\n' + LEG.replace("com = 0.5", 'com = "__import__(1)"'), ["only numbers"]),
    ('name = "x"\n' + LEG + '[[actuator]]\nname = "hip"\nbetween = ["leg", "torso"]\n', ["between", "link names"]),
    ('name = "x"\n' + LEG.replace("mass = 5.0", "mass = 0.0"), ["singular"]),
    ('name = "x"\n' + LEG + '[outputs]\nphase = [1, 0, 0]\n', ["phase", "2 numbers"]),
    ('name = "x"\n[parameters]\nm = "heavy"\n' + LEG, ["m", "finite number"]),
    ('name = "x"\n' + LEG + '[[body]]\nname = "torso"\nlength = 0.5\nmass = 10.0\ncom = 0.5\n'
     '[[actuator]]\nname = "hip"\nbetween = ["leg", "torso"]\nrange_deg = [30, -120]\n', ["range_deg", "low end"]),
    ('name = "x"\n' + LEG + '[[body]]\nname = "torso"\nlength = 0.5\nmass = 10.0\ncom = 0.5\n'
     '[[actuator]]\nname = "hip"\nbetween = ["leg", "torso"]\nrange_deg = [-2000, 30]\n', ["range_deg", "one turn"]),
    ('name = "x"\n' + LEG + '[[body]]\nname = "torso"\nlength = 0.5\nmass = 10.0\ncom = 0.5\n'
     '[[actuator]]\nname = "hip"\nbetween = ["leg", "torso"]\nrange_deg = 30\n', ["range_deg", "[low, high]"]),
])
def test_a_bad_robot_file_is_refused_with_a_message_naming_the_problem(tmp_path, text, words):
    with pytest.raises(InvalidParameter) as err:
        load_robot(write(tmp_path, text))
    for word in words:
        assert word in str(err.value)


def test_parameters_override_and_scale():
    robot = load_robot("three-link", M_T=6.0)
    assert robot.parameters["M_T"] == 6.0
    assert robot.scaled(M_T=0.5).parameters["M_T"] == 3.0
    with pytest.raises(InvalidParameter, match="no parameter"):
        load_robot("three-link", mass=2.0)
    with pytest.raises(InvalidParameter, match="slope"):
        load_robot("three-link", slope=2.0)


@pytest.mark.parametrize("text, value", [("r / 2", 0.75), ("2 * (a + r) ** 2", 2 * 3.5 ** 2), ("-a", -2.0), (3, 3.0)])
def test_expressions(text, value):
    assert evaluate(text, {"r": 1.5, "a": 2.0}, "x") == pytest.approx(value)


@pytest.mark.parametrize("text", ["r.real", "r if a else 1", "open('f')", "1 / 0", "r[0]", "True"])
def test_expressions_are_only_arithmetic(text):
    with pytest.raises(ExpressionError):
        evaluate(text, {"r": 1.5, "a": 2.0}, "x")


@pytest.mark.parametrize("text, words", [("(a - r) ** 0.5", "not a real number"), ("(-1) ** 0.5", "not a real number"),
                                         ("+".join(["1"] * 20000), "nested too deeply")])
def test_complex_and_very_deep_expressions_are_one_line_not_a_traceback(text, words):
    with pytest.raises(ExpressionError, match=words):
        evaluate(text, {"r": 1.5, "a": 1.0}, "x")


def test_a_robot_file_with_a_complex_expression_is_refused_with_exit_2(tmp_path):
    import subprocess
    import sys
    from importlib import resources

    text = (resources.files("hybridgait.model") / "robots" / "compass-gait.toml").read_text()
    robot = tmp_path / "robot.toml"
    robot.write_text(text.replace('com = "b"', 'com = "(b - l) ** 0.5"'))
    p = subprocess.run([sys.executable, "-m", "hybridgait", "simulate", "compass-gait", "--set",
                        f"robot.name={str(robot)!r}", "--steps", "1"], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert "not a real number" in p.stderr


def test_a_joint_s_range_of_motion_is_its_angle_b_t_q_in_radians():
    """The seven-link walker's ranges (the AAOS normal ranges, its file): each actuated joint's
    angle ``B^T q``; standing upright on a flat foot the hips and knees sit at 0 and the ankles at
    the foot's neutral angle, 62.835 deg, inside every range."""
    robot = load_robot("seven-link")
    low, high = np.degrees(robot.joint_ranges).T
    np.testing.assert_allclose(low, [-30, -30, -135, -135, 12.835, 12.835])
    np.testing.assert_allclose(high, [120, 120, 0, 0, 82.835, 82.835])
    flat = np.arctan2(-0.076, 0.039)
    upright = np.array([flat, 0.0, 0.0, 0.0, 0.0, flat, 0.0])
    np.testing.assert_allclose(np.degrees(upright @ robot.B), [0, 0, 0, 0, 62.835, 62.835], atol=1e-3)
    assert np.isinf(load_robot("rabbit").joint_ranges).all()
