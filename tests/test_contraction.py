"""Early exit at a stable gait: the contraction ball, and a batch that stops walkers in it
classifies every walker as the full run does."""

import dataclasses

import numpy as np
import pytest

from hybridgait.analysis.contraction import contraction_ball
from hybridgait.analysis.orbit import find_orbit
from hybridgait.outcomes import Outcome
from hybridgait.scenarios import load_scenario
from hybridgait.sim import walk
from hybridgait.sim.batch import walk_batch_rows

STEPS = 40


@pytest.fixture(scope="module")
def gait():
    """The Fig. 2 gait (geometric PID, spectral radius 0.95), walked by BDF at 1e-6 as a basin
    sweep would walk it, and its ball from 64 samples."""
    scenario = load_scenario("paper-fig2")
    orbit = find_orbit(scenario)
    problem = scenario.build().problem
    problem = problem.replace(options=dataclasses.replace(problem.options, rtol=1e-6, atol=1e-7, method="bdf",
                                                          sample_dt=None))
    center = np.concatenate((orbit.pre_q, orbit.pre_dq, orbit.pre_z))
    return problem, center, contraction_ball(problem, center, samples=64)


def test_the_ball_contracts_where_it_was_measured(gait):
    problem, center, ball = gait
    assert ball.radius > 0 and ball.worst <= ball.bound < 1
    # a state on the ball's boundary, on the switching surface: one step brings it closer
    x = center.copy()
    x[3] += 1.0
    x = center + (x - center) * 0.9 * ball.radius / ball.distance(x)
    one = walk(problem, x[:3], x[3:6], 1, phase="pre-impact", z0=x[6:])
    after = np.concatenate((one.steps[0].pre_q, one.steps[0].pre_dq, one.steps[0].pre_z))
    assert ball.distance(after) < ball.bound * ball.distance(x)


def test_early_exit_classifies_as_the_full_run(gait):
    problem, center, ball = gait
    rng = np.random.default_rng(3)
    N = 120
    x0 = np.tile(center, (N, 1))
    x0[:, 3] += rng.uniform(-1.0, 1.0, N)                     # dq1, rad/s
    x0[:, 2] += np.radians(rng.uniform(-30.0, 30.0, N))       # the torso
    full = walk_batch_rows(problem, x0, STEPS, pre_impact=True)
    early = walk_batch_rows(problem, x0, STEPS, pre_impact=True, ball=ball)
    reached = early.outcome == Outcome.REACHED_ORBIT
    assert 0 < reached.sum() < N and (full.outcome == Outcome.FELL).any()
    as_full = np.where(reached, Outcome.COMPLETED, early.outcome)
    np.testing.assert_array_equal(as_full, full.outcome)
    # the walkers that did not reach the ball walked exactly as in the full run
    np.testing.assert_array_equal(early.steps_completed[~reached], full.steps_completed[~reached])
    assert early.steps_completed[reached].max() < STEPS
    # and every walker that reached it ends, in the full run, closer to the gait than it entered
    ends = np.array([ball.distance(x) for x in full.pre_impact_state[reached]])
    assert np.all(ends <= ball.radius)


def test_a_walk_stops_in_the_ball_and_says_so(gait):
    problem, center, ball = gait
    result = walk(problem, center[:3], center[3:6], STEPS, phase="pre-impact", z0=center[6:], ball=ball)
    assert result.outcome == "reached_orbit" and result.walked and result.steps_completed == 1
    assert result.to_dict()["message"].startswith("a pre-impact state entered the gait's contraction ball")


def test_a_ball_of_another_walker_is_refused(gait):
    problem, center, ball = gait
    other = dataclasses.replace(ball, center=center[:6], L=ball.L[:6, :6])
    with pytest.raises(ValueError, match="states of 6 entries, the walkers have 8"):
        walk_batch_rows(problem, center[None], 2, pre_impact=True, ball=other)
    with pytest.raises(ValueError, match="states of 6 entries, the walkers have 8"):
        walk(problem, center[:3], center[3:6], 2, phase="pre-impact", z0=center[6:], ball=other)
