"""Reference behaviour: the baseline's steady gait and the paper's scenarios walking."""

import numpy as np
import pytest

from hybridgait import simulate
from hybridgait.scenarios import builtin_names


def test_grizzle2001_reaches_a_steady_gait():
    result = simulate("grizzle2001", steps=25, trajectory=False)
    assert result.outcome == "completed"
    times = result.step_times()
    assert abs(times[-1] - times[-2]) < 1e-6 * times[-1]
    # finite-time convergence: on the zero-dynamics manifold well before each impact
    last = result.steps[-1]
    assert np.max(np.abs(last.output_error)) < 1e-6 and np.max(np.abs(last.output_error_rate)) < 1e-5
    assert last.impulse[1] > 0


@pytest.mark.parametrize("name", [n for n in builtin_names() if n.startswith("paper-fig")])
def test_paper_scenario_runs_its_steps(name):
    result = simulate(name, trajectory=False)
    assert result.outcome == "completed", result.outcome
    assert result.steps_completed == {"paper-fig2": 20}.get(name, 30)
    for step in result.steps:
        assert step.step_time > 0 and step.impulse[1] > 0
        assert abs(step.pre_q[0] - np.deg2rad(15.0)) < 1e-9


NO_JIT = """
import json
from hybridgait.simulate import simulate
r = simulate("paper-fig4", steps=2, trajectory=False)
print(json.dumps({"outcome": r.outcome, "steps": r.steps.rows.tolist()}))
"""


def test_a_walk_runs_as_plain_python_without_the_jit():
    """``NUMBA_DISABLE_JIT=1``: the same source runs as Python, for debugging, and walks as the
    compiled code does: bit for bit here; to the integrator's tolerance (1e-9) where a rounding
    difference (NumPy's sine against the C library's) turned a step-size decision."""
    import json
    import os
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", NO_JIT], capture_output=True, text=True, timeout=600,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"})
    assert out.returncode == 0, out.stderr
    plain = json.loads(out.stdout)
    compiled = simulate("paper-fig4", steps=2, trajectory=False)
    assert plain["outcome"] == compiled.outcome
    np.testing.assert_allclose(plain["steps"], compiled.steps.rows, rtol=1e-9, atol=1e-9)
