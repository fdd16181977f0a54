"""Gait design on the hybrid zero dynamics (``hybridgait.design``): a designed gait is the gait
the robot then walks, the built-in ``rabbit-walk`` scenario is what ``hybridgait design
rabbit-walk`` writes, infeasible targets name the constraint that binds, bad files are refused."""

import json
import math
from importlib import resources

import numpy as np
import pytest

from hybridgait import simulate
from hybridgait.analysis import find_orbit
from hybridgait.cli import main
from hybridgait.design.solve import solve
from hybridgait.design.spec import load_design
from hybridgait.scenarios import Scenario, ScenarioError, load_scenario

THREE_LINK = """
name = "three-link-design"
[robot]
m = 5.0
M_H = 15.0
M_T = 10.0
l = 0.5
r = 1.0
[controller]
kind = "io-linearization"
kp = 400.0
kd = 40.0
[outputs]
kind = "bezier"
impact_invariant = true
theta_plus_deg = -22.5
theta_minus_deg = 22.5
alpha_deg = [[30.0, 30.0, 30.0, 30.0, 30.0], [0.0, 0.0, 0.0, 0.0, 0.0]]
[gait]
switch_deg = 22.5
[initial]
phase = "pre-impact"
zero_dynamics_dtheta = 1.5
[simulation]
steps = 20
[design]
step_length_m = 0.7
"""


