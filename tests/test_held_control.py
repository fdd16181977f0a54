"""The controller in double support: regularized through the held contact, it gives the outputs
it controls their law's acceleration exactly, with the least torque.

Two independent checks, on walkers whose controller's model is the plant (matched): the outputs
along the walk against the closed-form solution of their law (input-output PD, ``y'' = -K_p y -
K_d y'``, critically damped, both poles at ``-a``: ``y = (y0 + (y0' + a y0) t) e^{-a t}``), and the torques
against the least-norm solution that NumPy's pseudo-inverse gives from the plant's own held
dynamics (``PlanarBiped.held_acceleration``, affine in ``u``, checked against sympy in
``test_double_support``).

Error budget: the walk at rtol 1e-10 follows its flow to about 1e-9 in the state; compared to 1e-7
rad in the outputs. The pseudo-inverse and the kernel round differently, by about eps times the
held system's condition number (1e2-1e4 here); compared to 1e-8 of the largest torque.
"""

import tomllib

import numpy as np
import pytest

from hybridgait import Scenario, load_scenario, simulate
from hybridgait.scenarios.schema import ScenarioError
from hybridgait.sim import walk
from hybridgait.sim.domains import output_errors

def _ds(controlled):
    return [{"name": "double_support", "exit": "stance_lifts", "holds": ["swing foot"], "controlled": controlled},
            {"name": "single_support", "exit": "step_end"}]


SETTINGS = {"simulation.sample_dt": 0.002, "simulation.rtol": 1e-10, "simulation.atol": 1e-11,
            "simulation.max_step_time": 1.0}


def _three_link():
    """The paper's robot on level ground, both feet down 0.52 m apart, at rest but for the torso,
    upright by its reference, which leans 2 deg ahead of it and moves back: it controls the torso
    only (its legs are a rigid triangle); poles at -10/s."""
    scenario = load_scenario("paper-fig4").with_overrides(
        {"domain": _ds([0]), "controller.kind": "io-linearization", "controller.kp": 100.0, "controller.kd": 20.0,
         "plant.scale.M_T": 1.0, "terrain.slope_deg": 0.0, "controller.slope_deg": 0.0, "outputs.torso_ref_deg": 0.0,
         **SETTINGS})
    return scenario.build().problem, np.radians([15.0, -15.0, 2.0]), np.array([0.0, 0.0, -0.3]), [0]


def _rabbit():
    """RABBIT in its gait's posture at the impact (both feet on the ground, on its outputs), set
    moving inside the held chain's motions: it controls three of its four outputs (its own gains,
    poles at -20/s)."""
    scenario = load_scenario("rabbit-walk").with_overrides({"domain": _ds([0, 1, 3]), "limits.profile": "ideal",
                                                            **SETTINGS})
    problem = scenario.build().problem
    q0, dq0 = scenario.initial_state(problem)
    q = walk(problem.replace(domains=None), q0, dq0, 1).steps[0].pre_q
    J = np.column_stack([problem.plant.contact_velocity("swing foot", q, e) for e in np.eye(problem.n)])
    free = np.linalg.svd(J)[2][2:]                       # rates that keep the held foot at rest
    return problem, q, free.T @ np.full(free.shape[0], 0.1), [0, 1, 3]


FLAT_FOOT = np.degrees(np.arctan2(-0.076, 0.039))    # the seven-link walker's foot angle, flat (its file)
SEVEN_LINK = f"""
name = "seven-link-stand"
[robot]
name = "seven-link"
[controller]
kind = "io-linearization"
kp = 25.0
kd = 10.0
[outputs]             # hips, knees, ankles (the robot file's H0): standing on the stance leg, the other lifted
kind = "constant"
values_deg = [0.0, -15.0, 0.0, -45.0, {-FLAT_FOOT}, {-FLAT_FOOT}]
[[domain]]
name = "toe_down"
exit = "touches"
[[domain]]
name = "flat_foot"
holds = ["stance heel"]
exit = "held_lifts"
[[domain]]
name = "toe_roll"
exit = "step_end"
[initial]             # the stance foot flat, the joints up to 1 deg off their references, moving
q_deg = [{FLAT_FOOT}, 0.5, 1.0, 16.0, 61.0, {FLAT_FOOT + 60.0}, 1.0]
dq = [0.0, 0.03, -0.03, 0.05, 0.0, -0.05, 0.02]
[simulation]
sample_dt = 0.002
rtol = 1e-10
atol = 1e-11
max_step_time = 1.0
"""


def _seven_link():
    """The seven-link walker standing on its stance foot held flat (its toe pinned, its heel held by
    its normal force alone: six degrees of freedom, six motors), the other leg lifted, its joints
    off their references and moving: it controls all six outputs (poles at -5/s: standing, the
    ankle's torque must keep the centre of pressure under the foot)."""
    setup = Scenario(tomllib.loads(SEVEN_LINK), "stand").build()
    return setup.problem, setup.q0, setup.dq0, list(range(6))


CASES = {"three-link": _three_link, "rabbit": _rabbit, "seven-link": _seven_link}


