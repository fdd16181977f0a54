"""Scenario files: every built-in one loads and builds; bad input is refused with a message
that names the key."""

import pytest

from hybridgait import load_scenario
from hybridgait.scenarios import ScenarioError, builtin_names


def test_builtin_scenarios_are_the_papers_figures_and_the_baseline():
    assert set(builtin_names()) >= {"paper-fig2", "paper-fig3", "paper-fig4", "paper-fig5", "paper-fig6",
                                    "grizzle2001"}


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_scenario_builds(name):
    setup = load_scenario(name).build()
    assert setup.steps >= 20
    assert setup.plant.n == 3


def test_override_changes_plant_not_controller():
    sc = load_scenario("paper-fig4").with_overrides({"plant.slope_deg": 20.0, "plant.scale.m": 1.5})
    setup = sc.build()
    assert setup.plant.slope == pytest.approx(20.0 * 3.141592653589793 / 180)
    assert setup.plant.m == pytest.approx(1.5)
    assert setup.controller.nominal.m == pytest.approx(1.0)
    assert setup.controller.nominal.slope == pytest.approx(25.0 * 3.141592653589793 / 180)


@pytest.mark.parametrize("overrides, words", [
    ({"plant.slope_dg": 3.0}, ["plant.slope_dg", "unknown"]),
    ({"robot.m": -1.0}, ["robot.m", "positive"]),
    ({"robot.m": "heavy"}, ["robot.m", "number"]),
    ({"controller.kind": "lqr"}, ["controller.kind", "geometric-pid"]),
    ({"impact.friction": -0.2}, ["impact.friction", "negative"]),
    ({"plant.slope_deg": 0.4363 * 1000}, ["plant.slope_deg", "degrees"]),
    ({"initial.q_deg": [14.0, -10.0, 110.0]}, ["swing foot", "below the surface"]),
    ({"initial.q_deg": [16.0, -16.0, 110.0]}, ["initial.q_deg", "switching"]),
])
def test_bad_input_names_the_problem(overrides, words):
    with pytest.raises(ScenarioError) as err:
        load_scenario("paper-fig4").with_overrides(overrides).build()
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
