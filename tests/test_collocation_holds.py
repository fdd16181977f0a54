"""Collocation through a held contact (``design.collocation.transcription``): its held dynamics, its
flat landing and its least torques are the simulator's.

* The held dynamics, ``M q'' = f + B u + J^T lam`` with ``J q'' = bottom``, traced from the
  simulator's kernels: zero at the simulator's own ``(q'', lam)`` (``PlanarBiped.held_acceleration``)
  for every built-in robot's contacts (parameters scaled, random states), one row for a point of
  the pinned link (a heel), two for any other. Error budget: the kernel solves the held system by
  LU and the Schur complement, so its residual is ``eps`` times that system's condition number (at
  most about 1e4 at these states) times its scale, about 1e-12: asked 1e-10 of the scale.
* The flat landing's second stage (the new stance heel's impact after the toe's): zero at the
  simulator's post-impact rates and heel impulse (``PlanarBiped.held_impact``), its change of
  linear momentum the sum of the heel's and the toe's impulses, the old stance foot's velocity
  the plant's (the same budget; the velocity, a product without a solve, 1e-12).
* The least torques: at random states and random desired output accelerations, the torques that
  NumPy's pseudo-inverse gives from the plant's held dynamics (as ``test_held_control`` checks the
  simulator's) satisfy the collocation's implicit condition ``u = B^T z``, ``M z + J^T mu = J_R^T
  w``, ``J z = 0`` (its least-squares residual in ``(z, mu, w)`` is rounding: asked 1e-9 of the
  torques' scale; the pseudo-inverse rounds by eps times the held system's condition number),
  while torques off the least-norm solution by a null direction of ``A_R`` do not (a check that
  can fail). On RABBIT in double support (three of four outputs, as many as the held chain's
  degrees of freedom) that is the internal force between the feet removed; on the seven-link
  walker on a flat foot (five of six) it also needs the outputs' own Jacobian ``J_R``. With its
  stance ankle on a torque curve the other five torques are the only ones that zero the five
  outputs (from the plant's held dynamics, the ankle's torque given), and the ankle off its curve
  fails; the curve at a point is the Bezier polynomial of the outputs' phase (``_curve_function``
  against its Bernstein form, to rounding: 1e-12 of the control points).
* What the design writes: the flat landing's impact invariance (the landed state on the first
  curve with its rates zero, to rounding: asked 1e-11; the toe's impact alone misses by over
  1e-3), and a held domain's uncontrolled outputs fitted to the trajectory so that the next
  domain starts on its designed curve (an exact Bezier motion recovered to 1e-9, the join exact
  to 1e-12).
* A design with a touch inside the step is refused in one line.
* Past a domain that ends by its held contact's force (heel-off, whose phase the program finds)
  mid-step is no junction: the segments are the domains, and the clearance is asked along the
  swing, the swing foot's height above ``4 s (1 - s)`` times ``clearance_m`` at the step's phase
  ``s``: at a guess whose phase ramps, the group's values are the plant's swing foot heights less
  that profile, to rounding (1e-12 m). A step whose exits are phases keeps mid-step a junction.
"""

import tomllib
from importlib import resources
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st

from hybridgait import load_scenario
from hybridgait.cli import main
from hybridgait.control import VirtualConstraints, impact_invariant, joined
from hybridgait.design.collocation.design import RADAU_POINTS, _fitted, _flat_landing
from hybridgait.design.collocation.schemes import Radau
from hybridgait.design.collocation.transcription import Hold, StepCollocation, StepGuess
from hybridgait.design.problem import Targets
from hybridgait.design.spec import load_design
from hybridgait.model.planar import load_robot
from hybridgait.sim import ActuatorLimits, Contact

from strategies import any_robot

REL = 1e-12
DESIGN = "seven-link-walk"      # the seven-link walker's design, heel to toe


def holding(robot, name, outputs=None, controlled=None, landing=None, phase=None, curves=()):
    """A two-domain collocation of ``robot`` whose first domain holds contact ``name`` (its motors
    ``curves`` on torque curves)."""
    hold = Hold(name, *robot.contact(name), robot.hold_rows(name))
    phase = np.eye(robot.n)[0] if phase is None else phase
    return StepCollocation(robot, Targets(), ActuatorLimits(), Contact(), phase,
                           intervals=6, outputs=outputs, scheme=Radau(RADAU_POINTS), exits=(0.0,), phases=(-0.3, 0.3),
                           holds=(hold, None), controlled=(controlled, None), landing=landing,
                           torque_curves=(tuple((k, (0.0,) * 4) for k in curves), ()))