def _held_part(case):
    problem, q, dq, rows = CASES[case]()
    held = next(k for k, d in enumerate(problem.domains) if d.holds)
    result = walk(problem, q, dq, 1, domain=problem.domains[held].name)
    tr = result.trajectory
    inside = np.flatnonzero(tr.domain == held)
    assert inside.size > 40, f"{case}: {inside.size} samples in double support"
    return problem, tr, inside, rows


@pytest.mark.parametrize("case", CASES)
def test_in_double_support_the_controlled_outputs_follow_their_law_exactly(case):
    problem, tr, inside, rows = _held_part(case)
    controller = problem.controller
    a = controller.kd / 2.0
    assert controller.kp == a * a
    y, dy = controller.outputs.along(tr.q[inside], tr.dq[inside])[:2]
    t = tr.t[inside] - tr.t[inside[0]]
    for i in rows:
        y0, dy0 = y[0, i], dy[0, i]
        exact = (y0 + (dy0 + a * y0) * t) * np.exp(-a * t)
        np.testing.assert_allclose(y[:, i], exact, rtol=0, atol=1e-7, err_msg=f"{case}: output {i}")
    assert np.max(np.abs(y[0, rows])) + np.max(np.abs(dy[0, rows])) > 0.05        # a transient to follow


@pytest.mark.parametrize("case", CASES)
def test_in_double_support_the_torques_are_the_least_that_give_the_controlled_outputs_their_law(case):
    problem, tr, inside, rows = _held_part(case)
    plant, controller, m = problem.plant, problem.controller, problem.plant.m
    for k in inside[::10]:
        q, dq = tr.q[k], tr.dq[k]
        _, _, Jy, bias = controller.outputs.evaluate(q, dq)
        v, _ = controller.desired_acceleration(q, dq)
        held = next(d.holds[0] for d in problem.domains if d.holds)
        ddq0 = plant.held_acceleration(q, dq, np.zeros(m), held)[0]
        A = np.column_stack([Jy @ (plant.held_acceleration(q, dq, e, held)[0] - ddq0) for e in np.eye(m)])
        least = np.linalg.pinv(A[rows]) @ (v[rows] - bias[rows] - Jy[rows] @ ddq0)
        np.testing.assert_allclose(tr.u[k], least, rtol=0, atol=1e-8 * (1.0 + np.max(np.abs(least))))


@pytest.mark.parametrize("domain, message", [
    ({"controlled": None}, "1 degree of freedom, so its controller zeroes at most 1 of its 2 outputs"),
    ({"controlled": [2]}, "by their row, 0 to 1"),
    ({"controlled": [0, 0]}, "each once"),
])
def test_a_held_domain_that_controls_what_it_cannot_is_refused(domain, message):
    ds = {**_ds(None)[0], **domain}
    if ds["controlled"] is None:
        del ds["controlled"]
    with pytest.raises(ScenarioError, match=message):
        load_scenario("paper-fig4").with_overrides({"domain": [ds, _ds(None)[1]]}).build()


def test_only_a_held_domain_controls_some_of_its_outputs():
    with pytest.raises(ScenarioError, match="only a domain that holds a contact"):
        load_scenario("paper-fig4").with_overrides(
            {"domain": [{"name": "a", "exit": "phase", "exit_deg": 0.0, "controlled": [0]},
                        {"name": "b", "exit": "step_end"}]}).build()


def test_a_walk_starts_in_the_domain_its_scenario_names():
    text = SEVEN_LINK.replace("[initial]", '[initial]\ndomain = "flat_foot"')
    result = simulate(Scenario(tomllib.loads(text), "stand"), steps=1)
    assert result.trajectory.domain[0] == 1 and np.all(result.trajectory.domain == 1)
    with pytest.raises(ScenarioError, match="initial.domain: no domain 'flat'; the step's: toe_down, flat_foot"):
        Scenario(tomllib.loads(text.replace('domain = "flat_foot"', 'domain = "flat"')), "stand").build()


def test_an_output_a_held_domain_does_not_control_is_not_drawn_there():
    problem, tr, inside, rows = _held_part("rabbit")
    outputs = tuple(problem.controller.outputs if d.outputs is None else d.outputs for d in problem.domains)
    y = output_errors(tr, outputs, tuple(d.controlled for d in problem.domains))
    others = np.setdiff1d(np.arange(tr.t.size), inside)         # (RABBIT stays in double support)
    assert np.isnan(y[inside, 2]).all() and np.isfinite(y[inside][:, rows]).all()
    assert np.isfinite(y[others]).all() and np.isfinite(output_errors(tr, outputs)).all()


#: the stance ankle's torque a Bezier curve of the phase, N m (a feedforward the test sets)
ANKLE_CURVE = (20.0, -15.0, 35.0, 5.0)


