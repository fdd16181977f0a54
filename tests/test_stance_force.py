"""The stance foot's force against physics computed here, and the walk's contact and actuator
events located where their conditions cross zero.

Gravity in the surface frame (x along the slope in the walking direction, y along its normal;
DESIGN.md): "up" is the normal tilted by ``+lambda`` towards the walking direction (``lambda``
positive uphill), ``up = (sin lambda, cos lambda)``, so gravity is ``-g up``. Newton's law for
the whole robot, the floor's force ``F`` on the stance foot being the only external force
besides the weight, is therefore ``F = p' + M g up`` (``p`` the total linear momentum): on a
level floor a robot at rest carries ``F = (0, M g)``, and on an uphill slope the floor pushes it
uphill (``F_t = M g sin lambda > 0``). The potential energy of the model is checked to measure
height along the same ``up`` (``test_the_model_measures_height_along_the_tests_up``).

Events (lift, slip, scuff, speed and torque limits) are checked on an ideal walk sampled every
``DENSE_DT``: the event's condition ``g(x)``, written here, is evaluated on its samples and
its first zero crossing interpolated; the walk with the limit must end there, with ``g`` zero
at its final state to within ``g'`` times the event tolerance.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from walkers import walker

from hybridgait import ThreeLinkBiped
from hybridgait.model import load_robot
from hybridgait.scenarios import load_scenario
from hybridgait.scenarios.profiles import leg_length
from hybridgait.sim import ActuatorLimits, Contact, walk

SAMPLE_DT = 1e-3     # s, the momentum test's difference step
DENSE_DT = 1e-4      # s, the finest sampling the simulator allows: where events are looked for
EVENT_TOL = 1e-8     # s, the event tolerance of the event tests (coarse enough to dominate rounding)
IMPACT_MARGIN = 0.02  # s, samples this close to an impact are left out of the momentum test


# -- physics written here -----------------------------------------------------------------------

def up(plant):
    """Gravity's "up" in the surface frame: the normal tilted by ``+slope`` forwards."""
    return np.array([math.sin(plant.slope), math.cos(plant.slope)])


def weight(plant):
    """``M g up``: what the floor carries for a robot at rest."""
    return plant.total_mass * plant.g * up(plant)


