"""A step as a cycle of domains: splitting the swing changes nothing but the records; a gain
schedule changes the walk, and the return map's Jacobian through the transition (the saltation
matrix of two vector fields) agrees with differences of the map."""

import json
from importlib import resources

import numpy as np
import pytest

from hybridgait import load_scenario
from hybridgait.analysis.fixed_point import jacobian as difference_jacobian
from hybridgait.analysis.orbit import find_orbit
from hybridgait.analysis.return_map import ReturnMap
from hybridgait.cli import main
from hybridgait.scenarios import ScenarioError
from hybridgait.simulate import simulate
from hybridgait.sim.domains import output_errors
from hybridgait.sim.vector_field import vector_field

SPLIT = [{"name": "early_swing", "exit": "phase", "exit_deg": 0.0},
         {"name": "late_swing", "exit": "step_end"}]
TIGHT = {"simulation.rtol": 1e-11, "simulation.atol": 1e-12, "simulation.method": "dopri5"}


def test_a_swing_split_in_two_domains_walks_as_one():
    """Error budget: both walks at rtol = 1e-11; the split restarts the integrator at the phase
    guard (located to 1e-12 s), so they agree to about 1e-10, compared to 1e-8."""
    one = simulate(load_scenario("paper-fig4").with_overrides(TIGHT), steps=10, trajectory=False)
    two = simulate(load_scenario("paper-fig4").with_overrides({**TIGHT, "domain": SPLIT}), steps=10,
                   trajectory=False)
    assert one.outcome == two.outcome == "completed"
    np.testing.assert_allclose(two.steps.step_time, one.steps.step_time, atol=1e-8)
    np.testing.assert_allclose(two.steps.pre_q, one.steps.pre_q, atol=1e-8)
    np.testing.assert_allclose(two.steps.pre_dq, one.steps.pre_dq, atol=1e-8)
    durations = two.steps.durations
    # the walk starts past q1 = 0 (at 11.25 deg): its first step ends in the first domain, whose
    # step guard fires there (the impact), and skips the second
    assert durations[0, 0] == two.steps.step_time[0] and np.isnan(durations[0, 1])
    assert [name for name, *_ in two.steps[0].domains] == ["early_swing"]
    assert np.all(durations[1:] > 0.05)
    np.testing.assert_allclose(durations[1:].sum(axis=1), two.steps.step_time[1:], atol=1e-12)
    visited = two.steps[3].domains
    assert [(name, exit) for name, _, exit, *_ in visited] == [("early_swing", "early_swing_to_late_swing"),
                                                         ("late_swing", "touchdown")]