@settings(max_examples=10, deadline=None)
@given(robot=any_robot(), seed=st.integers(0, 2**31 - 1))
def test_the_collocations_held_dynamics_are_the_simulators(robot, seed):
    rng = np.random.default_rng(seed)
    for name in list(robot.contacts)[1:]:
        collocation = holding(robot, name)
        rows = robot.hold_rows(name)
        for _ in range(2):
            q, dq, u = rng.uniform(-0.6, 0.6, robot.n), rng.uniform(-2, 2, robot.n), rng.uniform(-20, 20, robot.m)
            ddq, force = robot.held_acceleration(q, dq, u, name)
            lam = force if rows == 2 else force[1:]             # one row: the normal force, on the base plane
            residual = np.array(collocation._held[0](q, dq, u, ddq, lam)).ravel()
            M = robot.mass_matrix(q)
            scale = max(1.0, np.abs(M).max() * np.abs(ddq).max(), np.abs(force).max(), robot.total_mass * robot.g)
            assert np.abs(residual).max() <= REL * scale * 1e2, f"{name}: {np.abs(residual).max()}"


def test_the_collocations_flat_landing_is_the_simulators():
    model = load_robot("seven-link")
    collocation = holding(model, "stance heel", landing=model.contact("swing heel"))
    rng = np.random.default_rng(7)
    flat = np.arctan2(-0.076, 0.039)
    for _ in range(5):
        q = np.array([flat + 0.35, 0.49, 0.35, -0.31, -0.26, flat, 0.05]) + rng.uniform(-0.05, 0.05, 7)
        dq = rng.uniform(-1.5, 1.5, 7)
        q_plus, dq_toe, _ = model.impact(q, dq)
        dq_plus, heel, toe = model.held_impact(q_plus, dq_toe, "stance heel")
        residual, jump, old = (np.array(v).ravel() for v in collocation._landing(q_plus, dq_toe, dq_plus, heel[1:]))
        scale = max(1.0, model.total_mass * np.abs(dq_toe).max())
        assert np.abs(residual).max() <= REL * scale * 1e2
        np.testing.assert_allclose(jump, heel + toe, rtol=0, atol=REL * scale * 1e2)
        np.testing.assert_allclose(old, model.contact_velocity("swing foot", q_plus, dq_plus), rtol=0,
                                   atol=REL * scale)


#: (design, held contact, controlled outputs, the motors on torque curves)
CASES = {"rabbit": ("rabbit-walk", "swing foot", (0, 1, 3), ()),
         "seven-link": (None, "stance heel", (0, 1, 2, 3, 5), ()),
         "seven-link, its ankle on a torque curve": (None, "stance heel", (0, 1, 2, 3, 5), (4,))}


def _least_squares_residual(collocation, q, dq, params, u, tau):
    """The least residual of the collocation's least-torque condition over ``(z, mu, w)`` (linear
    in them), the torque curves at ``tau``."""
    f = collocation._least_torque[0]
    n, rows, p = collocation.n, collocation.holds[0].rows, f.size1_in(6)
    unknowns = n + rows + p
    zero = np.array(f(q, dq, params, u, np.zeros(n), np.zeros(rows), np.zeros(p), tau)).ravel()
    columns = []
    for j in range(unknowns):
        e = np.zeros(unknowns)
        e[j] = 1.0
        columns.append(np.array(f(q, dq, params, u, e[:n], e[n:n + rows], e[n + rows:], tau)).ravel() - zero)
    A = np.column_stack(columns)
    x = np.linalg.lstsq(A, -zero, rcond=None)[0]
    return np.abs(A @ x + zero).max()


@pytest.mark.parametrize("case", CASES)
def test_the_collocations_least_torques_are_the_simulators(case):
    scenario_name, name, rows, curves = CASES[case]
    scenario = load_design(DESIGN).scenario if scenario_name is None else load_scenario(scenario_name)
    model, outputs = scenario.nominal_model(), scenario.controller().outputs
    collocation = holding(model, name, outputs=(outputs.H0, outputs.coefficients.shape[1] - 1), controlled=rows,
                          phase=outputs.phase, curves=curves)
    free = [k for k in range(model.m) if k not in curves]
    params = np.concatenate((outputs.coefficients[list(rows)].ravel(order="F"), [outputs.theta_plus,
                                                                                outputs.theta_minus]))
    rng = np.random.default_rng(3)
    m = model.m
    for _ in range(4):
        q = outputs.zero_dynamics_curve(rng.uniform(outputs.theta_plus, outputs.theta_minus))[0]
        q = q + rng.uniform(-0.02, 0.02, model.n)
        dq = rng.uniform(-1.0, 1.0, model.n)
        _, _, Jy, bias = outputs.evaluate(q, dq)
        ddq0 = model.held_acceleration(q, dq, np.zeros(m), name)[0]
        A = np.column_stack([Jy @ (model.held_acceleration(q, dq, e, name)[0] - ddq0) for e in np.eye(m)])
        v = rng.uniform(-5, 5, outputs.p)
        tau = np.zeros(m)
        tau[list(curves)] = rng.uniform(-40, 40, len(curves))
        R = list(rows)
        least = tau.copy()
        least[free] = np.linalg.pinv(A[np.ix_(R, free)]) @ (v[R] - bias[R] - Jy[R] @ ddq0 - A[R] @ tau)
        scale = 1.0 + np.abs(least).max()
        assert _least_squares_residual(collocation, q, dq, params, least, tau) <= 1e-9 * scale
        if curves:                                               # a curve's motor off its curve
            off = least + 0.1 * scale * np.eye(m)[curves[0]]
        else:                                                    # a torque that moves no controlled output
            off = least + 0.1 * scale * np.linalg.svd(A[R])[2][-1]
        assert _least_squares_residual(collocation, q, dq, params, off, tau) > 1e-4 * scale


