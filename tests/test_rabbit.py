"""RABBIT from its two robot files: the parameter conventions (centres of mass measured from the
right joint, inertias about the centres of mass) checked by a rigid rotation about the stance
foot, whose kinetic energy is ``w^2 / 2 (sum m_k |p_k|^2 + I_k)`` with ``p_k`` computed here from
the files' stated geometry; and the reflected rotor inertia."""

import numpy as np
import pytest

from hybridgait.model import load_robot, load_robot_file


def e(t):
    return np.array([np.sin(t), np.cos(t)])


def centres(params, q, torso_com):
    """Centres of mass (stance shin, stance thigh, swing thigh, swing shin, torso) from the stance
    foot, for RABBIT in absolute angles, each leg segment's centre of mass ``c`` below its upper
    joint; ``torso_com`` above the hip."""
    (shin, thigh), (c_shin, c_thigh) = params["lengths"], params["coms"]
    knee = shin * e(q[0])
    hip = knee + thigh * e(q[1])
    swing_knee = hip - thigh * e(q[2])
    return [knee - c_shin * e(q[0]), hip - c_thigh * e(q[1]), hip - c_thigh * e(q[2]),
            swing_knee - c_shin * e(q[3]), hip + torso_com * e(q[4])]


@pytest.mark.parametrize("name, masses, lengths, coms, torso_com, inertias", [
    ("rabbit", (3.2, 6.8, 6.8, 3.2, 12.0), (0.4, 0.4), (0.24, 0.11), 0.24, (0.2, 0.47, 0.47, 0.2, 1.33)),
    ("rabbit-wgk2003", (3.2, 6.8, 6.8, 3.2, 20.0), (0.4, 0.4), (0.128, 0.163), 0.625 - 0.2,
     (0.93, 1.08, 1.08, 0.93, 2.22)),
])
def test_rigid_rotation_about_the_stance_foot(name, masses, lengths, coms, torso_com, inertias):
    robot = load_robot(name)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 5)
        w = rng.uniform(-2.0, 2.0)
        p = centres({"lengths": lengths, "coms": coms}, q, torso_com)
        expected = 0.5 * w * w * (sum(m * k @ k for m, k in zip(masses, p)) + sum(inertias))
        assert robot.kinetic_energy(q, np.full(5, w)) == pytest.approx(expected, rel=1e-12)
    assert robot.total_mass == pytest.approx(sum(masses))


def test_the_reflected_rotor_inertia_adds_to_each_joint():
    """With gear ratio N and rotor inertia I_r each motor adds ``I_r N^2 / 2`` times its joint's
    relative rate squared to the kinetic energy; a rigid rotation moves no joint."""
    plain, geared = load_robot("rabbit"), load_robot("rabbit", reflected_inertia=True)
    N, Ir = plain.parameters["gear_ratio"], plain.parameters["rotor_inertia"]
    q = np.array([0.1, 0.3, -0.2, -0.4, 0.05])
    assert geared.kinetic_energy(q, np.full(5, 1.3)) == pytest.approx(plain.kinetic_energy(q, np.full(5, 1.3)))
    dq = np.array([0.0, 0.0, 0.0, 1.0, 0.0])         # the swing shin alone: the swing knee turns
    assert geared.kinetic_energy(q, dq) - plain.kinetic_energy(q, dq) == pytest.approx(0.5 * Ir * N * N)
    dq = np.array([0.0, 0.0, 0.0, 0.0, 1.0])         # the torso alone: both hips turn
    assert geared.kinetic_energy(q, dq) - plain.kinetic_energy(q, dq) == pytest.approx(2 * 0.5 * Ir * N * N)


def test_the_files_name_their_sources_and_coordinates():
    for name in ("rabbit", "rabbit-wgk2003"):
        robot = load_robot(name)
        assert robot.n == 5 and robot.m == 4
        assert "torso" in robot.coordinates[4]
        assert load_robot_file(name)["reference"]
