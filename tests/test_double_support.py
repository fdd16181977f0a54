"""Double support: a domain that holds the swing foot on the ground too. Its dynamics and its
impact against the symbolic model's (sympy's Lagrangian with the constraint, and the
floating-base impact with both feet at rest: a second derivation, in other coordinates), and the
release of the stance foot (its normal force reaching zero) with no jump.

Error budget: the kernels and the symbolic model agree to rounding (1e-12 relative measured);
compared to 1e-9 of the largest entry. The walk at the default rtol 1e-9 holds the constraint to
1e-9; compared to 1e-7.
"""

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import any_robot, states

import symbolic as sym
from hybridgait import load_scenario
from hybridgait.sim import walk
from hybridgait.sim.vector_field import vector_field

DS = [{"name": "double_support", "exit": "stance_lifts", "holds": ["swing foot"]},
      {"name": "single_support", "exit": "step_end"}]


def _apart(robot, q):
    """Two legs, feet apart along the surface (a wheel's one coordinate cannot hold two spokes;
    coinciding feet make the held system singular)."""
    return robot.n >= 2 and abs(robot.swing_foot_position(q)[0]) > 0.05


@given(any_robot(), st.data())
def test_the_held_impact_equals_the_floating_base_model_with_both_feet_at_rest(robot, data):
    q, dq = data.draw(states(robot.n, angle=1.0))
    assume(_apart(robot, q))
    dq_plus, impulse, old = robot.held_impact(q, dq)
    ref_dq, ref_impulse, ref_old = sym.held_impact(robot, q, dq)
    scale = 1.0 + np.max(np.abs(ref_dq))
    assert np.allclose(dq_plus, ref_dq, rtol=0, atol=1e-9 * scale)
    big = 1.0 + np.max(np.abs(np.concatenate((ref_impulse, ref_old))))
    assert np.allclose(impulse, ref_impulse, rtol=0, atol=1e-9 * big)
    assert np.allclose(old, ref_old, rtol=0, atol=1e-9 * big)
    assert np.allclose(robot.swing_foot_velocity(q, dq_plus), 0.0, atol=1e-9 * scale)


@given(any_robot(), st.data())
def test_the_held_dynamics_equal_the_symbolic_lagrangian_with_the_constraint(robot, data):
    q, dq = data.draw(states(robot.n, angle=1.0))
    assume(_apart(robot, q))
    J = sym.evaluate_at(robot, "foot_jacobian", q).reshape(2, robot.n)
    dq = dq - np.linalg.pinv(J) @ (J @ dq)              # the held foot at rest
    u = data.draw(st.lists(st.floats(-20, 20), min_size=robot.m, max_size=robot.m)) if robot.m else []
    ddq, lam = robot.held_acceleration(q, dq, np.array(u, float))
    ref_ddq, ref_lam = sym.held_dynamics(robot, q, dq, np.array(u, float))
    assert np.allclose(ddq, ref_ddq, rtol=0, atol=1e-9 * (1.0 + np.max(np.abs(ref_ddq))))
    assert np.allclose(lam, ref_lam, rtol=0, atol=1e-9 * (1.0 + np.max(np.abs(ref_lam))))


def _standing(torso_deg=30.0):
    """The paper's robot, passive, on level ground, feet 0.52 m apart, torso leaning forward."""
    scenario = load_scenario("paper-fig4").with_overrides(
        {"domain": DS, "controller.kind": "passive", "terrain.slope_deg": 0.0, "simulation.sample_dt": 0.002})
    return scenario.build().problem, np.radians([15.0, -15.0, torso_deg]), np.zeros(3)


def test_the_walk_in_double_support_is_the_held_dynamics():
    problem, q, dq = _standing()
    f = vector_field(problem, np.concatenate((q, dq + [0, 0, 0.7])), domain=0)[0][0]
    ddq, _ = problem.plant.held_acceleration(q, dq + [0, 0, 0.7], np.zeros(2))
    np.testing.assert_allclose(f[3:], ddq, rtol=0, atol=1e-12)


def test_the_stance_foot_is_released_where_its_normal_force_vanishes_with_no_jump():
    """Both feet down, the legs a rigid triangle: the torso falls forward, unloading the rear
    (stance) foot until its normal force reaches zero; the walker then pivots on the front foot
    (relabelled), its hip where it was, moving as it was."""
    problem, q, dq = _standing()
    result = walk(problem, q, dq, 1, domain="double_support")
    tr = result.trajectory
    (jump,) = np.nonzero(np.diff(tr.stance_x))[0]        # the relabelling: one
    before, after = slice(0, jump + 1), jump + 1
    np.testing.assert_allclose(tr.q[before, :2] - np.radians([15.0, -15.0]), 0.0, atol=1e-7)  # the triangle holds
    # the rear foot's normal force falls to zero between the last sample before the release and
    # the first after it: its line through the last two samples crosses zero in that interval
    t, F = tr.t[jump - 1:jump + 1], tr.force[jump - 1:jump + 1, 1]
    crossing = t[1] - F[1] * (t[1] - t[0]) / (F[1] - F[0])
    assert F[0] > F[1] > 0 and t[1] <= crossing <= tr.t[jump + 1]
    plant = problem.plant
    hip_before = plant.hip_position(tr.q[jump]) + [tr.stance_x[jump], 0.0]
    hip_after = plant.hip_position(tr.q[after]) + [tr.stance_x[after], 0.0]
    dt = tr.t[after] - tr.t[jump]
    v = plant.hip_velocity(tr.q[jump], tr.dq[jump])
    np.testing.assert_allclose(hip_after, hip_before + v * dt, atol=1e-3)
    np.testing.assert_allclose(tr.stance_x[after], plant.swing_foot_position(tr.q[jump])[0], atol=1e-9)
    assert result.outcome != "completed"      # passive, it falls or strikes the ground as it may


def test_an_impact_that_pulls_the_trailing_foot_is_refused():
    """The compass gait's touchdown, with its trailing foot held, needs a pulling impulse there:
    the walk says so (the foot would leave the ground: no double support)."""
    scenario = load_scenario("compass-gait").with_overrides({"domain": DS})
    setup = scenario.build()
    q, dq = setup.q0, setup.dq0
    _, _, old = setup.plant.held_impact(q, dq)
    assert old[1] < 0
    assert walk(setup.problem, q, dq, 1, phase="pre-impact").outcome == "negative_normal_impulse"
