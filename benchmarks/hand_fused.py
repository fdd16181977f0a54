"""One closed-loop evaluation of the paper's walker: written by hand for it, against the package's.

    python benchmarks/hand_fused.py

The walker is ``scenario.paper_fig4()`` with the identity metric (the geometric PID on ``sin y``)
and the plant's torso 1.5 times the model's (Fig. 5's robot: the plant and the controller's
model differ). ``hand_rhs`` is its closed loop written by hand for this robot only: the sines
and cosines once, the outputs ``(q3 - q3_ref, q1 + q2)`` and their Jacobian as constants, the
PID inlined, each arrow-shaped mass matrix (the swing leg and the torso couple only through the
stance leg) solved by its Schur complement on the stance leg's pivot, the 2 x 2 decoupling
matrix by Cramer's rule, the plant's and the model's rows read as the package keeps them. It is
checked against the package's right-hand side at the walk's start (to 1e-12), then each is
timed in a tight compiled loop (the best of 7 loops of 200,000 calls; the package's two by
``swing_kernels.kernel_ns``): the package's generic
closed loop (``swing.swing_rhs``), its generated one for the robot's structure (``sim.fused``,
what walks run), and this one. RABBIT's generic and generated closed loops are timed beside.
"""

import sys
import time
from math import cos, sin
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))

from scenario import paper_fig4, rabbit  # noqa: E402
from swing_kernels import GENERIC, RHS, kernel_ns  # noqa: E402

from hybridgait.control import GeometricPID, paper_outputs  # noqa: E402
from hybridgait.control.geometric_pid import GEOMETRIC  # noqa: E402
from hybridgait.model.kernels import ROBOT  # noqa: E402
from hybridgait.sim.problem import SWING_HOOKS  # noqa: E402
from hybridgait.sim.swing import PROBLEM  # noqa: E402

CALLS = 200_000


@njit(_nrt=False, inline="always")
def _arrow(P, s0, c0, s1, c1, s2, c2, dq0, dq1, dq2):
    """``(M00, M01, M02, M11, M22, f0, f1, f2)`` of the three-link walker's row ``P``: ``M12 = 0``."""
    W, J, w = ROBOT.W(P), ROBOT.J(P), ROBOT.w(P)
    g = ROBOT.g(P)
    gc, gs = g * ROBOT.cos_slope(P), g * ROBOT.sin_slope(P)
    c01, s01 = c0 * c1 + s0 * s1, s0 * c1 - c0 * s1
    c02, s02 = c0 * c2 + s0 * s2, s0 * c2 - c0 * s2
    M00, M11, M22 = W[0, 0] + J[0, 0], W[1, 1] + J[1, 1], W[2, 2] + J[2, 2]
    M01, M02 = W[0, 1] * c01 + J[0, 1], W[0, 2] * c02 + J[0, 2]
    f0 = w[0] * (gc * s0 - gs * c0) - W[0, 1] * s01 * dq1 * dq1 - W[0, 2] * s02 * dq2 * dq2
    f1 = w[1] * (gc * s1 - gs * c1) + W[1, 0] * s01 * dq0 * dq0
    f2 = w[2] * (gc * s2 - gs * c2) + W[2, 0] * s02 * dq0 * dq0
    return M00, M01, M02, M11, M22, f0, f1, f2


@njit(_nrt=False, inline="always")
def _arrow_solve(M00, M01, M02, M11, M22, b0, b1, b2):
    """``M x = b`` for the arrow ``M`` (``M12 = 0``), eliminating the swing leg and the torso:
    the stance leg's pivot is the Schur complement ``M00 - M01^2 / M11 - M02^2 / M22``."""
    r1, r2 = M01 / M11, M02 / M22
    x0 = (b0 - r1 * b1 - r2 * b2) / (M00 - r1 * M01 - r2 * M02)
    return x0, (b1 - M01 * x0) / M11, (b2 - M02 * x0) / M22