def write(tmp_path, text, name="design.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def three_link(tmp_path_factory):
    spec = load_design(write(tmp_path_factory.mktemp("design"), THREE_LINK))
    design, x0 = spec.problem()
    result = solve(design, x0)
    return spec, result, Scenario(spec.designed(result), spec.scenario.source)


def test_a_designed_three_link_gait_is_the_gait_the_robot_walks(three_link):
    """Grizzle's robot with constant outputs as the first guess (not periodic): the design is a
    period-one gait of the full robot under input-output linearization, with the designed step
    time, step length and pre-impact state (the design integrates on the zero dynamics, the walk
    integrates the five-state closed loop: two independent computations)."""
    spec, result, scenario = three_link
    assert result.converged, result.message
    g = result.gait
    assert g.step_length == pytest.approx(0.7, abs=1e-8)
    orbit = find_orbit(scenario)
    assert orbit.converged and orbit.stable, orbit.message
    assert orbit.step_time == pytest.approx(g.step_time, rel=1e-8)
    np.testing.assert_allclose(orbit.pre_q, g.q[-1], atol=1e-8)
    np.testing.assert_allclose(orbit.pre_dq, g.dq[-1], atol=1e-7)
    walk = simulate(scenario, steps=5, trajectory=False)
    assert walk.walked
    np.testing.assert_allclose(walk.step_times(), g.step_time, rtol=1e-7)


def test_the_designed_gaits_multiplier_is_the_zero_dynamics_delta_squared(three_link):
    """On a gait on Z held by exact input-output linearization, the slow Floquet multiplier is the
    hybrid zero dynamics' ``delta^2`` (an algebraic quantity of the impact); the others die with
    the output error. This checks the variational Jacobian (``analysis.variational``) to 1e-10."""
    for scenario in (three_link[2], load_scenario("rabbit-walk")):
        orbit = find_orbit(scenario)
        mu = np.sort(np.abs(orbit.multipliers))[::-1]
        assert orbit.jacobian == "variational"
        assert abs(mu[0] - orbit.hzd.multiplier) < 1e-10
        assert np.all(mu[1:] < 1e-3)


def test_the_design_respects_its_constraints(three_link):
    _, result, _ = three_link
    assert result.binding[1] <= 1e-6
    g = result.gait
    assert g.multiplier <= 0.9 + 1e-9 and np.all(g.zeta > 0) and g.impulse[1] > 0


def test_a_design_friction_below_the_floors_leaves_a_margin(tmp_path):
    """Grizzle's robot needs a friction ratio of 0.57 for the 0.7 m step at least torque; asked
    to stay within 0.45 it finds another gait that does."""
    spec = load_design(write(tmp_path, THREE_LINK.replace("[design]", "[design]\nfriction = 0.45")))
    design, x0 = spec.problem()
    result = solve(design, x0)
    assert result.converged, result.message
    g = result.gait
    assert np.max(np.abs(g.force[:, 0]) / g.force[:, 1]) <= 0.45 + 1e-6


def _stored_cost():
    """The cost of the built-in ``rabbit-walk`` scenario's gait, on the design's own program."""
    design, _ = load_design("rabbit-walk").problem()
    o = load_scenario("rabbit-walk").data
    x = design.pack(np.radians(o["outputs"]["alpha_deg"]), math.radians(o["outputs"]["theta_minus_deg"]),
                    o["initial"]["zero_dynamics_dtheta"])
    return design.raw_cost(design.gait(x))


@pytest.mark.slow
def test_rabbit_walk_is_what_design_writes(tmp_path, capsys):
    """``hybridgait design rabbit-walk`` writes a gait as good as the built-in scenario's, feasible
    and periodic, and a walk of it that completes its 100 steps under the realistic profile. (Not
    the built-in's digits: SLSQP fixes an optimum only to about the square root of its tolerance
    along its flat directions.)"""
    out = tmp_path / "out"
    assert main(["design", "rabbit-walk", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["converged"] and d["binding"]["violation"] <= 1e-6       # SLSQP's constraint tolerance
    # the cost is fixed to about ftol = 1e-9 (relative, on a cost scaled to 1): asked 1e-6
    assert d["cost"] <= _stored_cost() * (1 + 1e-6)
    assert d["speed"] == pytest.approx(0.75, abs=1e-8) and d["mid_step_clearance"] >= 0.1 - 1e-8
    assert d["peak_torque"] <= 100.0 and d["peak_joint_rate"] <= 20.0 and d["max_friction_ratio"] <= 0.6
    assert d["orbit"]["stable"] and d["orbit"]["jacobian"] == "variational"
    assert d["walk"] == {"outcome": "completed", "steps": 100, "limits": "realistic",
                         "headline": "completed after 100 steps"}
    walk = json.loads((out / "result.json").read_text())
    assert walk["outcome"] == "completed" and len(walk["steps"]) == 100
    for name in ("designed_gait.png", "walk.gif", "steps.csv", "design.json"):
        assert (out / name).stat().st_size > 0


@pytest.mark.slow
def test_an_infeasible_target_names_the_binding_constraint(tmp_path, capsys):
    """Three metres a second within 23 N m: no gait; exit 1 and the constraint that binds."""
    text = THREE_LINK.replace("step_length_m = 0.7", "speed_mps = 3.0") + "[actuator]\ntorque_limit = 23.0\n"
    code = main(["design", str(write(tmp_path, text)), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and not d["converged"]
    assert "binds" in d["message"] and d["binding"]["constraint"] in d["message"]


@pytest.mark.parametrize("change, message", [
    (("[design]", "[design]\nspeed = 1.0"), "unknown key 'design.speed'"),
    (("step_length_m = 0.7", "step_length_m = -0.7"), "design.step_length_m: must be positive"),
    (('kind = "bezier"', 'kind = "polynomial"\ncoefficients = [[0.5], [0.0]]'), "needs [outputs] kind = \"bezier\""),
    (("zero_dynamics_dtheta = 1.5", "q_deg = [22.5, -22.5, 30.0]\ndq = [1.5, -1.5, 0.0]"), "zero_dynamics_dtheta"),
    (("[design]", "[design]\nnodes = 40"), "must be odd"),
    (("[design]", "[contact]\nfriction = 0.6\n[design]\nfriction = 0.8"), "exceeds the floor's 0.6"),
])
def test_a_bad_design_file_is_refused_with_one_line(tmp_path, capsys, change, message):
    code = main(["design", str(write(tmp_path, THREE_LINK.replace(*change)))])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_every_builtin_design_loads():
    from hybridgait.design.spec import builtin_names

    assert {"rabbit-walk", "paper-robot-walk", "compass-gait-passive"} <= set(builtin_names())
    for name in builtin_names():
        spec = load_design(name)
        if spec.passive():          # a passive gait: an initial state, by collocation (test_collocation)
            assert spec.settings["method"] == "collocation"
            continue
        design, x0 = spec.problem()
        assert x0.size == design.size


def test_a_missing_design_file_is_refused(tmp_path, capsys):
    assert main(["design", str(tmp_path / "none.toml")]) == 2
    assert "no built-in design or file named" in capsys.readouterr().err


def test_the_designed_scenario_keeps_the_files_robot(three_link):
    spec, result, _ = three_link
    data = spec.designed(result)
    assert data["robot"]["M_T"] == 10.0 and "design" not in data
    assert data["gait"]["switch_deg"] == pytest.approx(math.degrees(result.outputs.theta_minus))


def test_a_folder_in_use_by_another_design_is_refused_at_once(tmp_path, capsys):
    """Two designs into one folder would mix it: the second is refused, one line naming the first."""
    from locks import hold_lock

    out = tmp_path / "busy"
    out.mkdir()
    holder = hold_lock(out, "design")
    try:
        assert main(["design", "rabbit-walk", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert "in use by another design" in err and f"pid {holder.pid}" in err and len(err.strip().splitlines()) == 1
    finally:
        holder.kill()
        holder.wait()


def test_a_limits_margin_designs_within_a_share_of_the_actuators_limits(tmp_path):
    spec = load_design("seven-link-walk")
    limits, full = spec.limits(), spec.scenario.limits()
    assert spec.settings["limits_margin"] == 0.05
    assert limits.torque_limit == pytest.approx(0.95 * full.torque_limit)
    assert limits.speed_limit == pytest.approx(0.95 * full.speed_limit)
    path = tmp_path / "bad.toml"
    path.write_text((resources.files("hybridgait.design") / "rabbit-walk.toml").read_text()
                    + "limits_margin = 1.0\n")
    with pytest.raises(ScenarioError, match=r"design.limits_margin: a share of the limits in \[0, 1\), got 1"):
        load_design(str(path))
