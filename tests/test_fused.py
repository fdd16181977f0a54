"""The closed loop generated for each robot's structure (``sim.fused``) against the package's
generic one (``swing.swing_rhs``), which the walks ran before it.

Error budget: both solve the same linear systems (the controller's model's and the plant's mass
matrices, the decoupling matrix) by backward-stable factorizations, Cholesky (``L D L^T``) and
LU with pivoting, so their results differ by about ``eps`` times the systems' condition
numbers: ``kappa``, the plant's mass matrix's, or the model's times the decoupling matrix's
where that is larger (the torques' error passes through both). Compared to ``100 eps kappa`` of
the largest entry; measured at most ``1.5 eps kappa`` (the rimless wheel, ``kappa = 1``), and
at most 2e-14 of the largest entry at states near each built-in scenario's gait (the
``paper-robot-walk`` design, whose decoupling matrix is the worst conditioned). Farther from
the gaits the decoupling matrix can be nearly singular and the two drift apart with it (7e-13
measured at states 0.4 rad off the offset walker's), each as close to the exact value as its
conditioning allows: a fixed tolerance would be a bet on the states drawn.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridgait import load_scenario
from hybridgait.model.robot_file import load_robot_file
from hybridgait.scenarios import builtin_names
from hybridgait.sim.fused import Structure, elimination_order, fused_rhs
from hybridgait.sim.options import ActuatorLimits
from hybridgait.sim.problem import SWING_HOOKS
from hybridgait.sim.swing import SWING

from strategies import TEST_ROBOTS

OFFSET = next(p for p in TEST_ROBOTS if p.endswith("offset-walker.toml"))
#: every built-in scenario, and RABBIT's walk on the robot with centres of mass off its links
CASES = [(name, {}) for name in builtin_names()] + [
    ("rabbit-walk", {"robot.name": OFFSET, "outputs.H0": load_robot_file("rabbit")["outputs"]["H0"]})]


@settings(max_examples=40, deadline=None)
@given(case=st.sampled_from(CASES), seed=st.integers(0, 2**31 - 1), saturate=st.booleans())
def test_the_fused_closed_loop_is_the_generic_one(case, seed, saturate):
    name, changes = case
    scenario = load_scenario(name).with_overrides(changes)
    base = scenario.build().problem
    rng = np.random.default_rng(seed)
    problem = base.replace(plant=base.plant.scaled(**{k: rng.uniform(0.9, 1.1) for k in base.plant.parameters}))
    if saturate:
        problem = problem.replace(limits=ActuatorLimits(torque_limit=3.0, saturate=True))
    x = problem.initial_state(*scenario.initial_state(base))
    x[:problem.n] += rng.uniform(-0.25, 0.25, problem.n)
    x[problem.n:2 * problem.n] += rng.uniform(-1.5, 1.5, problem.n)
    generic, fused = problem.system(), problem.system()
    f, g = np.empty(x.size), np.empty(x.size)
    SWING_HOOKS.rhs(generic, 0.0, x, f)
    fused_rhs(problem)(fused, 0.0, x, g)
    budget = 100 * np.finfo(float).eps * _kappa(problem, x)
    np.testing.assert_allclose(g, f, rtol=0, atol=budget * max(1.0, np.abs(f).max()))
    a, b = SWING.read(generic.work), SWING.read(fused.work)        # what the guards and statistics read
    for field in ("u", "acc", "s", "c", "at"):
        expected = getattr(a, field)
        np.testing.assert_allclose(getattr(b, field), expected, rtol=0,
                                   atol=budget * max(1.0, np.abs(expected).max(initial=0.0)), err_msg=field)
    assert fused.ints[2] == generic.ints[2] == 1                    # one evaluation counted


def _kappa(problem, x):
    """The condition number that bounds the two closed loops' difference (the notes above)."""
    n = problem.n
    q, dq = x[:n], x[n:2 * n]
    kappa = np.linalg.cond(problem.plant.mass_matrix(q))
    model, outputs = problem.controller.nominal, problem.controller.outputs
    if outputs.p:
        M = model.mass_matrix(q)
        A = outputs.evaluate(q, dq)[2] @ np.linalg.solve(M, model.B)
        kappa = max(kappa, np.linalg.cond(M) * np.linalg.cond(A))
    return kappa


def test_the_paper_s_mass_matrix_is_an_arrow_factored_with_no_fill_in():
    """The swing leg and the torso do not couple (their only link is through the stance leg): the
    factor has the matrix's own pattern in the elimination order (the swing leg first), no
    fill-in, where the order of the coordinates would fill in the torso-swing leg entry."""
    problem = load_scenario("paper-fig4").build().problem
    S = Structure([problem.plant, problem.controller.nominal], problem.controller.outputs)
    np.testing.assert_array_equal(S.M, [[1, 1, 1], [1, 1, 0], [1, 0, 1]])
    order, L = elimination_order(S.M)
    assert order[0] == 1
    np.testing.assert_array_equal(L, np.tril(S.M[np.ix_(order, order)]))
    assert L.sum() == 5       # in the coordinates' order the factor has 6: the stance leg first fills in


def test_a_parameter_at_zero_keeps_the_entries_it_would_fill():
    """The structure is the robot's, not its parameter set's: the offset walker with its torso's
    centre of mass on the torso's axis (``d_torso = 0``) still reads the torso's across terms, so
    one kernel serves a sweep that moves it off."""
    robot = load_scenario("rabbit-walk").with_overrides({"robot.name": OFFSET}).nominal_model()
    on_axis = robot.replace(d_torso=0.0)
    assert Structure([on_axis]).key() == Structure([robot]).key()
    assert not np.array_equal(on_axis.V != 0, robot.V != 0)        # the numbers have the zeros