@njit(_nrt=False)
def hand_rhs(data, x, out, torso_ref):
    s0, c0, s1, c1, s2, c2 = sin(x[0]), cos(x[0]), sin(x[1]), cos(x[1]), sin(x[2]), cos(x[2])
    dq0, dq1, dq2 = x[3], x[4], x[5]
    G = PROBLEM.params(data)
    kp, kd, ki = GEOMETRIC.kp(G), GEOMETRIC.kd(G), GEOMETRIC.ki(G)
    y0, y1, dy0, dy1 = x[2] - torso_ref, x[0] + x[1], dq2, dq0 + dq1       # Jy = [[0, 0, 1], [1, 1, 0]]
    e0, e1 = sin(y0), sin(y1)
    v0 = -kp * e0 - kd * dy0 - ki * x[6]
    v1 = -kp * e1 - kd * dy1 - ki * x[7]
    N = PROBLEM.nominal(data)
    M00, M01, M02, M11, M22, f0, f1, f2 = _arrow(N, s0, c0, s1, c1, s2, c2, dq0, dq1, dq2)
    B = ROBOT.B(N)
    a0, a1, a2 = _arrow_solve(M00, M01, M02, M11, M22, f0, f1, f2)
    p0, p1, p2 = _arrow_solve(M00, M01, M02, M11, M22, B[0, 0], B[1, 0], B[2, 0])
    t0, t1, t2 = _arrow_solve(M00, M01, M02, M11, M22, B[0, 1], B[1, 1], B[2, 1])
    A00, A01, A10, A11 = p2, t2, p0 + p1, t0 + t1                          # Jy M^-1 B
    r0, r1 = v0 - a2, v1 - (a0 + a1)
    det = A00 * A11 - A01 * A10
    u0, u1 = (A11 * r0 - A01 * r1) / det, (A00 * r1 - A10 * r0) / det
    P = PROBLEM.plant(data)
    M00, M01, M02, M11, M22, f0, f1, f2 = _arrow(P, s0, c0, s1, c1, s2, c2, dq0, dq1, dq2)
    B = ROBOT.B(P)
    q0, q1, q2 = _arrow_solve(M00, M01, M02, M11, M22, f0 + B[0, 0] * u0 + B[0, 1] * u1,
                              f1 + B[1, 0] * u0 + B[1, 1] * u1, f2 + B[2, 0] * u0 + B[2, 1] * u1)
    out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7] = dq0, dq1, dq2, q0, q1, q2, e0, e1


@njit(_nrt=False)
def _hand_loop(data, x, out, torso_ref, calls):
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        hand_rhs(data, x, out, torso_ref)
        acc += out[4]
    return acc


def _best_ns(run):
    run(10)
    times = []
    for _ in range(7):
        t = time.perf_counter()
        run(CALLS)
        times.append(time.perf_counter() - t)
    return min(times) / CALLS * 1e9


def main():
    torso_ref = np.radians(110.0)
    base, q0, dq0 = paper_fig4(torso_multiplier=1.5)
    problem = base.replace(controller=GeometricPID(base.controller.nominal, paper_outputs(torso_ref), kp=1500.0,
                                                   kd=1250.0, ki=120.0, metric="identity"))
    x = problem.initial_state(q0, dq0)
    x[6:] = [0.01, -0.02]
    expected, mine = np.empty(x.size), np.empty(x.size)
    SWING_HOOKS.rhs(problem.system(), 0.0, x, expected)
    hand_rhs(problem.data, x, mine, torso_ref)
    error = np.abs(mine - expected).max() / np.abs(expected).max()
    assert error < 1e-12, f"the hand-written closed loop is not the package's: {error:.1e}"
    out = np.empty(x.size)
    rows = [("generic (swing.swing_rhs)", kernel_ns(problem, GENERIC, x, CALLS)),
            ("generated for the robot (sim.fused)", kernel_ns(problem, RHS, x, CALLS)),
            ("written by hand for this robot", _best_ns(lambda k: _hand_loop(problem.data, x.copy(), out, torso_ref,
                                                                              k)))]
    hand = rows[-1][1]
    print(f"the paper's walker (identity metric, torso x1.5), one closed-loop evaluation "
          f"(agree to {error:.0e}):")
    for name, ns in rows:
        print(f"  {name:38s} {ns:6.0f} ns  {ns / hand:4.2f}x the hand-written")
    five, q5, dq5 = rabbit()
    x5 = five.initial_state(q5, dq5)
    generic5, fused5 = kernel_ns(five, GENERIC, x5, CALLS), kernel_ns(five, RHS, x5, CALLS)
    print(f"RABBIT (5 links, 4 actuators, input-output linearization): generic {generic5:.0f} ns, generated "
          f"{fused5:.0f} ns ({generic5 / fused5:.2f}x faster)")


if __name__ == "__main__":
    main()
