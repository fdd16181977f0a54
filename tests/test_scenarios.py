"""Scenario files: every built-in one loads and builds; bad input is refused with a message
that names the key."""

import pytest

from hybridgait import load_scenario
from hybridgait.scenarios import ScenarioError, builtin_names


DEG = 3.141592653589793 / 180

# coordinates and torques of each built-in scenario's robot
SIZES = {"compass-gait": (2, 0), "rabbit-walk": (5, 4), "rimless-wheel": (1, 0), "seven-link-walk": (7, 6)}


def test_builtin_scenarios_are_the_papers_figures_the_baseline_and_the_book():
    assert set(builtin_names()) >= {"paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5", "paper-fig6",
                                    "grizzle2001", "book-three-link", "compass-gait"}


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_scenario_builds(name):
    setup = load_scenario(name).build()
    n, m = SIZES.get(name, (3, 2))
    assert setup.steps >= 20
    assert setup.plant.n == n and setup.plant.m == m
    assert setup.q0.shape == setup.dq0.shape == (n,)
    assert setup.problem.plant is setup.plant and setup.controller.nominal.n == n
    # a controlled walker has one output per actuated degree of freedom; the passive one none
    assert setup.controller.outputs.p == (n - 1 if m else 0)
    assert len(setup.controller.outputs.labels()) == setup.controller.outputs.p


def test_compass_gait_is_passive_on_its_slope():
    setup = load_scenario("compass-gait").build()
    assert setup.plant.name == "compass-gait" and setup.plant.slope == pytest.approx(-3.0 * DEG)
    assert setup.plant.parameters == {"m": 5.0, "m_H": 10.0, "l": 1.0, "b": 0.5}
    assert setup.controller.kind == "passive" and setup.phase == "pre-impact"
    assert setup.plant.input_matrix().shape == (2, 0)


def test_override_changes_plant_not_controller():
    sc = load_scenario("paper-fig4").with_overrides({"terrain.slope_deg": 20.0, "plant.scale.m": 1.5})
    setup = sc.build()
    assert setup.plant.slope == pytest.approx(20.0 * DEG)
    assert setup.plant.parameters["m"] == pytest.approx(1.5)
    assert setup.plant.parameters["M_T"] == pytest.approx(4.5)                 # paper-fig4's robot
    assert setup.controller.nominal.parameters["m"] == pytest.approx(1.0)
    assert setup.controller.nominal.slope == pytest.approx(25.0 * DEG)
    assert setup.plant.masses[0] == pytest.approx(1.5) and setup.controller.nominal.masses[0] == pytest.approx(1.0)


@pytest.mark.parametrize("overrides, words", [
    ({"plant.slope_dg": 3.0}, ["plant.slope_dg", "unknown"]),
    ({"robot.m": -1.0}, ["leg", "robot.m = -1", "must not be negative"]),
    ({"robot.M_X": 1.0}, ["robot.M_X", "M_T"]),
    ({"controller.torso_ref_deg": 100.0}, ["controller.torso_ref_deg", "outputs.torso_ref_deg"]),
    ({"robot.m": "heavy"}, ["robot.m", "number"]),
    ({"controller.kind": "lqr"}, ["controller.kind", "geometric-pid"]),
    ({"contact.friction": -0.2}, ["contact.friction", "negative"]),
    ({"impact.friction": 0.5}, ["impact.friction", "contact.friction"]),
    ({"controller.torque_limit": 5.0}, ["controller.torque_limit", "actuator.torque_limit"]),
    ({"contact.scuffing": "warn"}, ["contact.scuffing", "fail"]),
    ({"limits.profile": "real"}, ["limits.profile", "realistic"]),
    ({"terrain.slope_deg": 0.4363 * 1000}, ["terrain.slope_deg", "degrees"]),
    ({"initial.q_deg": [14.0, -10.0, 110.0]}, ["swing foot", "below the surface"]),
    ({"initial.q_deg": [16.0, -16.0, 110.0]}, ["initial.q_deg", "switching"]),
])
def test_bad_input_names_the_problem(overrides, words):
    with pytest.raises(ScenarioError) as err:
        load_scenario("paper-fig4").with_overrides(overrides).build()
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize("overrides, words", [
    ({"robot.M_T": 2.0}, ["robot.M_T", "compass-gait", "m_H"]),
    ({"plant.scale.M_T": 2.0}, ["plant.scale.M_T", "m_H"]),
    ({"initial.q_deg": [15.0, -15.0, 100.0]}, ["initial.q_deg", "2 values", "stance leg, swing leg"]),
    ({"initial.dq": [1.0]}, ["initial.dq", "2 values"]),
    ({"robot.m_H": 0.0, "robot.m": 0.0}, ["mass matrix", "singular"]),
])
def test_bad_input_for_the_compass_gait_names_its_parameters(overrides, words):
    with pytest.raises(ScenarioError) as err:
        load_scenario("compass-gait").with_overrides(overrides).build()
    for word in words:
        assert word in str(err.value)


