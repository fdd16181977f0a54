"""A robot's dynamics as CasADi expressions: the simulator's kernels traced on symbols.

Each function below runs the numba kernels' own Python source (``hybridgait.traced``) on CasADi
``SX`` symbols, so the collocation's mass matrix, drift, contact points, stance force and impact
are the simulator's arithmetic, and CasADi differentiates them exactly (first and second
derivatives for IPOPT). ``tests/test_collocation.py`` evaluates them against the compiled
kernels at random states.

The impact is written implicitly, as the kernel's linear system (``kernels.impact_system_into``,
Grizzle, Abba & Plestan 2001) to hold between decision variables, not solved: tracing cannot
pivot, and the implicit form keeps the program sparse.
"""

import casadi as ca
import numpy as np

from ...control.outputs import BEZIER, bezier_value, shape_into
from ...model import kernels
from ...traced import traced


def _call(kernel, *args):
    return traced(kernel, ca.sin, ca.cos)(*args)


def _entries(v, n):
    """The entries of a CasADi column as an object array (what the traced kernels index)."""
    return np.array([v[i] for i in range(n)], dtype=object)


def _column(a):
    return ca.vertcat(*a.ravel().tolist())


def _matrix(a):
    return ca.vertcat(*[ca.horzcat(*row) for row in a])


class SymbolicRobot:
    """The expressions of one robot's row (``PlanarBiped.row``): see the methods."""

    def __init__(self, robot):
        self.robot, self.row = robot, robot.row
        self.n, self.m = robot.n, robot.m

    def _trig(self, q):
        s = np.array([ca.sin(q[i]) for i in range(self.n)], dtype=object)
        c = np.array([ca.cos(q[i]) for i in range(self.n)], dtype=object)
        return s, c

    def manipulator(self, q, dq, u):
        """``(M(q), f)`` with ``f = G(q) - C(q, q') q' + B u``: the dynamics are ``M q'' = f``."""
        n = self.n
        s, c = self._trig(q)
        cd, sd, M, f = (np.empty((n, n), object), np.empty((n, n), object), np.empty((n, n), object),
                        np.empty(n, object))
        _call(kernels.differences_into, s, c, cd, sd)
        _call(kernels.mass_matrix_into, self.row, cd, sd, M)
        _call(kernels.drift_into, self.row, s, c, sd, _entries(dq, n), f)
        rhs = _column(f)
        if self.m:
            rhs = rhs + ca.DM(self.robot.B) @ u
        return _matrix(M), rhs

    def point(self, a, b, q):
        """The position ``(x, y)`` of the point with rows ``a``, ``b`` (``kernels.point_position``)."""
        s, c = self._trig(q)
        return _call(kernels.point_position, np.asarray(a), np.asarray(b), s, c)

    def swing_foot(self, q):
        return self.point(self.robot.swing_foot, self.robot.swing_foot_across, q)

    def hold(self, a, b, rows, q, dq):
        """``(J, bottom)`` of holding the point with rows ``a``, ``b`` on the floor (``rows``
        constraints: ``kernels.hold_jacobian_into``): ``J q'' = bottom``, and ``J q'`` its
        velocity (its normal component for one row)."""
        s, c = self._trig(q)
        J, bottom = np.empty((2, self.n), object), np.empty(2, object)
        _call(kernels.hold_jacobian_into, np.asarray(a), np.asarray(b), s, c, _entries(dq, self.n), rows, 0.0, J,
              bottom)
        return _matrix(J[:rows]), _column(bottom[:rows])

    def momentum(self, q, dq):
        """The walker's linear momentum at rates ``dq`` (``kernels.momentum_into``)."""
        s, c = self._trig(q)
        p = np.empty(2, object)
        _call(kernels.momentum_into, self.row, s, c, _entries(dq, self.n), p)
        return _column(p)

    def stance_force(self, q, dq, ddq):
        """``(F_t, F_n)`` on the stance foot (``kernels.stance_force_into``)."""
        s, c = self._trig(q)
        F = np.empty(2, object)
        _call(kernels.stance_force_into, self.row, s, c, _entries(dq, self.n), _entries(ddq, self.n), F)
        return F[0], F[1]

    def impact(self, q, dq, dq_e_plus, impulse):
        """The impact's residual (zero at the impact of pre-impact ``(q, dq)`` into the extended
        rates ``dq_e_plus`` (``n + 2``: the joints' and the hip's) with the swing foot's impulse
        ``impulse`` (``F_t, F_n``)), the relabelled post-impact state ``(q+, dq+)`` and the old
        stance foot's velocity just after: ``kernels.impact_system_into``, which ``impact_into``
        solves."""
        n, P = self.n, self.row
        s, c = self._trig(q)
        K, rhs, dqe, v = (np.empty((n + 4, n + 4), object), np.empty(n + 4, object), np.empty(n + 2, object),
                          np.empty(2, object))
        _call(kernels.impact_system_into, P, s, c, _entries(dq, n), K, rhs, dqe)
        residual = _matrix(K) @ ca.vertcat(dq_e_plus, impulse) - _column(rhs)
        _call(kernels.old_stance_velocity_into, P, s, c, _entries(dq_e_plus, n + 2), v)
        q_plus, dq_plus = np.empty(n, object), np.empty(n, object)
        _call(kernels.relabel_into, P, _entries(q, n), _entries(dq_e_plus[:n], n), q_plus, dq_plus)
        return residual, _column(q_plus), _column(dq_plus), _column(v)


def outputs(H0, c, a, theta_plus, theta_minus, q, dq, ddq):
    """``(y, y', y'')`` of the Bezier outputs ``y = H0 q - h_d(c q)`` with control points
    ``a`` (p x (M + 1), symbols) between the phases ``theta_plus``, ``theta_minus``
    (``control.outputs.shape_into``, the controllers' own curve)."""
    H0, c = ca.DM(np.atleast_2d(H0)), ca.DM(np.asarray(c, float)).T
    p, d1 = a.shape
    A = np.array([[a[i, k] for k in range(d1)] for i in range(p)], dtype=object)
    h, dh, ddh = (np.empty(p, object) for _ in range(3))
    theta, rate, accel = c @ q, c @ dq, c @ ddq
    _call(shape_into, BEZIER, A, theta, theta_plus, theta_minus, h, dh, ddh)
    y = H0 @ q - _column(h)
    dy = H0 @ dq - _column(dh) * rate
    ddy = H0 @ ddq - _column(ddh) * rate ** 2 - _column(dh) * accel
    return y, dy, ddy


def torque_curve(a, theta_plus, theta_minus, c, q):
    """A motor's torque on its Bezier curve of control points ``a`` (a column of symbols) in the
    phase ``s = (c q - theta+) / (theta- - theta+)`` (``control.outputs.bezier_value``, the
    simulator's own: ``sim.swing._torque_curves_into``)."""
    s = (ca.DM(np.asarray(c, float)).T @ q - theta_plus) / (theta_minus - theta_plus)
    return _call(bezier_value, _entries(a, a.numel()), 0, a.numel(), s)
