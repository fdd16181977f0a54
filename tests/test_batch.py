"""A batch of walkers is each walker run alone, bit for bit."""

import dataclasses
import math

import numpy as np
import pytest

from hybridgait import SimulationOptions
from hybridgait.sim import StepGuard, walk
from hybridgait.sim.batch import walk_batch, walk_batch_rows

from walkers import paper_robot, walker

STEPS = 3


def assert_identical(a, b):
    assert a.outcome == b.outcome and a.steps_completed == b.steps_completed
    for ra, rb in zip(a.steps, b.steps):
        for name, value in vars(ra).items():
            np.testing.assert_array_equal(value, getattr(rb, name), err_msg=name)
    np.testing.assert_array_equal(a.final_state, b.final_state)


def mixed_walkers(options=None):
    """Geometric PID walkers with different plants, gains, guards, initial states and phases; one falls."""
    problem, q0, dq0 = walker("pid-paper")
    other = walker("pid-identity")[0]
    if options is not None:
        problem, other = problem.replace(options=options), other.replace(options=options)
    q_pre = q0.copy()
    q_pre[0] = problem.guard.value
    later = problem.replace(plant=paper_robot(m=1.3), guard=StepGuard.switch(math.radians(16.0), [1.0, 0.0, 0.0]))
    return [
        (problem, q0, dq0),
        (other, q0, dq0 * 1.05, "swing"),
        (later, q_pre, dq0, "pre-impact", [0.01, -0.02]),
        (problem, q0, np.array([0.2, -0.2, 0.0])),   # falls
    ]


def alone(w):
    problem, q0, dq0 = w[:3]
    return walk(problem, q0, dq0, STEPS, phase=w[3] if len(w) > 3 else "swing", z0=w[4] if len(w) > 4 else None)


@pytest.mark.parametrize("method", ["dopri5", "bdf"])
def test_batch_equals_each_walker_alone(method):
    walkers = mixed_walkers(dataclasses.replace(walker("pid-paper")[0].options, method=method))
    batch = walk_batch(walkers, STEPS, records=True, workers=2)
    assert len(batch) == len(walkers)
    for i, w in enumerate(walkers):
        assert_identical(batch.walk_result(i), alone(w))
    assert batch.outcome_names[-1] == "fell"


def test_summaries_are_those_of_the_records():
    walkers = mixed_walkers()
    full = walk_batch(walkers, STEPS, records=True)
    brief = walk_batch(walkers, STEPS, workers=1)
    assert brief.records is None
    for i in range(len(walkers)):
        steps = full.walk_result(i).steps
        assert brief.steps_completed[i] == len(steps)
        if not steps:
            assert np.isnan(brief.final_step_time[i]) and np.isnan(brief.max_output_error[i])
            continue
        last = steps[-1]
        assert brief.final_step_time[i] == last.step_time
        np.testing.assert_array_equal(brief.pre_impact_state[i], np.concatenate((last.pre_q, last.pre_dq, last.pre_z)))
        norms = [np.hypot(np.linalg.norm(s.output_error), np.linalg.norm(s.output_error_rate)) for s in steps]
        assert brief.max_output_error[i] == pytest.approx(max(norms), rel=1e-14)
        np.testing.assert_array_equal(brief.peak_torque[i], np.max([s.peak_torque for s in steps], axis=0))
    for name in ("outcome", "steps_completed", "final_state", "peak_torque", "max_output_error"):
        np.testing.assert_array_equal(getattr(brief, name), getattr(full, name), err_msg=name)


def test_rows_given_once_are_shared():
    problem, q0, dq0 = walker("pid-paper")
    x0 = np.array([problem.initial_state(q0, dq0 * s) for s in (1.0, 0.95, 1.05)])
    shared = walk_batch_rows(problem, x0, STEPS)
    rows = walk_batch([(problem, x[:3], x[3:6]) for x in x0], STEPS)
    np.testing.assert_array_equal(shared.pre_impact_state, rows.pre_impact_state)
    np.testing.assert_array_equal(shared.outcome, rows.outcome)


def test_batches_refuse_what_they_cannot_do():
    problem, q0, dq0 = walker("pid-paper")
    pd = walker("pd")[0]
    with pytest.raises(ValueError):
        walk_batch([(problem, q0, dq0), (pd, q0, dq0)], STEPS)
    with pytest.raises(ValueError):
        walk_batch([], STEPS)
    with pytest.raises(ValueError):
        walk_batch([(problem, q0, dq0)], STEPS).walk_result(0)
    with pytest.raises(ValueError, match="sampled"):
        walk_batch([(problem.replace(options=SimulationOptions(sample_dt=0.01)), q0, dq0)], STEPS)