def test_a_touch_inside_the_step_is_refused_in_one_line(tmp_path, capsys):
    data = tomllib.loads((resources.files("hybridgait.design") / "seven-link-walk.toml").read_text())
    data["domain"] = [{"name": "toe_down", "exit": "touches"}, *data["domain"]]
    path = tmp_path / "touch.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["design", str(path)]) == 2
    err = capsys.readouterr().err
    assert "not exit = 'touches'" in err and len(err.strip().splitlines()) == 1


def test_a_flat_landing_leaves_the_written_outputs_zero_with_their_rates():
    """``impact_invariant`` through the flat landing (``design._flat_landing``): from the end of
    the last domain's curve on its zero dynamics, the landed state is on the first domain's curve
    with its rates zero (Westervelt et al. 2007, Theorem 6.5, with the landing's impact map)."""
    spec = load_design(DESIGN)
    model, outputs = spec.scenario.nominal_model(), spec.scenario.controller().outputs
    landing = _flat_landing(model, "stance heel")
    first = impact_invariant(outputs, model, impact=landing)
    q_minus, dq_minus = outputs.zero_dynamics_state(outputs.theta_minus, 1.3)
    q_plus, dq_plus, _ = landing(q_minus, dq_minus)
    y, dy = first.evaluate(q_plus, dq_plus)[:2]
    assert np.abs(y).max() <= 1e-12 and np.abs(dy).max() <= 1e-11
    point = impact_invariant(outputs, model)                   # the toe's impact alone leaves other rates
    assert np.abs(point.evaluate(q_plus, dq_plus)[1]).max() > 1e-3


def test_a_held_domains_uncontrolled_outputs_are_fitted_and_join_the_next_domain():
    """``design._fitted``: the controlled rows stay the design's; an uncontrolled one (the stance
    ankle's on a flat foot) whose motion is a Bezier curve of the degree, ending where the next
    domain's starts and with its slope, is recovered to rounding; ``joined`` then gives the next
    domain its designed first two control points."""
    spec = load_design(DESIGN)
    model, outputs = spec.scenario.nominal_model(), spec.scenario.controller().outputs
    rows = (0, 1, 2, 3, 5)
    collocation = holding(model, "stance heel", outputs=(outputs.H0, 5), controlled=rows, phase=outputs.phase)
    lo, hi = outputs.theta_plus, outputs.theta_minus
    mid = 0.5 * (lo + hi)
    rng = np.random.default_rng(11)
    b = outputs.coefficients + rng.uniform(-0.05, 0.05, outputs.coefficients.shape)
    late = VirtualConstraints(outputs.H0, outputs.phase, "bezier", b, mid, hi)
    a = outputs.coefficients.copy()
    a[4, 5] = b[4, 0]                                             # row 4 ends where the late curve starts
    a[4, 4] = b[4, 0] - (b[4, 1] - b[4, 0]) * (mid - lo) / (hi - mid)          # with its slope
    early = VirtualConstraints(outputs.H0, outputs.phase, "bezier", a, lo, mid)
    points = sorted(set([collocation.domain_starts[0]] + collocation.domain_points(0)))
    x = np.zeros((collocation.points, 2 * model.n))
    for r, theta in zip(points, np.linspace(lo, mid, len(points))):
        x[r] = np.concatenate(early.zero_dynamics_state(theta, 1.0))
    full = _fitted(early, SimpleNamespace(x=x), collocation, 0, rows, a[list(rows)], lo, mid, (b, hi - mid))
    np.testing.assert_array_equal(full[list(rows)], a[list(rows)])
    np.testing.assert_allclose(full[4], a[4], rtol=0, atol=1e-9)
    again = joined(early.replace(coefficients=full), late)
    np.testing.assert_allclose(again.coefficients[4, :2], b[4, :2], rtol=0, atol=1e-12)


