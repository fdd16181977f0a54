"""A controller written here, outside the package, runs on the compiled walk: one law with the
package's signature and one ``Controller`` subclass, no change to the simulator."""

import math

import numpy as np
from numba import njit

from hybridgait.control import LAW_SIGNATURE, Controller, InputOutputPD, Parameter, paper_outputs
from hybridgait.sim import StepGuard, WalkProblem, walk
from hybridgait.sim.batch import walk_batch

from walkers import TIGHT, PAPER_DQ0, PAPER_Q0, paper_robot


@njit(LAW_SIGNATURE, cache=True, _nrt=False)
def critically_damped(params, q, dq, s, c, y, dy, z, v, dz, work):
    """``y'' = -w^2 y - 2 w y'``, and an integral of ``y`` kept as a state (unused by the law)."""
    w = params[0]
    for i in range(y.size):
        v[i] = -w * w * y[i] - 2.0 * w * dy[i]
    for i in range(z.size):
        dz[i] = y[i]


class CriticallyDamped(Controller):
    kind = "critically-damped"
    PARAMETERS = {"omega": Parameter(20.0, "positive", "natural frequency, 1/s")}
    law = critically_damped

    @property
    def n_states(self):
        return self.outputs.p

    def pack(self):
        return np.array([self.omega])


def problems():
    nominal = paper_robot()
    outputs = paper_outputs(math.radians(110.0))
    guard = StepGuard.switch(math.radians(15.0), [1.0, 0.0, 0.0])
    ours = WalkProblem(paper_robot(M_T=1.2), CriticallyDamped(nominal, outputs, omega=20.0), guard, TIGHT)
    package = WalkProblem(paper_robot(M_T=1.2), InputOutputPD(nominal, outputs, kp=400.0, kd=40.0), guard, TIGHT)
    return ours, package


def test_a_controller_from_a_test_file_walks_like_the_same_law_in_the_package():
    ours, package = problems()
    a = walk(ours, PAPER_Q0, PAPER_DQ0, 4)
    b = walk(package, PAPER_Q0, PAPER_DQ0, 4)
    assert a.outcome == b.outcome == "completed"
    for sa, sb in zip(a.steps, b.steps):   # the same law; the extra states change only the step sizes
        assert abs(sa.step_time - sb.step_time) < 1e-9
        np.testing.assert_allclose(sa.pre_q, sb.pre_q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(sa.peak_torque, sb.peak_torque, rtol=1e-6)
    # its own state is integrated: z' = y
    assert a.steps[-1].pre_z.size == 2 and np.all(np.isfinite(a.steps[-1].pre_z))
    assert np.any(a.steps[-1].pre_z != 0.0)


def test_it_runs_in_a_batch_too():
    ours, _ = problems()
    batch = walk_batch([(ours, PAPER_Q0, PAPER_DQ0 * s) for s in (1.0, 1.02)], 3, records=True)
    alone = walk(ours, PAPER_Q0, PAPER_DQ0 * 1.02, 3)
    assert batch.walk_result(1).steps[-1].step_time == alone.steps[-1].step_time