def _seven_link_ankle_curve():
    """``_seven_link``'s stance on a flat foot with its outputs constant Bezier curves of the
    virtual leg's angle over -20..20 deg, the stance ankle (motor 4) following ``ANKLE_CURVE``
    and the five other motors zeroing the other five outputs."""
    data = tomllib.loads(SEVEN_LINK)
    values = data["outputs"].pop("values_deg")
    data["outputs"].update(kind="bezier", alpha_deg=[[v] * 4 for v in values], theta_plus_deg=-20.0,
                           theta_minus_deg=20.0)
    flat = data["domain"][1]
    flat.update(controlled=[0, 1, 2, 3, 5], torque_curves=[{"motor": 4, "bezier_nm": list(ANKLE_CURVE)}])
    setup = Scenario(data, "stand").build()
    return setup.problem, setup.q0, setup.dq0, [0, 1, 2, 3, 5]


def test_a_motor_on_its_torque_curve_leaves_the_others_the_controlled_outputs():
    """On the flat foot the stance ankle's torque is its curve at the outputs' phase, the five
    other outputs follow their law exactly (as above) and the five other torques are the only ones
    that give them it, from the plant's held dynamics (``PlanarBiped.held_acceleration``) with the
    ankle's torque given. Budgets as above."""
    problem, q0, dq0, rows = _seven_link_ankle_curve()
    held = next(k for k, d in enumerate(problem.domains) if d.holds)
    tr = walk(problem, q0, dq0, 1, domain=problem.domains[held].name).trajectory
    inside = np.flatnonzero(tr.domain == held)
    assert inside.size > 40
    plant, controller, m = problem.plant, problem.controller, problem.plant.m
    outputs = controller.outputs
    s = (tr.q[inside] @ outputs.phase - outputs.theta_plus) / (outputs.theta_minus - outputs.theta_plus)
    curve = sum(a * np.array([1, 3, 3, 1])[j] * s ** j * (1 - s) ** (3 - j) for j, a in enumerate(ANKLE_CURVE))
    np.testing.assert_allclose(tr.u[inside, 4], curve, rtol=0, atol=1e-9 * np.max(np.abs(ANKLE_CURVE)))
    assert np.ptp(s) > 0.05                          # the phase moves: the curve is more than a constant
    a = controller.kd / 2.0
    y, dy = outputs.along(tr.q[inside], tr.dq[inside])[:2]
    t = tr.t[inside] - tr.t[inside[0]]
    for i in rows:
        exact = (y[0, i] + (dy[0, i] + a * y[0, i]) * t) * np.exp(-a * t)
        np.testing.assert_allclose(y[:, i], exact, rtol=0, atol=1e-7, err_msg=f"output {i}")
    free = [k for k in range(m) if k != 4]
    for k in inside[::10]:
        q, dq = tr.q[k], tr.dq[k]
        _, _, Jy, bias = outputs.evaluate(q, dq)
        v, _ = controller.desired_acceleration(q, dq)
        ddq0 = plant.held_acceleration(q, dq, np.zeros(m), "stance heel")[0]
        A = np.column_stack([Jy @ (plant.held_acceleration(q, dq, e, "stance heel")[0] - ddq0) for e in np.eye(m)])
        want = np.linalg.solve(A[np.ix_(rows, free)], v[rows] - bias[rows] - Jy[rows] @ ddq0 - A[rows, 4] * tr.u[k, 4])
        np.testing.assert_allclose(tr.u[k, free], want, rtol=0, atol=1e-8 * (1.0 + np.max(np.abs(want))))


@pytest.mark.parametrize("change, message", [
    ({"controlled": [0, 1, 2, 3, 4, 5]}, "1 of its 6 motors follow torque curves, so the others zero at most 5"),
    ({"torque_curves": [{"motor": 6, "bezier_nm": [1.0]}]}, r"each names a motor \(from 0 to 5\) once"),
    ({"torque_curves": [{"motor": 4, "bezier_nm": [1.0]}, {"motor": 4, "bezier_nm": [2.0]}]}, "once"),
    ({"torque_curves": [{"motor": 4, "bezier": [1.0]}]}, "unknown key 'bezier'; known keys: motor, bezier_nm"),
    ({"torque_curves": [{"motor": 4, "bezier_nm": []}]}, "at least one control point"),
])
def test_a_torque_curve_that_cannot_be_followed_is_refused(change, message):
    data = tomllib.loads(SEVEN_LINK)
    data["domain"][1].update({"controlled": [0, 1, 2, 3, 5], "torque_curves": [{"motor": 4, "bezier_nm": [1.0]}],
                              **change})
    values = data["outputs"].pop("values_deg")
    data["outputs"].update(kind="bezier", alpha_deg=[[v] * 4 for v in values], theta_plus_deg=-20.0,
                           theta_minus_deg=20.0)
    with pytest.raises(ScenarioError, match=message):
        Scenario(data, "stand").build()


def test_a_torque_curve_needs_a_held_contact_and_bezier_outputs():
    data = tomllib.loads(SEVEN_LINK)
    data["domain"][1].update(controlled=[0, 1, 2, 3, 5], torque_curves=[{"motor": 4, "bezier_nm": [1.0]}])
    with pytest.raises(ScenarioError, match="a curve runs in the phase of Bezier outputs; these are constant"):
        Scenario(data, "stand").build()
    data["domain"][0]["torque_curves"] = data["domain"][1].pop("torque_curves")
    with pytest.raises(ScenarioError, match="only a domain that holds a contact has motors that follow"):
        Scenario(data, "stand").build()
