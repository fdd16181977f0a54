"""The library's entry points: the compiled and reference paths agree, a batch of scenarios
equals each scenario walked alone, and a too-stiff walk ends with a named outcome on both paths."""

import numpy as np
import pytest

from hybridgait import load_scenario, simulate, simulate_batch
from hybridgait.scenarios import ScenarioError


def test_compiled_and_reference_paths_agree_on_a_scenario():
    sc = load_scenario("paper-fig4").with_overrides({"simulation.rtol": 1e-11, "simulation.atol": 1e-12})
    a = simulate(sc, steps=4, trajectory=False, path="compiled")
    b = simulate(sc, steps=4, trajectory=False, path="reference")
    assert a.outcome == b.outcome == "completed"
    assert np.allclose(a.step_times(), b.step_times(), rtol=0, atol=1e-9)
    for sa, sb in zip(a.steps, b.steps):
        assert np.allclose(sa.pre_dq, sb.pre_dq, rtol=0, atol=1e-8)


def test_batch_of_scenarios_equals_each_alone():
    base = load_scenario("paper-fig4")
    scenarios = [base.with_overrides({"plant.slope_deg": s, "plant.scale.M_T": m})
                 for s in (15.0, 25.0, 40.0) for m in (0.5, 1.0, 1.5)]
    batch = simulate_batch(scenarios, steps=6)
    for i, sc in enumerate(scenarios):
        alone = simulate(sc, steps=6, trajectory=False)
        assert batch.outcome_names[i] == alone.outcome
        assert batch.steps_completed[i] == alone.steps_completed
        if alone.steps:
            assert batch.final_step_time[i] == alone.step_times()[-1]


def test_batch_refuses_mixed_simulation_settings():
    a = load_scenario("paper-fig4")
    with pytest.raises(ScenarioError, match="shares"):
        simulate_batch([a, a.with_overrides({"simulation.rtol": 1e-6})], steps=2)


@pytest.mark.parametrize("path", ["compiled", "reference"])
def test_too_stiff_walk_is_step_limit_exceeded(path):
    sc = load_scenario("paper-fig4").with_overrides({"controller.kd": 1e7, "simulation.max_rk_steps": 2000})
    assert simulate(sc, steps=2, trajectory=False, path=path).outcome == "step_limit_exceeded"
