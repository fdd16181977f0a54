"""Terrain: a profile of one flat step is the plane, a compass gait steps down a 1 cm step as an
independent computation does, random ground is drawn from each footfall as documented, and bad
terrain is refused in one line."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridgait import load_scenario
from hybridgait.cli import main
from hybridgait.scenarios import ScenarioError
from hybridgait.simulate import simulate
from hybridgait.terrain import Terrain, TerrainError

FLAT = {"terrain.kind": "profile", "terrain.x_m": [-1.0, 100.0], "terrain.height_m": [0.0, 0.0]}


@pytest.mark.parametrize("name", ["compass-gait", "paper-fig4", "rabbit-walk"])
def test_a_profile_of_one_flat_step_is_the_plane(name):
    """Not close: equal. Over a profile with no rise every height is 0.0 and every inclination
    0.0, so the walk does the plane's arithmetic."""
    plane = simulate(name, steps=8, trajectory=False)
    flat = simulate(load_scenario(name).with_overrides(FLAT), steps=8, trajectory=False)
    assert flat.outcome == plane.outcome
    for column in ("step_time", "pre_q", "pre_dq", "post_q", "post_dq", "impulse", "min_swing_foot_height"):
        np.testing.assert_array_equal(getattr(flat.steps, column), getattr(plane.steps, column), err_msg=column)


# -- a compass gait down a 1 cm step, computed independently -----------------------------------
# Drake's compass gait (compass-gait.toml): legs of 5 kg with their centre of mass 0.5 m below the
# hip, 10 kg at the hip, 1 m legs, on a plane 3 deg downhill; both angles are each leg's direction
# from its foot to the hip, from the plane's normal (the package's convention). Below: Newton's
# law for the three point masses projected on the coordinates, the impact by conservation of
# angular momentum (the whole walker's about the new contact, the trailing leg's about the hip),
# and SciPy's integrator and event location. Nothing here calls the package's model.
M_LEG, M_HIP, LEG, B, G, SLOPE = 5.0, 10.0, 1.0, 0.5, 9.81, math.radians(-3.0)
STEP_X, STEP_HEIGHT, RISER = 0.8, -0.01, 1e-3
PROFILE = {"terrain.kind": "profile", "terrain.x_m": [-1.0, STEP_X, STEP_X + RISER, 100.0],
           "terrain.height_m": [0.0, 0.0, STEP_HEIGHT, STEP_HEIGHT]}
MASSES = np.array([M_LEG, M_HIP, M_LEG])
#: rows a of the masses (stance leg's centre, hip, swing leg's centre) and the swing foot:
#: position sum_j a_j (sin q_j, cos q_j) from the stance foot
ROWS = np.array([[LEG - B, 0.0], [LEG, 0.0], [LEG, -B]])
FOOT = np.array([LEG, -LEG])
UP = np.array([math.sin(SLOPE), math.cos(SLOPE)])   # gravity's up in the plane's frame


def point(a, q):
    return np.array([a @ np.sin(q), a @ np.cos(q)])


def jac(a, q):
    return np.array([a * np.cos(q), -a * np.sin(q)])          # d point / dq, (2, 2)


def rhs(t, x):
    q, dq = x[:2], x[2:]
    M, f = np.zeros((2, 2)), np.zeros(2)
    for m, a in zip(MASSES, ROWS):
        J = jac(a, q)
        centripetal = np.array([-(a * np.sin(q)) @ dq**2, -(a * np.cos(q)) @ dq**2])
        M += m * J.T @ J
        f -= m * J.T @ (centripetal + G * UP)
    return np.concatenate((dq, np.linalg.solve(M, f)))


def momentum_about(q, dq, centre):
    """Angular momenta (the whole walker's about ``centre``, the trailing leg's about the hip; both
    of absolute velocities, whose jumps the impulses at the new contact and the hip do not turn)."""
    whole = 0.0
    for m, a in zip(MASSES, ROWS):
        r, v = point(a, q) - centre, jac(a, q) @ dq
        whole += m * (r[0] * v[1] - r[1] * v[0])
    r, v = point(ROWS[0], q) - point(ROWS[1], q), jac(ROWS[0], q) @ dq
    return np.array([whole, M_LEG * (r[0] * v[1] - r[1] * v[0])])