def test_past_an_exit_by_a_force_the_clearance_is_asked_along_the_swing():
    robot = load_robot("seven-link")
    hold, clearance = Hold("stance heel", *robot.contact("stance heel"), 1), 0.03
    phase = np.array([0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0])

    def step(lifts):
        return StepCollocation(robot, Targets(clearance=clearance), ActuatorLimits(), Contact(), phase, intervals=6,
                               scheme=Radau(RADAU_POINTS), exits=(0.0,), phases=(-0.3, 0.3), holds=(hold, None),
                               lifts=lifts)

    by_phase, by_force = step(()), step((0,))
    assert by_phase.junctions == ["mid", 0] and by_force.junctions == [0] and by_force.segments == [0, 1]
    P = by_force.points
    q = np.zeros((P, robot.n))
    q[:, 1] = q[:, 2] = np.linspace(-0.3, 0.3, P)                  # the phase ramps
    q[:, 3] = q[:, 4] = -q[:, 1]
    x = np.concatenate((q, np.zeros_like(q)), axis=1)
    program = by_force.build(StepGuess((0.3, 0.3), x, np.zeros((P, robot.m))))
    names = [g.name for g in program.groups]
    assert "mid-step half way in phase" not in names and "swing foot clearance at mid-step" not in names
    group = next(g for g in program.groups if g.name.startswith("swing foot clearance"))
    opti = program.opti
    value = np.array(ca.Function("v", [opti.x], [group.value])(opti.debug.value(opti.x, opti.initial()))).ravel()
    s = (q[1:-1] @ phase - q[0] @ phase) / (q[-1] @ phase - q[0] @ phase)
    heights = np.array([robot.swing_foot_position(qi)[1] for qi in q[1:-1]])
    assert np.allclose(value, heights - 4.0 * clearance * s * (1.0 - s), rtol=0, atol=1e-12)
    assert by_force.mid_point(q) == np.argmin(np.abs(q @ phase))
    assert {"mid-step half way in phase", "swing foot clearance at mid-step"} <= {
        g.name for g in by_phase.build(StepGuess((0.15, 0.15, 0.3), x, np.zeros((P, robot.m)))).groups}


def test_a_torque_curve_in_the_collocation_is_its_bezier_polynomial_of_the_phase():
    spec = load_design(DESIGN)
    model, outputs = spec.scenario.nominal_model(), spec.scenario.controller().outputs
    collocation = holding(model, "stance heel", outputs=(outputs.H0, 3), controlled=(0, 1, 2, 3, 5),
                          phase=outputs.phase, curves=(4,))
    rng = np.random.default_rng(11)
    a = rng.uniform(-80, 80, 4)
    for _ in range(5):
        q = rng.uniform(-0.8, 0.8, model.n)
        low, high = sorted(rng.uniform(-0.5, 0.5, 2))
        params = np.concatenate((rng.uniform(-1, 1, 5 * 4), [low, high]))
        tau = np.array(collocation._curves[0](q, params, a)).ravel()
        s = (outputs.phase @ q - low) / (high - low)
        bernstein = np.array([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s ** 2 * (1 - s), s ** 3])
        assert np.abs(tau[4] - bernstein @ a) <= 1e-12 * np.abs(a).max() * max(1.0, abs(s)) ** 3
        assert np.all(np.delete(tau, 4) == 0.0)


def test_the_joints_ranges_of_motion_are_asked_at_every_point():
    """The group's values are ``B^T q - low`` and ``high - B^T q`` of each ranged joint at every
    point (to rounding, 1e-12 rad), from the robot file's ``range_deg``."""
    spec = load_design(DESIGN)
    model, outputs = spec.scenario.nominal_model(), spec.scenario.controller().outputs
    collocation = holding(model, "stance heel", outputs=(outputs.H0, 5), controlled=(0, 1, 2, 3, 5),
                          phase=outputs.phase, curves=(4,))
    rng = np.random.default_rng(5)
    P, n = collocation.points, model.n
    x = np.hstack((rng.uniform(-0.5, 0.5, (P, n)), rng.uniform(-1, 1, (P, n))))
    guess = StepGuess(tuple(np.full(len(collocation.segments), 0.2)), x, np.zeros((P, model.m)),
                      (outputs.coefficients, outputs.coefficients), phases=(-0.3, 0.3))
    program = collocation.build(guess)
    (group,) = [g for g in program.groups if g.name.startswith("joints inside their ranges")]
    values = np.array(ca.Function("g", [program.opti.x], [group.value])(program.opti.debug.value(
        program.opti.x, program.opti.initial()))).ravel()
    angles = x[:, :n] @ model.B
    low, high = model.joint_ranges.T
    want = np.concatenate((angles - low, high - angles), axis=1)        # (points, 2 m), the group's order
    np.testing.assert_allclose(values, want.ravel(), rtol=0, atol=1e-12)
