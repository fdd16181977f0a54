"""The rigid impact: checked against momentum balances computed here from the point masses (the
three-link walker) and, for every robot, against the symbolic floating-base model of
``tests/symbolic.py`` and the invariants every rigid impact obeys.

Labels before the impact: stance leg 1 (foot at the origin), swing leg 2 (its foot ``p2`` hits
the ground), torso 3. After it the legs are relabelled, so the post-impact state ``(q+, dq+)``
has the new stance foot (the old ``p2``) at its origin. Link angles grow clockwise in the
surface frame ``(x, y)``, so a link spinning at ``q'`` carries angular momentum ``-J q'``.
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import any_robot, floats, robots, states, vectors

import symbolic as sym

from hybridgait.model import ImpactChecks, ImpactResult, ThreeLinkBiped, impact_map

R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def e(t):
    return np.array([np.sin(t), np.cos(t)])


def de(t):
    return np.array([np.cos(t), -np.sin(t)])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def bodies(robot, q, dq, pivot_leg):
    """Point masses ``(mass, position, velocity, link)`` with the foot of ``pivot_leg`` (0 or 1,
    old labels) at rest; positions from the stance foot (old labels) at the origin."""
    P = robot.parameters
    r, l = P["r"], P["l"]
    hip = r * e(q[0])
    v_hip = r * de(q[pivot_leg]) * dq[pivot_leg]
    return [
        (P["m"], hip - r / 2 * e(q[0]), v_hip - r / 2 * de(q[0]) * dq[0], 0),
        (P["M_H"], hip, v_hip, None),
        (P["m"], hip - r / 2 * e(q[1]), v_hip - r / 2 * de(q[1]) * dq[1], 1),
        (P["M_T"], hip + l * e(q[2]), v_hip + l * de(q[2]) * dq[2], 2),
    ]


def angular_momentum(robot, q, dq, pivot_leg, about, links=(0, 1, 2), with_hip_mass=True):
    J = (robot.parameters["leg_inertia"], robot.parameters["leg_inertia"], robot.parameters["torso_inertia"])
    L = sum(mass * cross(p - about, v) for mass, p, v, k in bodies(robot, q, dq, pivot_leg)
            if (k in links) or (k is None and with_hip_mass))
    return L - sum(J[k] * dq[k] for k in links)


def independent_impact(robot, q, dq):
    """Post-impact rates (old labels) from three balances: the whole robot about the impact point,
    and the old stance leg and the torso each about the hip (only the hip joint acts on them)."""
    r = robot.parameters["r"]
    p2 = r * e(q[0]) - r * e(q[1])
    hip = r * e(q[0])

    def laws(rates, pivot):
        return np.array([angular_momentum(robot, q, rates, pivot, p2),
                         angular_momentum(robot, q, rates, pivot, hip, links=(0,), with_hip_mass=False),
                         angular_momentum(robot, q, rates, pivot, hip, links=(2,), with_hip_mass=False)])
    A = np.column_stack([laws(col, 1) for col in np.eye(3)])  # linear in the post-impact rates
    return np.linalg.solve(A, laws(dq, 0))


pre_angles = vectors(3, -1.2, 1.2)
pre_rates = vectors(3, -4, 4)


def well_posed(robot, q):
    """The impact needs legs apart (at q1 = q2 the two feet coincide and the map is singular)."""
    return abs(np.sin(q[0] - q[1])) > 0.05


@given(robots(), pre_angles, pre_rates)
def test_impact_matches_the_momentum_balances(robot, q, dq):
    assume(well_posed(robot, q))
    imp = impact_map(robot, q, dq)
    assert np.allclose(R @ imp.dq, independent_impact(robot, q, dq), rtol=1e-9, atol=1e-9)


@given(robots(), pre_angles, pre_rates)
def test_angular_momentum_about_the_impact_point_is_conserved(robot, q, dq):
    assume(well_posed(robot, q))
    imp = impact_map(robot, q, dq)
    p2 = robot.swing_foot_position(q)
    before = angular_momentum(robot, q, dq, 0, p2)
    # after: the relabelled state, the new stance foot at the origin of its own frame
    r = robot.parameters["r"]
    after = angular_momentum(robot, R @ imp.q, R @ imp.dq, 1, r * e(imp.q[1]) - r * e(imp.q[0]))
    after_new_frame = angular_momentum(robot, imp.q, imp.dq, 0, np.zeros(2))
    scale = 1.0 + abs(before)
    assert abs(after - before) <= 1e-10 * scale
    assert abs(after_new_frame - before) <= 1e-10 * scale


@given(robots(), pre_angles, pre_rates)
def test_new_stance_foot_at_rest_and_relabelling(robot, q, dq):
    assume(well_posed(robot, q))
    imp = impact_map(robot, q, dq)
    assert np.array_equal(imp.q, q[[1, 0, 2]])
    # the old stance foot's velocity from the floating-base solution equals the new swing foot's
    # velocity of the pinned post-impact model: this holds only if the new stance foot is at rest
    v_pinned = robot.swing_foot_velocity(imp.q, imp.dq)
    assert np.allclose(v_pinned, imp.old_stance_foot_velocity, rtol=1e-9, atol=1e-9)
    # and the same for the hip, from the bodies above with the new stance foot pinned
    v_hip = [v for mass, p, v, k in bodies(robot, q, R @ imp.dq, 1) if k is None][0]
    assert np.allclose(v_hip, robot.hip_velocity(imp.q, imp.dq), rtol=1e-12, atol=1e-12)


@given(robots(), pre_angles, pre_rates)
def test_impact_never_adds_kinetic_energy(robot, q, dq):
    assume(well_posed(robot, q))
    imp = impact_map(robot, q, dq)
    before = robot.kinetic_energy(q, dq)
    after = robot.kinetic_energy(imp.q, imp.dq)
    assert after <= before * (1 + 1e-12) + 1e-12


@given(robots(), pre_angles, pre_rates)
def test_impulse_equals_the_change_of_linear_momentum(robot, q, dq):
    assume(well_posed(robot, q))
    imp = impact_map(robot, q, dq)
    p_before = sum(mass * v for mass, p, v, k in bodies(robot, q, dq, 0))
    p_after = sum(mass * v for mass, p, v, k in bodies(robot, q, R @ imp.dq, 1))
    assert np.allclose(imp.impulse, p_after - p_before, rtol=1e-9, atol=1e-9)


@given(robots(), vectors(2, -1.0, 1.0).filter(lambda x: abs(np.sin(x[0] - x[1])) > 0.1),
       floats(-1.5, 1.5), floats(0.1, 3))
def test_a_foot_leaving_the_ground_needs_a_pulling_impulse(robot, legs, torso, up):
    """A swing foot moving straight up at the impact: the normal impulse is negative."""
    q = np.array([legs[0], legs[1], torso])
    r = robot.parameters["r"]
    Jf = np.vstack((r * de(q[0]), -r * de(q[1]))).T  # d p2 / d(q1, q2)
    dq = np.append(np.linalg.solve(Jf, [0.0, up]), 0.0)
    imp = impact_map(robot, q, dq)
    assert imp.impulse[1] < 0
    assert imp.violation(ImpactChecks()) == "negative_normal_impulse"


def result(F_t, F_n, v_old_stance_y):
    z = np.zeros(3)
    return ImpactResult(q=z, dq=z, impulse=np.array([F_t, F_n]),
                        old_stance_foot_velocity=np.array([0.0, v_old_stance_y]))


@pytest.mark.parametrize("F_t, F_n, v_y, checks, friction, name", [
    (0.0, 1.0, 1.0, ImpactChecks(), None, None),
    (0.0, -1.0, 1.0, ImpactChecks(), None, "negative_normal_impulse"),
    (0.0, 0.0, 1.0, ImpactChecks(), None, "negative_normal_impulse"),
    (0.0, -1.0, -1.0, ImpactChecks(positive_normal_impulse=False), None, "stance_foot_stays"),
    (0.0, -1.0, -1.0, ImpactChecks(positive_normal_impulse=False, stance_foot_lifts=False), None, None),
    (0.6, 1.0, 1.0, ImpactChecks(), 0.5, "foot_slips"),
    (-0.6, 1.0, 1.0, ImpactChecks(), 0.5, "foot_slips"),
    (0.4, 1.0, 1.0, ImpactChecks(), 0.5, None),
    (0.6, 1.0, 0.0, ImpactChecks(), None, "stance_foot_stays"),
    (0.6, -1.0, 0.0, ImpactChecks(), 0.5, "negative_normal_impulse"),
])
def test_violation_names(F_t, F_n, v_y, checks, friction, name):
    assert result(F_t, F_n, v_y).violation(checks, friction) == name


def test_the_papers_gait_impact_is_valid():
    """A symmetric pre-impact state of the paper's robot: both feet on the ground, walking on."""
    robot = ThreeLinkBiped(slope=np.deg2rad(25))
    q = np.deg2rad([15.0, -15.0, 110.0])
    imp = impact_map(robot, q, np.array([1.3, -1.4, 0.0]))
    assert abs(robot.swing_foot_position(q)[1]) < 1e-12
    assert imp.violation(ImpactChecks(), friction=1.0) is None