def impact(q, dq):
    """The post-impact state, legs swapped: the new stance leg is the old swing leg."""
    q_plus = q[::-1].copy()
    before = momentum_about(q, dq, point(FOOT, q))
    # after: in the new labels the old stance leg is the swing leg (index 1), the origin the new
    # stance foot; the whole walker's momentum about it and the trailing leg's about the hip
    def after(dq_plus):
        whole = 0.0
        for m, a in zip(MASSES, ROWS):
            r, v = point(a, q_plus), jac(a, q_plus) @ dq_plus
            whole += m * (r[0] * v[1] - r[1] * v[0])
        r, v = point(ROWS[2], q_plus) - point(ROWS[1], q_plus), jac(ROWS[2], q_plus) @ dq_plus
        return np.array([whole, M_LEG * (r[0] * v[1] - r[1] * v[0])])
    A = np.column_stack([after(e) for e in np.eye(2)])
    return q_plus, np.linalg.solve(A, before)


def ground(x):
    return np.interp(x, PROFILE["terrain.x_m"], PROFILE["terrain.height_m"])


def independent_walk(q, dq, steps, min_step=0.05):
    """Step times, post-impact states and footfalls of the walk from pre-impact ``(q, dq)``."""
    stance = np.array([0.0, 0.0])
    q, dq = impact(q, dq)
    out = []
    for _ in range(steps):
        def touchdown(t, x, stance=stance):
            foot = stance + point(FOOT, x[:2])
            return max(foot[1] - ground(foot[0]), min_step - (foot[0] - stance[0]))
        touchdown.terminal, touchdown.direction = True, -1
        sol = solve_ivp(rhs, (0, 3), np.concatenate((q, dq)), method="DOP853", rtol=1e-12, atol=1e-12,
                        events=touchdown)
        x = sol.y_events[0][0]
        foot = stance + point(FOOT, x[:2])
        stance = np.array([foot[0], ground(foot[0])])
        q, dq = impact(x[:2], x[2:])
        out.append((sol.t_events[0][0], q, dq, stance))
    return out


def test_a_compass_gait_steps_down_a_1_cm_step_as_an_independent_computation_does():
    """Error budget: the package at rtol = 1e-11, SciPy's DOP853 at 1e-12; compared to 1e-7."""
    scenario = load_scenario("compass-gait").with_overrides({**PROFILE, "simulation.rtol": 1e-11,
                                                             "simulation.atol": 1e-12})
    walk = simulate(scenario, steps=4, trajectory=False)
    init = scenario.data["initial"]
    reference = independent_walk(np.radians(init["q_deg"]), np.array(init["dq"]), 4)
    heights = walk.steps.footfall[:, 1]
    assert heights[0] == 0.0 and heights[1] == STEP_HEIGHT, "the second step lands on the lower level"
    for k, (t, q, dq, stance) in enumerate(reference):
        assert abs(walk.steps.step_time[k] - t) < 1e-7, k
        np.testing.assert_allclose(walk.steps.post_q[k], q, atol=1e-7)
        np.testing.assert_allclose(walk.steps.post_dq[k], dq, atol=1e-7)
        np.testing.assert_allclose(walk.steps.footfall[k], stance, atol=1e-7)
    plane = simulate("compass-gait", steps=4, trajectory=False)
    assert abs(walk.steps.step_time[1] - plane.steps.step_time[1]) > 1e-3, "the step down changes the step"


# -- random ground ---------------------------------------------------------------------------------

