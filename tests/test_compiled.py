"""The compiled path agrees with the plain reference path, record for record."""

import dataclasses

import numpy as np
import pytest

from hybridgait import SimulationOptions, walk
from hybridgait.sim import walk_compiled
from hybridgait.sim.packing import pack_controller

from walkers import TIGHT, walker

KINDS = ["pid-paper", "pid-identity", "pid-reset", "pd", "finite-time", "falls", "torque-limit", "saturated"]
VECTOR_FIELDS = ("pre_q", "pre_dq", "pre_z", "post_q", "post_dq", "post_z", "impulse", "output_error",
                 "output_error_rate")


def assert_same_walk(a, b, atol=1e-9):
    assert a.outcome == b.outcome
    assert a.steps_completed == b.steps_completed
    for ra, rb in zip(a.steps, b.steps):
        assert ra.index == rb.index
        for name in ("step_time", "t_impact", "step_length"):
            assert getattr(ra, name) == pytest.approx(getattr(rb, name), abs=atol), name
        for name in VECTOR_FIELDS:
            np.testing.assert_allclose(getattr(ra, name), getattr(rb, name), rtol=0, atol=atol, err_msg=name)
        # extrema over the accepted points: a rounding-level flip of one step-size decision moves
        # the points (the non-Lipschitz finite-time law does this), so these agree less tightly
        np.testing.assert_allclose(ra.peak_torque, rb.peak_torque, rtol=1e-6)
        assert ra.min_swing_foot_height == pytest.approx(rb.min_swing_foot_height, abs=1e-6)
    if b.final_state is None:
        assert a.final_state is None
    else:
        np.testing.assert_allclose(a.final_state, b.final_state, rtol=0, atol=atol)


@pytest.mark.parametrize("kind", KINDS)
def test_compiled_walk_agrees_with_reference(kind):
    plant, controller, switch, q0, dq0 = walker(kind)
    steps = 3
    ref = walk(plant, controller, switch, q0, dq0, steps, options=TIGHT, name=kind)
    fast = walk_compiled(plant, controller, switch, q0, dq0, steps, options=TIGHT, name=kind)
    assert fast.scenario == kind
    assert_same_walk(fast, ref)


def test_each_case_exercises_what_it_names():
    results = {kind: walk_compiled(*walker(kind), 3, options=TIGHT) for kind in KINDS}
    assert results["falls"].outcome == "fell"
    assert results["torque-limit"].outcome == "torque_limit_exceeded"
    assert results["pid-paper"].outcome == results["finite-time"].outcome == "completed"
    assert results["saturated"].steps and all(np.all(r.peak_torque <= 15.0) for r in results["saturated"].steps)


def test_pre_impact_phase_and_initial_integral_state():
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    q_pre = np.array([q0[0], q0[1], q0[2]])
    q_pre[0] = switch
    args = (plant, controller, switch, q_pre, dq0, 2)
    kwargs = dict(phase="pre-impact", z0=[0.01, -0.02], options=TIGHT)
    assert_same_walk(walk_compiled(*args, **kwargs), walk(*args, **kwargs))


def test_impact_checks_end_a_walk_the_same_way():
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    strict = dataclasses.replace(TIGHT, impact_checks=dataclasses.replace(TIGHT.impact_checks, friction=0.01))
    ref = walk(plant, controller, switch, q0, dq0, 2, options=strict)
    assert ref.outcome == "foot_slips"
    assert_same_walk(walk_compiled(plant, controller, switch, q0, dq0, 2, options=strict), ref)


def test_no_impact_within_the_step_time_limit():
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    short = dataclasses.replace(TIGHT, max_step_time=0.2)
    ref = walk(plant, controller, switch, q0, dq0, 3, options=short)
    assert ref.outcome == "no_impact"
    assert_same_walk(walk_compiled(plant, controller, switch, q0, dq0, 3, options=short), ref)


def test_sampled_trajectory_agrees():
    plant, controller, switch, q0, dq0 = walker("pid-identity")
    options = dataclasses.replace(TIGHT, sample_dt=0.01)
    ref = walk(plant, controller, switch, q0, dq0, 2, options=options).trajectory
    fast = walk_compiled(plant, controller, switch, q0, dq0, 2, options=options).trajectory
    assert fast.t.shape == ref.t.shape
    np.testing.assert_array_equal(fast.step, ref.step)
    for name in ("t", "x", "u", "stance_x"):
        np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), rtol=1e-9, atol=1e-9, err_msg=name)


def test_looser_tolerance_still_tracks_the_reference():
    """At the default tolerances the two paths still take the same steps."""
    plant, controller, switch, q0, dq0 = walker("pid-paper")
    options = SimulationOptions()
    assert_same_walk(walk_compiled(plant, controller, switch, q0, dq0, 3, options=options),
                     walk(plant, controller, switch, q0, dq0, 3, options=options))


def test_controllers_without_a_kernel_are_refused():
    class Custom:
        nominal = None

    with pytest.raises(TypeError):
        pack_controller(Custom())


@pytest.mark.parametrize("kind", ["pid-paper", "finite-time", "falls", "torque-limit"])
def test_bdf_walk_agrees_with_reference_to_its_tolerance(kind):
    plant, controller, switch, q0, dq0 = walker(kind)
    ref = walk(plant, controller, switch, q0, dq0, 3, options=TIGHT)
    bdf = walk_compiled(plant, controller, switch, q0, dq0, 3, options=SimulationOptions(rtol=1e-10, atol=1e-11),
                        method="bdf")
    assert bdf.outcome == ref.outcome and bdf.steps_completed == ref.steps_completed
    for rb, rr in zip(bdf.steps, ref.steps):
        assert rb.step_time == pytest.approx(rr.step_time, abs=1e-7)
        np.testing.assert_allclose(np.concatenate((rb.pre_q, rb.pre_dq, rb.pre_z)),
                                   np.concatenate((rr.pre_q, rr.pre_dq, rr.pre_z)), atol=1e-6)


def test_unknown_method_is_refused():
    with pytest.raises(ValueError):
        walk_compiled(*walker("pd"), 1, method="euler")