def mass_point_velocities(plant, Q, dQ):
    """(N, K, 2) velocities of the point masses at configurations ``Q`` and rates ``dQ`` (N, n).

    With absolute angles from the surface normal a point with coefficient row ``a`` is at
    ``sum_j a_j (sin q_j, cos q_j)`` (checked against the model's ``mass_positions``), so it
    moves at ``sum_j a_j (cos q_j, -sin q_j) q'_j``."""
    A = plant.coefficients
    for q in Q[:: max(1, len(Q) // 20)]:
        mine = np.stack((A @ np.sin(q), A @ np.cos(q)), axis=-1)
        np.testing.assert_allclose(mine, plant.mass_positions(q), rtol=0, atol=1e-12)
    return np.stack(((np.cos(Q) * dQ) @ A.T, -(np.sin(Q) * dQ) @ A.T), axis=-1)


def linear_momentum(plant, Q, dQ):
    """(N, 2) total linear momentum ``sum_k m_k v_k`` (link inertias carry none)."""
    return np.einsum("k,nkd->nd", plant.masses, mass_point_velocities(plant, Q, dQ))


def controller_torque(problem, x):
    """The torques of ``problem``'s controller at the state ``x = (q, q', z)``: its law's desired
    output acceleration ``v``, inverted on its nominal model by NumPy solves,
    ``u = (J M^-1 B)^-1 (v - b - J M^-1 (G - C q'))``, clipped where the limit saturates."""
    c, n = problem.controller, problem.n
    if problem.plant.m == 0 or c.outputs.p == 0:
        return np.zeros(problem.plant.m)
    q, dq, z = x[:n], x[n:2 * n], x[2 * n:]
    v, _ = c.desired_acceleration(q, dq, z)
    _, _, J, b = c.outputs.evaluate(q, dq)
    N = c.nominal
    M = N.mass_matrix(q)
    free = np.linalg.solve(M, N.gravity(q) - N.coriolis(q, dq) @ dq)
    u = np.linalg.solve(J @ np.linalg.solve(M, N.B), v - b - J @ free)
    limit = problem.limits.torque_limit
    if limit is not None and problem.limits.saturate:
        u = np.clip(u, -limit, limit)
    return u


def floor_force(problem, x):
    """``(F_t, F_n)`` from the plant at ``x`` under the controller's torques there."""
    n = problem.n
    return problem.plant.stance_force(x[:n], x[n:2 * n], controller_torque(problem, x))


def joint_rates(problem, x):
    n = problem.n
    return problem.plant.B.T @ x[n:2 * n]


# -- walks and event location --------------------------------------------------------------------

def scenario(name, overrides=None, steps=3):
    """``(problem, q0, dq0, phase)`` of a built-in scenario with ``{"section.key": value}`` changed."""
    st = load_scenario(name).with_overrides(overrides or {}).build(steps=steps)
    return st.problem, st.q0, st.dq0, st.phase


def with_options(problem, **options):
    return problem.replace(options=dataclasses.replace(problem.options, **options))


def ideal(problem):
    """The same walk with an ideal floor and unlimited actuators, sampled every ``DENSE_DT``."""
    return with_options(problem.replace(limits=ActuatorLimits(), contact=Contact()), sample_dt=DENSE_DT)


def step_starts(trajectory):
    """The state at the start of each swing phase sampled (the step's first sample)."""
    return {k: trajectory.x[np.argmax(trajectory.step == k)] for k in np.unique(trajectory.step)}


def first_crossing(t, g):
    """The first downward zero crossing of the samples ``g`` (positive at first) at times ``t``,
    by linear interpolation, with the interpolation's error bound ``h^2/8 |g''| / |g'|`` (``g''``
    from the second differences next to the crossing, doubled), and the slope ``|g'|`` there."""
    j = int(np.argmax(g <= 0))
    assert j > 0 and g[j] <= 0 < g[j - 1], "the condition never crosses zero in the ideal walk"
    h = t[j] - t[j - 1]
    slope = (g[j - 1] - g[j]) / h
    near = [k for k in (j - 1, j) if 0 < k < len(g) - 1]
    curvature = max(abs(g[k + 1] - 2 * g[k] + g[k - 1]) / h**2 for k in near)
    return t[j - 1] + g[j - 1] / slope, h**2 / 8 * 2 * curvature / slope, slope


def crossing_in_ideal_walk(problem, q0, dq0, phase, condition, steps):
    """``(time, its error bound, slope)`` where ``condition(problem, x, step start)`` first crosses
    zero along the ideal walk (within a swing phase: an impact's jump is no crossing)."""
    result = walk(ideal(problem), q0, dq0, steps, phase)
    tr = result.trajectory
    starts = step_starts(tr)
    for k in sorted(starts):
        rows = np.nonzero(tr.step == k)[0]
        g = np.array([condition(problem, tr.x[i], starts[k]) for i in rows])
        if np.any(g <= 0):
            assert g[0] > 0, "the condition is violated where the step starts: no crossing to locate"
            return first_crossing(tr.t[rows], g)
    raise AssertionError("the condition never crosses zero in the ideal walk")


def assert_event_located(problem, q0, dq0, phase, condition, outcome, scale, steps=2):
    """The walk ends with ``outcome`` where ``condition`` first crosses zero along the ideal walk
    (to the interpolation's bound plus twice the event tolerance), with the condition zero at
    its final state to within ``|g'|`` times twice the event tolerance (plus rounding, 1e-9 of
    ``scale``, the condition's size). Returns the walk's result and that tolerance on ``g``."""
    problem = with_options(problem, event_tol=EVENT_TOL, sample_dt=DENSE_DT)
    t_cross, bound, slope = crossing_in_ideal_walk(problem, q0, dq0, phase, condition, steps)
    result = walk(problem, q0, dq0, steps, phase)
    assert result.outcome == outcome, result.outcome
    assert abs(result.end_time - t_cross) <= 2 * bound + 2 * EVENT_TOL + 1e-12, (result.end_time, t_cross, bound)
    start = step_starts(result.trajectory)[len(result.steps)]
    g_end = condition(problem, result.final_state, start)
    rounding = 1e-9 * scale
    tol = slope * 2 * EVENT_TOL + rounding
    assert -tol <= g_end <= rounding, (g_end, tol)
    # the walk's own last sample is its final state, with the torques computed here
    np.testing.assert_allclose(result.trajectory.x[-1], result.final_state, rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.trajectory.u[-1], controller_torque(problem, result.final_state),
                               rtol=1e-9, atol=1e-9)
    return result, tol


# -- Newton's law along walks --------------------------------------------------------------------

@pytest.mark.parametrize("name", ["grizzle2001", "paper-fig4", "compass-gait"])
def test_stance_force_is_the_rate_of_linear_momentum_plus_the_weight(name):
    """``F = p' + M g up`` along a simulated walk (level, 25 deg uphill, 3 deg downhill), ``p``
    from the mass points' velocities and ``p'`` by central differences inside each step.

    The central difference is exactly the mean of ``p'`` over ``[t - h, t + h]``, so it differs
    from ``p'(t)`` by at most ``h/2 max |p''|`` there (a bound that also holds where the
    finite-time law makes ``p''`` jump); ``max |p''|`` is estimated by the second differences of
    ``p`` over the neighbouring samples and doubled. Samples within ``IMPACT_MARGIN`` of an
    impact (where the paper walker's post-impact torque transient is fastest) are left out; the
    tolerance must stay under 1 % of the weight, so a wrong weight term fails."""
    problem, q0, dq0, phase = scenario(name)
    h = SAMPLE_DT
    result = walk(with_options(problem, sample_dt=h), q0, dq0, 3, phase)
    assert result.outcome == "completed"
    plant, tr = problem.plant, result.trajectory
    p = linear_momentum(plant, tr.q, tr.dq)
    t, step = tr.t, tr.step
    i = np.arange(2, len(t) - 2)
    inside = np.ones(i.size, bool)
    for d in (-2, -1, 0, 1):       # uniform spacing, one swing phase, over i - 2 .. i + 2
        inside &= (step[i + d] == step[i + d + 1]) & (np.abs(t[i + d + 1] - t[i + d] - h) < 1e-9)
    first = {k: t[step == k][0] for k in np.unique(step)}
    last = {k: t[step == k][-1] for k in np.unique(step)}
    inside &= np.array([first[step[j]] + IMPACT_MARGIN < t[j] < last[step[j]] - IMPACT_MARGIN for j in i])
    i = i[inside]
    assert i.size > 0.8 * (result.end_time - 6 * IMPACT_MARGIN) / h
    dp = (p[i + 1] - p[i - 1]) / (2 * h)
    ddp = np.maximum.reduce([np.abs(p[i + d + 1] - 2 * p[i + d] + p[i + d - 1]) / h**2 for d in (-1, 0, 1)])
    W = np.linalg.norm(weight(plant))
    tol = 2 * (h / 2) * ddp + 1e-9 * W   # the mean-value bound, doubled, plus rounding
    assert tol.max() < 0.01 * W
    error = np.abs(dp + weight(plant) - tr.force[i])
    assert np.all(error <= tol), (error / tol).max()


def test_the_model_measures_height_along_the_tests_up():
    """The model's potential energy is ``M g`` times the centre of mass's height along ``up``
    (so the weight written here is the model's gravity), on slopes of both signs."""
    rng = np.random.default_rng(1)
    for slope in (math.radians(25.0), 0.0, math.radians(-10.0)):
        robot = ThreeLinkBiped(slope=slope)
        for q in rng.uniform(-1.5, 1.5, (5, 3)):
            height = up(robot) @ robot.center_of_mass(q)
            assert abs(robot.potential_energy(q) - robot.total_mass * robot.g * height) < 1e-10


# -- statics ---------------------------------------------------------------------------------

def balanced(robot, pose):
    """``pose`` with its first (stance) angle chosen so that the centre of mass is straight
    above the stance foot (its offset across ``up`` is zero)."""
    def offset(q1):
        c = robot.center_of_mass(np.r_[q1, pose[1:]])
        return c[0] * math.cos(robot.slope) - c[1] * math.sin(robot.slope)

    return np.r_[brentq(offset, -1.2, 1.2, xtol=1e-15), pose[1:]]


STATIC_CASES = [
    ("three-link", {}, 0.0, [0.0, -0.3, 0.5]),                             # level: F = (0, M g)
    ("three-link", {}, math.radians(25.0), [0.0, -0.3, 0.5]),
    ("three-link", {"M_T": 10.0}, math.radians(-10.0), [0.0, 0.2, -0.4]),
    ("compass-gait", {}, math.radians(-3.0), [0.0, math.radians(-3.0)]),   # the swing leg hangs
    ("rabbit", {}, math.radians(8.0), [0.0, 0.3, -0.2, -0.5, 0.1]),
]


@pytest.mark.parametrize("name, params, slope, pose", STATIC_CASES)
def test_a_robot_standing_still_carries_its_weight(name, params, slope, pose):
    """At rest in a balanced pose, held by the torques that cancel gravity (``G + B u = 0``, which
    has a solution only with the centre of mass above the foot), nothing accelerates and the
    floor carries the weight: ``F = M g (sin lambda, cos lambda)``, ``F_t / F_n = tan lambda``."""
    robot = load_robot(name, slope=slope, **params)
    q, dq = balanced(robot, np.array(pose)), np.zeros(robot.n)
    G = robot.gravity(q)
    u = np.linalg.lstsq(robot.B, -G, rcond=None)[0] if robot.m else np.zeros(0)
    scale = robot.total_mass * robot.g
    assert np.abs(G + robot.B @ u).max() < 1e-9 * scale
    assert np.abs(robot.acceleration(q, dq, u)).max() < 1e-9
    F_t, F_n = robot.stance_force(q, dq, u)
    assert abs(F_n - scale * math.cos(slope)) < 1e-9 * scale
    assert abs(F_t - scale * math.sin(slope)) < 1e-9 * scale
    assert abs(F_t / F_n - math.tan(slope)) < 1e-12


# -- events located ---------------------------------------------------------------------------

def test_slip_is_located_where_the_ratio_reaches_the_friction_coefficient():
    """Friction just below the largest ``|F_t| / F_n`` of grizzle2001's first step: the stance
    foot slips where the ratio (from the model's force under the controller's torques) first
    reaches ``mu``. The walk starts after its initial impact, whose impulse would leave that
    cone first (``foot_slips``)."""
    problem, q0, dq0, _ = scenario("grizzle2001")
    q0, dq0, _ = problem.plant.impact(q0, dq0)
    phase = "swing"
    first = walk(problem, q0, dq0, 1, phase)
    mu = 0.97 * first.steps[0].max_friction_ratio

    def margin(problem, x, start):
        F_t, F_n = floor_force(problem, x)
        assert F_n > 0
        return mu - abs(F_t) / F_n

    slipping = problem.replace(contact=Contact(friction=mu))
    r, tol = assert_event_located(slipping, q0, dq0, phase, margin, "stance_foot_slips", scale=mu)
    assert r.steps_completed == 0
    F_t, F_n = floor_force(slipping, r.final_state)
    assert abs(abs(F_t) / F_n - mu) <= tol


def test_lift_is_located_where_the_normal_force_vanishes():
    """The compass gait launched at 2.7 times its gait's rates (4 and 4.8 rad/s before its first
    impact) on a floor of unbounded friction: its swing leg whips forwards and pulls the stance
    foot off the floor; the walk ends where ``F_n`` first reaches zero. (With a finite ``mu``
    the cone ``|F_t| <= mu F_n`` is left first, as ``F_n`` goes to zero with ``F_t`` not.)"""
    problem, q0, dq0, phase = scenario("compass-gait", {"initial.dq": [4.0, 4.8]})
    plant = problem.plant

    def normal_force(problem, x, start):
        return floor_force(problem, x)[1]

    lifting = problem.replace(contact=Contact(friction=math.inf))
    r, tol = assert_event_located(lifting, q0, dq0, phase, normal_force, "stance_foot_lifts",
                                  scale=plant.total_mass * plant.g)
    assert abs(floor_force(lifting, r.final_state)[1]) <= tol


def scuff_condition(problem, x, start):
    """Negative where the swing foot is below ``-clearance`` more than ``min_step`` past where it
    lifted off (``start``, the step's first state) and less than ``min_step`` ahead of the stance
    foot."""
    n, plant = problem.n, problem.plant
    x_foot, y_foot = plant.swing_foot_position(x[:n])
    x_lift = plant.swing_foot_position(start[:n])[0]
    d = problem.guard.min_step
    return max(y_foot + problem.contact.clearance, d - (x_foot - x_lift), x_foot - d)


@pytest.mark.parametrize("name, boundary", [("compass-gait", "height"), ("paper-fig4", "lift-off")])
def test_scuffing_is_located_at_the_edge_of_the_forbidden_region(name, boundary):
    """With scuffing failing and a 2 mm clearance: the compass gait's swing foot dips through
    ``-clearance`` behind the stance foot (the walk ends at that height); paper-fig4's starts its
    second step 17.9 mm deep and is still below ``-clearance`` ``min_step`` past its lift-off
    point (the walk ends there)."""
    clearance = 0.002
    problem, q0, dq0, phase = scenario(name, {"contact.scuffing": "fail", "contact.clearance_m": clearance})
    r, tol = assert_event_located(problem, q0, dq0, phase, scuff_condition, "swing_foot_scuffs", scale=1.0)
    plant, n = problem.plant, problem.n
    x_foot, y_foot = plant.swing_foot_position(r.final_state[:n])
    x_lift = plant.swing_foot_position(step_starts(r.trajectory)[len(r.steps)][:n])[0]
    if boundary == "height":
        assert abs(y_foot + clearance) < tol and x_foot - x_lift > problem.guard.min_step
    else:
        assert abs(x_foot - x_lift - problem.guard.min_step) < tol and y_foot < -clearance


def test_speed_limit_is_located_where_a_joint_rate_reaches_it():
    """paper-fig4's first step speeds its stance hip up from 1.30 to 1.48 rad/s: a limit of 1.45
    rad/s ends the walk where ``max |B^T q'|`` reaches it."""
    limit = 1.45
    problem, q0, dq0, phase = scenario("paper-fig4", {"actuator.speed_limit": limit})

    def headroom(problem, x, start):
        return limit - np.abs(joint_rates(problem, x)).max()

    r, tol = assert_event_located(problem, q0, dq0, phase, headroom, "speed_limit_exceeded", scale=limit)
    assert abs(np.abs(joint_rates(problem, r.final_state)).max() - limit) <= tol


def test_unsaturated_torque_limit_is_located_where_a_torque_reaches_it():
    """The paper's PID walker raises its stance-hip torque from 24 to 33 N m early in its first
    step: an unsaturated limit of 30 N m ends the walk where ``max |u|`` reaches it."""
    limit = 30.0
    problem, q0, dq0 = walker("pid-paper")
    limited = problem.replace(limits=ActuatorLimits(torque_limit=limit, saturate=False))

    def headroom(problem, x, start):
        return limit - np.abs(controller_torque(problem, x)).max()

    r, tol = assert_event_located(limited, q0, dq0, "swing", headroom, "torque_limit_exceeded", scale=limit)
    assert abs(np.abs(controller_torque(limited, r.final_state)).max() - limit) <= tol


# -- saturation ---------------------------------------------------------------------------------

def test_saturated_torques_never_exceed_the_limit():
    """grizzle2001 with its torques clipped at 100 N m (its ideal walk needs 141 N m after each
    impact) walks with no sampled torque and no step's peak above the limit, and reaches it."""
    limit = 100.0
    problem, q0, dq0, phase = scenario("grizzle2001", {"simulation.sample_dt": SAMPLE_DT})
    free = walk(problem, q0, dq0, 3, phase)
    assert max(s.peak_torque.max() for s in free.steps) > limit
    clipped = problem.replace(limits=ActuatorLimits(torque_limit=limit, saturate=True))
    r = walk(clipped, q0, dq0, 3, phase)
    assert r.outcome == "completed"
    u = np.abs(r.trajectory.u)
    assert u.max() <= limit and u.max() == limit
    peaks = np.array([s.peak_torque for s in r.steps])
    assert peaks.max() <= limit and peaks.max() == limit
    for x, row in zip(r.trajectory.x[::100], r.trajectory.u[::100]):
        np.testing.assert_allclose(row, controller_torque(clipped, x), rtol=1e-9, atol=1e-9)


def test_unsaturated_torque_limit_ends_the_walk():
    """The same limit without saturation: the walk ends ``torque_limit_exceeded`` where it
    starts, its first torque (141 N m, computed here) already over the limit."""
    limit = 100.0
    problem, q0, dq0, phase = scenario("grizzle2001")
    r = walk(problem.replace(limits=ActuatorLimits(torque_limit=limit, saturate=False)), q0, dq0, 3, phase)
    assert r.outcome == "torque_limit_exceeded"
    assert r.steps_completed == 0 and r.end_time == 0.0
    q, dq, _ = problem.plant.impact(q0, dq0)
    np.testing.assert_allclose(r.final_state[:2 * problem.n], np.r_[q, dq], rtol=0, atol=1e-12)
    assert np.abs(controller_torque(problem, r.final_state)).max() > limit


# -- the realistic profile -----------------------------------------------------------------------

def test_the_realistic_profile_scales_rabbits_actuators_and_fails_on_slips_and_scuffs():
    """For the paper's robot (nominal 6 kg, 1 m legs): torques up to ``100 N m M L / (32 kg 0.8
    m)``, rates up to ``20 rad/s sqrt(0.8 m / L)``, friction 0.6, scuffing failing, and any key
    given explicitly overriding the profile."""
    base = load_scenario("paper-fig4")
    realistic = base.with_overrides({"limits.profile": "realistic"})
    p = realistic.nominal_model().parameters
    M, L = 2 * p["m"] + p["M_H"] + p["M_T"], p["r"]
    assert (M, L) == (6.0, 1.0) and leg_length(realistic.nominal_model()) == L
    limits, contact = realistic.limits(), realistic.contact()
    assert limits.torque_limit == pytest.approx(100.0 * M * L / (32.0 * 0.8), rel=1e-12)
    assert limits.speed_limit == pytest.approx(20.0 * math.sqrt(0.8 / L), rel=1e-12)
    assert limits.saturate is True
    assert contact.friction == 0.6 and contact.scuffing == "fail" and contact.clearance > 0
    problem = realistic.problem()
    assert problem.limits == limits and problem.contact == contact
    ideal_limits, ideal_contact = base.limits(), base.contact()
    assert ideal_limits == ActuatorLimits(None, True, None) and ideal_contact == Contact(None, "ignore", 0.0)
    explicit = realistic.with_overrides({"actuator.torque_limit": 50.0, "contact.friction": 0.9,
                                         "contact.scuffing": "ignore"})
    assert explicit.limits().torque_limit == 50.0 and explicit.limits().speed_limit == limits.speed_limit
    assert explicit.contact() == Contact(0.9, "ignore", contact.clearance)