def test_random_slopes_are_drawn_from_each_footfall(capsys):
    args = ["simulate", "compass-gait", "--json", "--steps", "12", "--set", "terrain.kind=random",
            "--set", "terrain.sigma_deg=0.1", "--set", "terrain.seed=7"]
    assert main(args) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    assert len(steps) == 12
    draws = Terrain.random(math.radians(-3.0), "slope", "normal", 0.0, math.radians(0.1), seed=7).draws(12)
    x, y = 0.0, 0.0
    for k, s in enumerate(steps):
        t = s["terrain"]
        assert abs(t["footfall_height"] - (y + (t["footfall_x"] - x) * math.tan(draws[k]))) < 1e-12
        assert abs(t["slope_deg"] - (-3.0 + math.degrees(draws[k]))) < 1e-9
        x, y = t["footfall_x"], t["footfall_height"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["steps"] == steps, "the seed fixes the ground"


def test_random_heights_step_by_the_drawn_offsets():
    scenario = load_scenario("compass-gait").with_overrides(
        {"terrain.kind": "random", "terrain.vary": "height", "terrain.distribution": "list",
         "terrain.values_m": [-0.004, 0.0, -0.002]})
    walk = simulate(scenario, steps=10, trajectory=False)
    rises = np.diff(np.concatenate(([0.0], walk.steps.footfall[:, 1])))
    assert set(np.round(rises, 12)) <= {-0.004, 0.0, -0.002}
    np.testing.assert_allclose(rises, scenario.terrain().draws(len(rises)), atol=1e-15)


def test_the_draws_have_the_distribution_asked_for():
    """10^5 normal draws: mean and standard deviation within 5 standard errors; uniform within its ends."""
    normal = Terrain.random(0.0, "height", "normal", 0.0, 0.02, seed=3).draws(100_000)
    assert abs(normal.mean()) < 5 * 0.02 / math.sqrt(normal.size)
    assert abs(normal.std() - 0.02) < 5 * 0.02 / math.sqrt(2 * normal.size)
    uniform = Terrain.random(0.0, "height", "uniform", -0.01, 0.03, seed=3).draws(100_000)
    assert uniform.min() >= -0.01 and uniform.max() <= 0.03
    assert abs(uniform.mean() - 0.01) < 5 * 0.04 / math.sqrt(12 * uniform.size)
    other = Terrain.random(0.0, "height", "normal", 0.0, 0.02, seed=4).draws(100_000)
    assert abs(np.corrcoef(normal, other)[0, 1]) < 5 / math.sqrt(normal.size), "seeds draw independent grounds"


def test_a_walk_on_random_ground_does_not_depend_on_its_chunks():
    from hybridgait.sim import walk as walk_fn

    setup = load_scenario("compass-gait").with_overrides(
        {"terrain.kind": "random", "terrain.sigma_deg": 1.0, "terrain.seed": 2}).build(9, trajectory=False)
    whole = walk_fn(setup.problem, setup.q0, setup.dq0, 9, phase=setup.phase)
    chunked = walk_fn(setup.problem, setup.q0, setup.dq0, 9, phase=setup.phase, chunk_steps=2)
    np.testing.assert_array_equal(whole.steps.rows, chunked.steps.rows)


# -- refusals ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("overrides, message", [
    ({"terrain.x_m": [0.0, 1.0]}, "terrain.x_m does not apply to terrain.kind = slope"),
    ({"terrain.kind": "profile", "terrain.x_m": [0.0, 0.0], "terrain.height_m": [0.0, 0.1]}, "increase strictly"),
    ({"terrain.kind": "profile", "terrain.x_m": [0.0, 1.0]}, "terrain.height_m: required"),
    ({"terrain.kind": "random", "terrain.sigma_m": 0.01}, "terrain.sigma_m does not apply"),
    ({"terrain.kind": "random", "terrain.vary": "height", "terrain.distribution": "uniform",
      "terrain.low_m": 0.01, "terrain.high_m": 0.0}, "high end"),
])
def test_bad_terrain_is_refused_with_the_key_named(overrides, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario("compass-gait").with_overrides(overrides).terrain()


def test_the_old_slope_key_says_where_it_went():
    with pytest.raises(ScenarioError, match="plant.slope_deg is now terrain.slope_deg"):
        load_scenario("compass-gait").with_overrides({"plant.slope_deg": 3.0})


def test_an_orbit_needs_a_plane(capsys):
    assert main(["orbit", "compass-gait", "--set", "terrain.kind=random", "--set", "terrain.sigma_deg=1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "period-one gait needs ground that repeats" in err[0]


def test_a_terrain_s_slope_is_an_angle_in_radians():
    with pytest.raises(TerrainError, match="radians"):
        Terrain.plane(3.0)
