"""A batch of walkers is each walker run alone."""

import numpy as np
import pytest

from hybridgait.sim import walk_batch, walk_batch_packed, walk_compiled
from hybridgait.sim.compiled import initial_state
from hybridgait.sim.packing import pack_controller, pack_plant

from test_compiled import assert_same_walk
from walkers import TIGHT, paper_robot, walker

STEPS = 3


def mixed_walkers():
    """Geometric PID walkers with different plants, gains, initial states and phases; one falls."""
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    other_plant, other_controller = walker("pid-identity")[:2]
    q_pre = q0.copy()
    q_pre[0] = switch
    return [
        (plant, controller, q0, dq0),
        (other_plant, other_controller, q0, dq0 * 1.05, "swing"),
        (paper_robot(m=1.3), controller, q_pre, dq0, "pre-impact", [0.01, -0.02]),
        (plant, controller, q0, np.array([0.2, -0.2, 0.0])),   # falls
    ], switch


def test_batch_equals_each_walker_alone():
    walkers, switch = mixed_walkers()
    batch = walk_batch(walkers, switch, STEPS, options=TIGHT, records=True, workers=2)
    assert len(batch) == len(walkers)
    for i, w in enumerate(walkers):
        plant, controller, q0, dq0 = w[:4]
        phase = w[4] if len(w) > 4 else "swing"
        z0 = w[5] if len(w) > 5 else None
        alone = walk_compiled(plant, controller, switch, q0, dq0, STEPS, phase=phase, z0=z0, options=TIGHT)
        mine = batch.walk_result(i)
        assert_same_walk(mine, alone, atol=0.0)   # the same computation, bit for bit (and test_compiled
        assert batch.outcome_names[i] == alone.outcome   # checks walk_compiled against walk)
    assert batch.outcome_names[-1] == "fell"


def test_summaries_are_those_of_the_records():
    walkers, switch = mixed_walkers()
    full = walk_batch(walkers, switch, STEPS, options=TIGHT, records=True)
    brief = walk_batch(walkers, switch, STEPS, options=TIGHT, workers=1)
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


def test_packed_rows_broadcast():
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    x0 = np.array([initial_state(controller, q0, dq0 * s) for s in (1.0, 0.95, 1.05)])
    shared = walk_batch_packed(pack_plant(plant), pack_controller(controller), x0, STEPS, switch, options=TIGHT)
    rows = walk_batch([(plant, controller, x[:3], x[3:6]) for x in x0], switch, STEPS, options=TIGHT)
    np.testing.assert_array_equal(shared.pre_impact_state, rows.pre_impact_state)
    np.testing.assert_array_equal(shared.outcome, rows.outcome)


def test_batches_refuse_what_they_cannot_do():
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    pd = walker("pd")[1]
    with pytest.raises(ValueError):
        walk_batch([(plant, controller, q0, dq0), (plant, pd, q0, dq0)], switch, STEPS)
    with pytest.raises(ValueError):
        walk_batch([], switch, STEPS)
    with pytest.raises(ValueError):
        walk_batch([(plant, controller, q0, dq0)], switch, STEPS).walk_result(0)


def test_bdf_batch_equals_each_walker_alone():
    walkers, switch = mixed_walkers()
    batch = walk_batch(walkers, switch, STEPS, options=TIGHT, records=True, method="bdf")
    for i, w in enumerate(walkers):
        plant, controller, q0, dq0 = w[:4]
        phase = w[4] if len(w) > 4 else "swing"
        z0 = w[5] if len(w) > 5 else None
        alone = walk_compiled(plant, controller, switch, q0, dq0, STEPS, phase=phase, z0=z0, options=TIGHT,
                              method="bdf")
        assert_same_walk(batch.walk_result(i), alone, atol=0.0)