def _apart(robot, q):
    """The feet must be apart along the surface (coinciding feet make the impact singular)."""
    return abs(robot.swing_foot_position(q)[0]) > 0.05


@given(any_robot(), st.data())
def test_every_robot_impact_equals_the_symbolic_floating_base_model(robot, data):
    q, dq = data.draw(states(robot.n, angle=1.0))
    assume(_apart(robot, q))
    imp = impact_map(robot, q, dq)
    dq_plus, _, impulse = sym.impact(robot, q, dq)
    scale = 1.0 + np.max(np.abs(dq_plus))
    assert np.allclose(robot.relabel @ imp.dq, dq_plus, rtol=0, atol=1e-9 * scale)
    assert np.allclose(imp.impulse, impulse, rtol=0, atol=1e-9 * (1.0 + np.max(np.abs(impulse))))
    assert np.array_equal(imp.q, robot.relabel @ q + robot.relabel_offset)


def angular_momentum_about(robot, q, dq, point):
    """Angular momentum of every centre of mass and link inertia about ``point`` (surface frame,
    the stance foot of ``q`` at the origin), from the model's mass positions."""
    h = 1e-7
    P = robot.mass_positions(q)
    V = (robot.mass_positions(q + h * dq) - robot.mass_positions(q - h * dq)) / (2 * h)
    H = sum(mk * cross(p - point, v) for mk, p, v in zip(robot.masses, P, V))
    return H - dq @ robot.J @ np.ones(robot.n)