def test_unknown_scenario_lists_the_builtin_ones():
    with pytest.raises(ScenarioError, match="paper-fig2"):
        load_scenario("paper-fig9")


def test_unknown_section_in_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('name = "x"\n[robott]\nm = 1\n[initial]\nq_deg = [-15.0, 15.0, 105.0]\ndq = [1.0, -1.0, 0.0]\n')
    with pytest.raises(ScenarioError, match=r"\[robott\]"):
        load_scenario(path)


def test_the_limits_label_names_the_profile_and_each_key_set_apart_from_it():
    s = load_scenario("paper-fig4")
    assert s.limits_label() == "ideal"
    assert s.with_overrides({"limits.profile": "realistic"}).limits_label() == "realistic"
    mixed = s.with_overrides({"limits.profile": "realistic", "contact.friction": 0.8, "actuator.torque_limit": "none"})
    assert mixed.limits_label() == "realistic, contact.friction = 0.8, actuator.torque_limit = None"
    assert mixed.contact().friction == 0.8 and mixed.limits().torque_limit is None
    assert mixed.limits().speed_limit == s.with_overrides({"limits.profile": "realistic"}).limits().speed_limit
    assert s.with_overrides({"contact.friction": float("inf")}).contact().friction == float("inf")


def test_a_pre_impact_start_on_a_switching_guard_is_the_guards_to_accept():
    """A switching guard impacts wherever the swing foot is (the Fig. 2 gait does so 0.1 mm
    above the surface, every step): its pre-impact start is not refused for the foot's height,
    while under a foot-contact guard the swing that follows may not start below the surface."""
    base = load_scenario("paper-fig2").with_overrides({"initial.q_deg": [15.0, -15.1, 100.0]})
    setup = base.build()
    assert setup.problem.plant.swing_foot_position(setup.q0)[1] > 4e-4      # the foot 0.45 mm up
    with pytest.raises(ScenarioError, match="0.45 mm below the surface after the initial impact"):
        base.with_overrides({"gait.guard": "foot"}).build()


def test_an_override_may_set_one_entry_of_a_list():
    """``--set outputs.alpha_deg[1][2]=...`` (as ``tune`` indexes its keys): that entry, no other."""
    base = load_scenario("paper-robot-walk")
    alpha = base["outputs.alpha_deg"]
    moved = base.with_overrides({"outputs.alpha_deg[1][2]": alpha[1][2] + 1.0})["outputs.alpha_deg"]
    assert moved[1][2] == alpha[1][2] + 1.0
    assert [row for k, row in enumerate(moved) if k != 1] == [row for k, row in enumerate(alpha) if k != 1]
    assert base["outputs.alpha_deg"] == alpha                     # the base scenario is unchanged
    with pytest.raises(ScenarioError, match=r"has no entry \[1\]\[99\]"):
        base.with_overrides({"outputs.alpha_deg[1][99]": 1.0})
    with pytest.raises(ScenarioError, match=r"alpha_deg\[1\]\[2\]: must be finite"):
        base.with_overrides({"outputs.alpha_deg[1][2]": float("nan")})
