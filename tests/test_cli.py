"""The command line: JSON shape, exit codes, and clean refusals without tracebacks."""

import json
import subprocess
import sys


def run(*args):
    return subprocess.run([sys.executable, "-m", "hybridgait", *args], capture_output=True, text=True)


def test_simulate_json_shape():
    p = run("simulate", "grizzle2001", "--steps", "3", "--json")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["scenario"] == "grizzle2001" and data["outcome"] == "completed"
    assert data["steps_completed"] == 3
    step = data["steps"][0]
    assert set(step) >= {"index", "step_time", "pre_impact", "post_impact", "impulse", "output_error"}
    assert len(step["pre_impact"]["q"]) == 3 and len(step["post_impact"]["dq"]) == 3


def test_bad_override_is_one_line_exit_2():
    p = run("simulate", "paper-fig4", "--set", "robot.m=-1")
    assert p.returncode == 2
    assert "robot.m = -1" in p.stderr and "must not be negative" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_unknown_scenario_exit_2():
    p = run("simulate", "no-such-walker")
    assert p.returncode == 2 and "Traceback" not in p.stderr


def test_falling_walker_is_an_outcome():
    p = run("simulate", "paper-fig3", "--set", "terrain.slope_deg=45", "--steps", "5", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["outcome"] != "completed"


def test_stiff_blow_up_ends_with_a_named_outcome():
    p = run("simulate", "paper-fig4", "--set", "controller.kd=1e7", "--set", "simulation.max_rk_steps=2000",
            "--steps", "2", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["outcome"] == "step_limit_exceeded"


def test_simulate_json_of_a_passive_two_link_walker():
    p = run("simulate", "compass-gait", "--steps", "2", "--json")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["scenario"] == "compass-gait" and data["outcome"] == "completed" and data["steps_completed"] == 2
    step = data["steps"][0]
    assert len(step["pre_impact"]["q"]) == 2 and len(step["post_impact"]["dq"]) == 2
    assert step["output_error"]["q_e"] == [] and step["peak_torque"] == []     # nothing controlled, no motors
    # the legs swap at the impact: the relabelled configuration is the pre-impact one mirrored
    assert step["post_impact"]["q"] == [step["pre_impact"]["q"][1], step["pre_impact"]["q"][0]]


def test_robots_and_scenarios_are_listed():
    p = run("robots")
    assert p.returncode == 0, p.stderr
    names = [line.split()[0] for line in p.stdout.splitlines() if line.strip()]
    assert set(names) >= {"compass-gait", "three-link", "book-three-link", "rabbit", "rabbit-wgk2003"}
    assert "2 links, 0 actuated" in next(line for line in p.stdout.splitlines() if line.startswith("compass-gait"))
    p = run("scenarios")
    assert p.returncode == 0, p.stderr
    names = [line.split()[0] for line in p.stdout.splitlines() if line.strip()]
    assert set(names) >= {"compass-gait", "book-three-link", "grizzle2001", "paper-fig4"}
    assert max(map(len, names)) >= 15          # a long name (paper-robot-walk) does not shift its line
    assert len({len(line) - len(line[len(name):].lstrip()) for line, name in zip(p.stdout.splitlines(), names)}) == 1


def test_moved_and_unknown_keys_are_one_line_exit_2():
    p = run("simulate", "paper-fig4", "--set", "controller.torso_ref_deg=100")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "outputs.torso_ref_deg" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    p = run("simulate", "compass-gait", "--set", "robot.M_T=1")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "robot.M_T" in p.stderr and "m_H" in p.stderr and len(p.stderr.strip().splitlines()) == 1
