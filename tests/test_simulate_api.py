"""The library's entry points: ``simulate`` is ``sim.walk`` on the scenario's problem, a batch of
scenarios equals each scenario walked alone, and a too-stiff walk ends with a named outcome."""

import dataclasses

import numpy as np
import pytest

from hybridgait import load_scenario, simulate, simulate_batch
from hybridgait.sim import walk
from hybridgait.sim.batch import walk_batch


@pytest.mark.parametrize("name", ["paper-fig4", "compass-gait"])
def test_simulate_is_walk_on_the_scenarios_problem(name):
    sc = load_scenario(name)
    setup = sc.build(4)
    a = simulate(sc, steps=4)
    b = walk(setup.problem, setup.q0, setup.dq0, 4, phase=setup.phase, name=sc.name)
    assert a.scenario == b.scenario == name
    assert a.outcome == b.outcome == "completed" and a.steps_completed == b.steps_completed == 4
    np.testing.assert_array_equal(a.step_times(), b.step_times())
    for sa, sb in zip(a.steps, b.steps):
        for field in ("pre_q", "pre_dq", "post_q", "post_dq", "impulse", "output_error", "peak_torque"):
            np.testing.assert_array_equal(getattr(sa, field), getattr(sb, field), err_msg=field)
    np.testing.assert_array_equal(a.trajectory.t, b.trajectory.t)
    np.testing.assert_array_equal(a.trajectory.x, b.trajectory.x)
    np.testing.assert_array_equal(a.trajectory.step, b.trajectory.step)
    assert a.limits == sc.limits_label() == "ideal" and a.to_dict() == {**b.to_dict(), "limits": "ideal"}
    # without the sampled motion: the same steps, no trajectory
    c = simulate(sc, steps=4, trajectory=False)
    assert c.trajectory is None or not len(c.trajectory.t)
    assert c.outcome == a.outcome
    np.testing.assert_allclose(c.step_times(), a.step_times(), rtol=0, atol=1e-12)
    for sa, sc_ in zip(a.steps, c.steps):
        np.testing.assert_allclose(sc_.pre_dq, sa.pre_dq, rtol=0, atol=1e-12)


def test_walk_starts_where_the_phase_says():
    """``phase="pre-impact"`` applies the impact first: walking from the post-impact state of
    that impact in the swing phase gives the same steps."""
    setup = load_scenario("compass-gait").build(3)
    problem = setup.problem
    assert setup.phase == "pre-impact"
    a = walk(problem, setup.q0, setup.dq0, 3, phase="pre-impact")
    q_plus, dq_plus, _ = problem.plant.impact(setup.q0, setup.dq0)
    b = walk(problem, q_plus, dq_plus, 3, phase="swing")
    assert a.outcome == b.outcome == "completed"
    np.testing.assert_allclose(a.step_times(), b.step_times(), rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.steps[-1].pre_dq, b.steps[-1].pre_dq, rtol=0, atol=1e-9)


def test_batch_of_scenarios_equals_each_alone():
    base = load_scenario("paper-fig4")
    scenarios = [base.with_overrides({"terrain.slope_deg": s, "plant.scale.M_T": m})
                 for s in (15.0, 25.0, 40.0) for m in (0.5, 1.0, 1.5)]
    batch = simulate_batch(scenarios, steps=6)
    for i, sc in enumerate(scenarios):
        alone = simulate(sc, steps=6, trajectory=False)
        assert batch.outcome_names[i] == alone.outcome
        assert batch.steps_completed[i] == alone.steps_completed
        if alone.steps:
            assert batch.final_step_time[i] == alone.step_times()[-1]


def test_batch_of_compass_gaits_equals_each_alone():
    """The same for the passive walker (no outputs, no torques), through ``walk_batch``."""
    base = load_scenario("compass-gait")
    setups = [base.with_overrides({"terrain.slope_deg": s, "plant.scale.m_H": m}).build(5)
              for s in (-2.0, -3.0, -4.0) for m in (0.8, 1.2)]
    no_samples = [s.problem.replace(options=dataclasses.replace(s.options, sample_dt=None)) for s in setups]
    batch = walk_batch([(p, s.q0, s.dq0, s.phase) for p, s in zip(no_samples, setups)], 5, records=True)
    for i, (p, s) in enumerate(zip(no_samples, setups)):
        alone = walk(p, s.q0, s.dq0, 5, phase=s.phase)
        assert batch.outcome_names[i] == alone.outcome
        assert batch.steps_completed[i] == alone.steps_completed
        np.testing.assert_array_equal(batch.walk_result(i).step_times(), alone.step_times())
    assert len(set(batch.final_step_time)) == len(setups)          # the walkers differ


def test_batch_refuses_mixed_simulation_settings():
    a = load_scenario("paper-fig4")
    with pytest.raises(ValueError, match="share"):
        simulate_batch([a, a.with_overrides({"simulation.rtol": 1e-6})], steps=2)


def test_too_stiff_walk_is_step_limit_exceeded():
    sc = load_scenario("paper-fig4").with_overrides({"controller.kd": 1e7, "simulation.max_rk_steps": 2000})
    assert simulate(sc, steps=2, trajectory=False).outcome == "step_limit_exceeded"
    setup = sc.build(2)
    assert walk(setup.problem, setup.q0, setup.dq0, 2, phase=setup.phase).outcome == "step_limit_exceeded"
