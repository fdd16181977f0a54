"""Where the compiled walk's time goes: the cost of each kernel, times how often a walk calls it.

    python benchmarks/profile.py

Times each compiled kernel in a tight numba loop (nanoseconds per call, ``swing_kernels``):
the closed-loop right-hand side the walk runs (generated for the robot, ``sim.fused``, on the
walker's system), the package's generic one (``swing.swing_rhs``) with its controller's torque
alone (``swing._torques``; the rest of it is the plant) and the impact map
(``kernels.impact_into``). Counts the closed-loop evaluations of the
Fig. 4 walk by integrating its 30 swing phases from the walk's own start states exactly as
the walk does (same system, same method, same events; the end states are checked to equal
the walk's pre-impact states) and reading the system's counter; Dopri5 makes 6 new
evaluations per attempted step (first same as last), 2 at the start of each phase and 1 at
its event (its statistics there, through a whole evaluation: ``swing.current``). Then
splits one walk's measured time (``hybridgait.walk``) into right-hand-side evaluations, impacts
and the rest (stepping, error norm, events, dense output): for
Dopri5 at ``rtol = 1e-6`` and ``1e-9``, and for BDF and the exponential method at ``rtol =
1e-8`` (their walks of error <= 1e-6 in ``run.py``; their evaluations include those of their
Jacobians by differences).
"""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from scenario import STEPS, options, paper_fig4, rabbit  # noqa: E402
from swing_kernels import GENERIC, IMPACT, RHS, TORQUE, kernel_ns, walk_evaluations  # noqa: E402

from hybridgait import walk  # noqa: E402


def main():
    problem, q0, dq0 = paper_fig4()
    x = problem.initial_state(q0, dq0)
    rhs_ns, generic_ns, torque_ns, impact_ns = (kernel_ns(problem, k, x) for k in (RHS, GENERIC, TORQUE, IMPACT))
    print(f"closed-loop RHS {rhs_ns:.0f} ns, generated for the robot (the generic one {generic_ns:.0f} ns: controller "
          f"torque {torque_ns:.0f} ns, plant {generic_ns - torque_ns:.0f} ns); impact map {impact_ns:.0f} ns")
    five, q5, dq5 = rabbit()
    x5 = five.initial_state(q5, dq5)
    rhs5, generic5, torque5, impact5 = (kernel_ns(five, k, x5) for k in (RHS, GENERIC, TORQUE, IMPACT))
    print(f"RABBIT (5 links, 4 actuators, input-output linearization): closed-loop RHS {rhs5:.0f} ns, generated (the "
          f"generic one {generic5:.0f} ns: controller torque {torque5:.0f} ns, plant {generic5 - torque5:.0f} ns); "
          f"impact map {impact5:.0f} ns")
    for method, rtol in (("dopri5", 1e-6), ("dopri5", 1e-9), ("bdf", 1e-8), ("exponential", 1e-8)):
        p = problem.replace(options=options(rtol, method))
        result = walk(p, q0, dq0, STEPS)
        wall = min(_timed_walk(p, q0, dq0) for _ in range(5))
        evals = walk_evaluations(p, q0, dq0, result)
        rhs = evals * rhs_ns * 1e-9
        imp = STEPS * impact_ns * 1e-9
        if method == "dopri5":
            # per phase: 2 evaluations at its start, 6 per attempted step (first same as last), and 1
            # at the event (its statistics through a whole evaluation, ``swing.current``)
            steps, rest = divmod(evals - 3 * STEPS, 6)
            stepping = (f"{'' if rest == 0 else 'about '}{steps} Dopri5 steps ({wall / steps * 1e6:.2f} us each), "
                        "the rest (stepping, error norm, events, dense output, records)")
        elif method == "bdf":
            stepping = ("the rest (Newton iterations, LU of the iteration matrix, divided differences, error "
                        "norm, events on the interpolant, records)")
        else:
            stepping = ("the rest (the fast modes' search, the stages' arithmetic on them for the step and its "
                        "two halves, error norm, events on the interpolant, records)")
        jacobians = " (its Jacobians' by differences included)" if method != "dopri5" else ""
        print(f"{method} rtol {rtol:.0e}: walk {wall * 1e3:.1f} ms, "
              f"{evals} RHS evaluations{jacobians} = {rhs / wall:.0%} of the time, "
              f"impacts {imp / wall:.1%}, {stepping} {1 - (rhs + imp) / wall:.0%}")


def _timed_walk(problem, q0, dq0):
    t = time.perf_counter()
    walk(problem, q0, dq0, STEPS)
    return time.perf_counter() - t


if __name__ == "__main__":
    main()
