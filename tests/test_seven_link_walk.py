"""The built-in seven-link gait (``seven-link-walk``): designed by collocation, walked by the
simulator, heel to toe.

Independent checks: the collocation (IPOPT on the traced kernels, ``design.collocation``) wrote
the scenario's pre-impact state; the simulator (the compiled walk, another integrator) walks from
it. Each step of the walk ends where the collocation's began, to the collocation's own error (its
24 Radau intervals meet RABBIT's zero-dynamics orbit to 2e-8 s in step time; the walk's rtol is
1e-9): asked 1e-5 in the state, 1e-6 s in the step time (measured: 2e-7, 7e-8 s). The floor's
bounds are the walk's own guards, so a walk that completes has met them; the test asks what the
guards do not say: both domains in every step, in order, the heel carrying load until it lifts
(its force at the exit zero to rounding), the centre of pressure inside the foot on the flat foot
(both contacts pushing), and the stance ankle on its designed curve there.
"""

import numpy as np
import pytest

from hybridgait import load_scenario, simulate
from hybridgait.analysis import find_orbit
from hybridgait.design.spec import load_design
from hybridgait.cli import main

STEPS = 20


@pytest.fixture(scope="module")
def walked():
    scenario = load_scenario("seven-link-walk")
    return scenario, simulate(scenario, steps=STEPS)


def test_it_walks_heel_to_toe_on_its_designed_orbit(walked):
    scenario, result = walked
    assert result.outcome == "completed" and len(result.steps) == STEPS
    init = scenario.data["initial"]
    start = np.concatenate((np.radians(init["q_deg"]), init["dq"]))
    for step in result.steps:
        assert [d[0] for d in step.domains] == ["flat_foot", "toe_roll"]
        assert all(d[1] > 0.05 for d in step.domains)
        np.testing.assert_allclose(np.concatenate((step.pre_q, step.pre_dq)), start, rtol=0, atol=1e-5)
        assert abs(step.step_length - 0.61) < 1e-6
        assert abs(step.step_time - 0.61 / 1.2) < 1e-6


def test_on_the_flat_foot_both_contacts_push_and_the_ankle_follows_its_curve(walked):
    scenario, result = walked
    tr = result.trajectory
    weight = scenario.plant_model().total_mass * scenario.plant_model().g
    for step in result.steps:
        (_, _, _, toe, heel), (_, _, _, toe_on_its_own, _) = step.domains     # least normal forces
        assert heel >= -1e-9 * weight                                    # the heel: zero only as it lifts
        assert toe > 0.1 * weight and toe_on_its_own > 0.1 * weight
        assert step.max_friction_ratio <= 0.6                            # the whole foot's cone
    inside = tr.domain == 0
    outputs = scenario.domain_outputs()[0]
    (curve,) = scenario.data[""]["domain"][0]["torque_curves"]
    s = (tr.q[inside] @ outputs.phase - outputs.theta_plus) / (outputs.theta_minus - outputs.theta_plus)
    a = np.asarray(curve["bezier_nm"])
    bernstein = np.stack([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s ** 2 * (1 - s), s ** 3], axis=1)
    np.testing.assert_allclose(tr.u[inside, curve["motor"]], bernstein @ a, rtol=0, atol=1e-9 * np.abs(a).max())


def test_its_orbit_is_stable():
    orbit = find_orbit("seven-link-walk")
    assert orbit.converged and orbit.stable
    assert abs(orbit.step_time - 0.61 / 1.2) < 1e-6
    assert np.max(np.abs(orbit.multipliers)) < 0.9


@pytest.mark.slow
def test_the_built_in_gait_is_what_its_design_writes(tmp_path):
    """``hybridgait design seven-link-walk`` converges to the built-in scenario's gait: the same
    outputs and ankle curve to IPOPT's tolerance on another machine (its iterates round
    differently; asked 1e-6 rad and 1e-4 N m, a converged design's tolerance being 1e-10)."""
    out = tmp_path / "design"
    assert main(["design", "seven-link-walk", "--out", str(out)]) == 0
    built, written = load_scenario("seven-link-walk").data, load_scenario(str(out / "seven-link-walk.toml")).data
    np.testing.assert_allclose(written["outputs"]["alpha_deg"], built["outputs"]["alpha_deg"], rtol=0,
                               atol=np.degrees(1e-6))
    for mine, theirs in zip(written[""]["domain"], built[""]["domain"]):
        if theirs["torque_curves"]:
            np.testing.assert_allclose(mine["torque_curves"][0]["bezier_nm"], theirs["torque_curves"][0]["bezier_nm"],
                                       rtol=0, atol=1e-4)
    assert load_design("seven-link-walk").settings["step_length_m"] == 0.61