def test_the_json_lists_the_domains_of_each_step(capsys, tmp_path):
    path = tmp_path / "split.toml"
    path.write_text(resources.files("hybridgait.scenarios").joinpath("paper-fig4.toml").read_text()
                    + '\n[[domain]]\nname = "early_swing"\nexit = "phase"\nexit_deg = 0.0\n'
                    '\n[[domain]]\nname = "late_swing"\nexit = "step_end"\n')
    assert main(["simulate", str(path), "--json", "--steps", "2"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    assert [d["name"] for d in steps[1]["domains"]] == ["early_swing", "late_swing"]
    assert abs(sum(d["duration"] for d in steps[1]["domains"]) - steps[1]["step_time"]) < 1e-12
    least = [d["min_normal_force"] for d in steps[1]["domains"]]
    assert min(f["stance"] for f in least) == steps[1]["stance_force"]["min_normal"]     # the step's least
    assert all(f["held"] is None for f in least)                                         # no foot held


def test_an_orbit_across_two_domains_has_the_one_domain_multipliers():
    one = find_orbit(load_scenario("paper-fig4"))
    two = find_orbit(load_scenario("paper-fig4").with_overrides({"domain": SPLIT}))
    assert one.converged and two.converged and two.jacobian == "variational"
    np.testing.assert_allclose(np.sort_complex(two.multipliers), np.sort_complex(one.multipliers), atol=1e-7)


def test_a_gain_schedule_s_saltation_matches_differences_of_the_return_map():
    """Late in the swing the derivative gain halves, so the vector field jumps at the phase guard
    and the saltation matrix there is not the identity. Error budget: the variational Jacobian is
    good to about 1e-9; central differences of P at h = 1e-5 with the map integrated at
    rtol = 1e-11 to about 1e-6 (truncation h^2 and 1e-11 / h); compared to 1e-5 (measured: 6e-8;
    with the identity for the saltation, 8e-3)."""
    scheduled = [dict(SPLIT[0]), {**SPLIT[1], "gains": {"kd": 600.0}}]
    scenario = load_scenario("paper-fig4").with_overrides({"domain": scheduled})
    plain = simulate("paper-fig4", steps=5, trajectory=False)
    walk = simulate(scenario, steps=5, trajectory=False)
    assert np.max(np.abs(walk.steps.step_time - plain.steps.step_time)) > 1e-6, "the gains act"
    setup = scenario.build()
    P = ReturnMap(setup.problem)
    last = walk.steps[-1]
    x = P.to_section(last.pre_q, last.pre_dq, last.pre_z)
    exact = P.jacobian(x)
    differences = difference_jacobian(P, x, 1e-5)
    np.testing.assert_allclose(exact, differences, atol=1e-5)


def test_a_domain_s_own_outputs_drive_the_controller_in_it():
    """The late swing tracks another torso angle: its vector field is that of a walker whose
    ``[outputs]`` are the late swing's, the early swing's that of the scenario's (to rounding)."""
    late = {**SPLIT[1], "outputs": {"torso_ref_deg": 100.0}}
    split = load_scenario("paper-fig4").with_overrides({"domain": [SPLIT[0], late]}).build().problem
    plain = load_scenario("paper-fig4").build().problem
    other = load_scenario("paper-fig4").with_overrides({"outputs.torso_ref_deg": 100.0}).build().problem
    x = np.concatenate((np.radians([5.0, -10.0, 105.0]), [1.2, -1.1, 0.3], [0.01, -0.02]))
    np.testing.assert_allclose(vector_field(split, x, domain=1)[0], vector_field(other, x)[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(vector_field(split, x, domain=0)[0], vector_field(plain, x)[0], rtol=0, atol=1e-12)
    assert np.max(np.abs(vector_field(other, x)[0] - vector_field(plain, x)[0])) > 1.0, "the torso's reference acts"


def test_each_sample_knows_its_domain_and_its_outputs_are_that_domain_s():
    late = {**SPLIT[1], "outputs": {"torso_ref_deg": 100.0}}
    scenario = load_scenario("paper-fig4").with_overrides({"domain": [SPLIT[0], late]})
    tr = simulate(scenario, steps=4).trajectory
    clear = (tr.step >= 1) & (np.abs(tr.q[:, 0]) > 1e-6)    # the first step ends in the first domain (above)
    np.testing.assert_array_equal(tr.domain[clear], tr.q[clear, 0] > 0)        # the exit at q1 = 0
    outputs = scenario.domain_outputs()
    y = output_errors(tr, outputs)
    inside = tr.domain == 1
    np.testing.assert_array_equal(y[inside], outputs[1].along(tr.q[inside], tr.dq[inside])[0])
    np.testing.assert_array_equal(y[~inside], outputs[0].along(tr.q[~inside], tr.dq[~inside])[0])
    assert np.abs(y[inside, 0] - outputs[0].along(tr.q[inside], tr.dq[inside])[0][:, 0]).min() > np.radians(9.9)


@pytest.mark.parametrize("domains, message", [
    ([{"name": "a", "exit": "step_end"}, {"name": "b", "exit": "phase", "exit_deg": 0.0}], "only the last"),
    ([{"name": "a", "exit": "phase"}, {"name": "b", "exit": "step_end"}], "exit_deg: required"),
    ([{"name": "a", "exit": "step_end", "gains": {"K_q": 1.0}}], "has no parameter 'K_q'"),
    ([{"name": "a", "exit": "phase", "exit_deg": 0.0}, {"name": "a", "exit": "step_end"}], "names must differ"),
    ([{"name": "a", "exit": "step_end", "colour": "red"}], "unknown key 'colour'"),
    ([{"name": "a", "exit": "step_end", "outputs": {"torso_ref_deg": 100.0}}], "first domain's outputs are"),
    ([SPLIT[0], {**SPLIT[1], "outputs": {"H0": [[0, 0, 1]]}}], "unknown key 'H0'; a domain may change"),
    ([SPLIT[0], {**SPLIT[1], "outputs": {"torso_ref_deg": 500.0}}],
     r"domain\[1\]\.outputs\.torso_ref_deg: 500 deg is outside"),
    ([SPLIT[0], {**SPLIT[1], "outputs": {"values_deg": [0.0]}}], r"domain\[1\]\.outputs\.values_deg: expected 2"),
])
def test_bad_domains_are_refused_with_the_key_named(domains, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario("paper-fig4").with_overrides({"domain": domains}).build()
