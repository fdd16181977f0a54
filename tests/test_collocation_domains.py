"""Gait design by collocation across several domains (``[[domain]]`` in a design file): a step
cut where the phase reaches each domain's exit, each domain with outputs of its own.

* The passive compass gait over two domains (no outputs: the same dynamics in both) is the orbit
  found by shooting, as over one (1e-6 asked; Radau of order 7 on 21 intervals, measured 7e-12 s
  in step time and 5e-11 in the state).
* RABBIT over two domains, each with its own Bezier curves (of the same degree, joined with
  their slopes at the exit): the one-domain optimum is a feasible point of the two-domain
  program (its curve cut at the exit is two curves of the same degree), so the two-domain optimum
  costs no more (asked within 1e-6 relative, the two discretizations' difference being about
  1e-7; measured: 585.05 against 663.80, 12% less); the scenario it writes walks the
  collocation's orbit (1e-6 asked, as over one domain; measured 1.6e-8 s in step time, 2.3e-8 in
  the state).
"""

import json
import tomllib
from importlib import resources

import numpy as np
import pytest
import tomli_w

from hybridgait import load_scenario
from hybridgait.analysis import find_orbit
from hybridgait.cli import main
from hybridgait.design.collocation.design import collocate
from hybridgait.design.spec import load_design
from hybridgait.scenarios import Scenario
from hybridgait.simulate import simulate

SPLIT = [{"name": "early_swing", "exit": "phase", "exit_deg": -5.0}, {"name": "late_swing", "exit": "step_end"}]


def design_file(tmp_path, name, **changes):
    """A built-in design file with ``changes`` (top-level tables and keys of ``[design]``)."""
    data = tomllib.loads((resources.files("hybridgait.design") / f"{name}.toml").read_text())
    data["design"].update(changes.pop("design", {}))
    data.update(changes)
    path = tmp_path / f"{name}-domains.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_the_passive_compass_gait_over_two_domains_is_the_orbit_found_by_shooting(tmp_path, capsys):
    assert main(["design", str(design_file(tmp_path, "compass-gait-passive", domain=SPLIT)), "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["collocation"]
    orbit = find_orbit(load_scenario("compass-gait"))
    assert abs(c["step_time"] - orbit.step_time) <= 1e-6
    assert np.abs(np.array(c["pre_impact"]["q"]) - orbit.pre_q).max() <= 1e-6
    assert np.abs(np.array(c["pre_impact"]["dq"]) - orbit.pre_dq).max() <= 1e-6


def test_rabbit_over_two_domains_costs_no_more_than_over_one_and_walks_its_design(tmp_path):
    one = collocate(load_design("rabbit-walk", method="collocation"))
    spec = load_design(design_file(tmp_path, "rabbit-walk", domain=SPLIT, design={"method": "collocation"}))
    two = collocate(spec)
    assert one.converged and two.converged
    assert two.cost <= one.cost * (1 + 1e-6)
    first, late = two.domain_outputs
    assert first.theta_minus == late.theta_plus == pytest.approx(np.radians(-5.0), abs=1e-15)
    scenario = Scenario(spec.designed(two), spec.scenario.source)
    walk = simulate(scenario, steps=3, trajectory=False)
    c = two.collocation
    assert walk.outcome == "completed"
    assert [name for name, *_ in walk.steps[-1].domains] == ["early_swing", "late_swing"]
    last = walk.steps[-1]
    assert abs(last.step_time - c.step_time) <= 1e-6
    assert np.abs(np.concatenate((last.pre_q, last.pre_dq)) - c.x[-1]).max() <= 1e-6
    orbit = find_orbit(scenario)
    assert orbit.converged and orbit.stable and orbit.hzd is None      # two curves: no one-curve zero dynamics


@pytest.mark.parametrize("changes, message", [
    ({"domain": [{"name": "ds", "exit": "stance_lifts", "holds": ["swing foot"], "controlled": [0, 1, 2]},
                 {"name": "ss", "exit": "step_end"}],
      "design": {"method": "collocation"}}, "not one holding the swing foot (double support)"),
    ({"domain": SPLIT, "design": {"method": "collocation", "scheme": "hermite-simpson"}}, "needs \"radau\""),
    ({"domain": SPLIT, "design": {"method": "zero-dynamics"}}, "designs one domain"),
    ({"domain": [SPLIT[0], {**SPLIT[1], "outputs": {"theta_minus_deg": 10.0}}], "design": {"method": "collocation"}},
     "its outputs are designed"),
])
def test_domains_collocation_cannot_design_are_refused_in_one_line(tmp_path, capsys, changes, message):
    assert main(["design", str(design_file(tmp_path, "rabbit-walk", **changes))]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