@given(any_robot(), st.data())
def test_every_robot_impact_keeps_angular_momentum_about_the_impact_point(robot, data):
    """The ground impulse acts at the new stance foot only, so the angular momentum about it is
    the same just before and just after the impact (the rotor inertias included, whose
    contribution, depending on relative rates only, is the ``J`` term)."""
    q, dq = data.draw(states(robot.n, angle=1.0))
    assume(_apart(robot, q))
    imp = impact_map(robot, q, dq)
    before = angular_momentum_about(robot, q, dq, robot.swing_foot_position(q))
    after = angular_momentum_about(robot, imp.q, imp.dq, np.zeros(2))   # relabelled: new stance foot at 0
    assert abs(after - before) <= 1e-6 * (1.0 + abs(before))


@given(any_robot(), st.data())
def test_every_robot_impact_stops_the_new_stance_foot_and_adds_no_energy(robot, data):
    q, dq = data.draw(states(robot.n, angle=1.0))
    assume(_apart(robot, q))
    imp = impact_map(robot, q, dq)
    _, v_hip, _ = sym.impact(robot, q, dq)
    # after the impact, the hip moves as a point of the new stance leg pivoting at its foot
    assert np.allclose(robot.hip_velocity(imp.q, imp.dq), v_hip, atol=1e-9 * (1 + np.max(np.abs(v_hip))))
    before, after = robot.kinetic_energy(q, dq), robot.kinetic_energy(imp.q, imp.dq)
    assert after <= before * (1 + 1e-12) + 1e-12
