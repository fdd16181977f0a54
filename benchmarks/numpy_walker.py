"""The benchmark's walker in plain NumPy: what a SciPy user would write (``scipy_walk.py`` drives it).

The package has one compiled path only, so the SciPy baseline's right-hand side lives here:
the same model, controller and impact map as ``hybridgait``, written with NumPy arrays and
``np.linalg.solve`` as the package's own NumPy code was before the compiled core (commit
``d502d21``: ``model/kernels.py``, ``model/impact.py``, ``control/regularization.py``,
``control/geometric_pid.py``, ``control/metric.py``, ``sim/hybrid.py``). It reads only the
robot's constant arrays and the controller's parameters from the package's objects:

* plant: ``M(q) q'' + C(q, q') q' = G(q) + B u`` with ``M_ij = W_ij cos(q_i - q_j) + J_ij``,
  ``C_ij = W_ij sin(q_i - q_j) q'_j``, ``G_i = g w_i sin(q_i - slope)``;
* controller: feedback regularization on the nominal model of the geometric PID with the
  paper's metric (or the identity), outputs ``y = H0 q - a`` (constant virtual constraints);
* impact: the floating-tree impact with the hip-based moments
  ``W_h = A_h^T diag(m) A_h``, ``w_h = A_h^T m``, ``A_h = A - 1 hip^T``, then the relabelling.

    python benchmarks/numpy_walker.py    # its agreement with the package (RHS and a 30-step walk)
"""

import numpy as np


# -- the plant ------------------------------------------------------------------------------------

def mass_matrix(W, J, q):
    d = q.reshape(-1, 1) - q.reshape(1, -1)
    return W * np.cos(d) + J


def coriolis(W, q, dq):
    """``C(q, dq)`` such that ``C @ dq`` is the vector of centripetal forces."""
    d = q.reshape(-1, 1) - q.reshape(1, -1)
    return W * np.sin(d) * dq.reshape(1, -1)


def gravity(w, g, slope, q):
    return g * w * np.sin(q - slope)


def point_jacobian(a, q):
    """``d p / d q`` (2 x n) of the point ``sum_i a_i (sin q_i, cos q_i)``."""
    return np.vstack((a * np.cos(q), -a * np.sin(q)))


def point_velocity(a, q, dq):
    return point_jacobian(a, q) @ dq


class Model:
    """A ``PlanarBiped``'s manipulator terms in NumPy (its constant arrays copied)."""

    def __init__(self, robot):
        self.n = robot.n
        self.W, self.w, self.J, self.B = (np.array(a, float) for a in (robot.W, robot.w, robot.J, robot.B))
        self.A, self.masses = np.array(robot.coefficients, float), np.array(robot.masses, float)
        self.hip, self.swing_foot = np.array(robot.hip, float), np.array(robot.swing_foot, float)
        self.relabel = np.array(robot.relabel, float)
        self.g, self.slope = float(robot.g), float(robot.slope)
        self.parameters = dict(robot.parameters)

    def mass_matrix(self, q):
        return mass_matrix(self.W, self.J, q)

    def coriolis(self, q, dq):
        return coriolis(self.W, q, dq)

    def gravity(self, q):
        return gravity(self.w, self.g, self.slope, q)

    def acceleration(self, q, dq, u):
        rhs = self.gravity(q) + self.B @ u - self.coriolis(q, dq) @ dq
        return np.linalg.solve(self.mass_matrix(q), rhs)


# -- the controller -------------------------------------------------------------------------------

def output_torque(nominal, H, q, dq, eddot_des):
    """Torques giving the outputs ``H q`` the acceleration ``eddot_des`` on the nominal model."""
    M = nominal.mass_matrix(q)
    drift = nominal.gravity(q) - nominal.coriolis(q, dq) @ dq
    Minv_drift, Minv_B = np.split(np.linalg.solve(M, np.column_stack((drift, nominal.B))), [1], axis=1)
    return np.linalg.solve(H @ Minv_B, eddot_des - H @ Minv_drift[:, 0])


def paper_metric_and_connection(p, q, dq):
    """``(I_e, Gamma)`` of the paper's metric at ``(q, dq)``, ``p = (m, M_H, M_T, l, r)``."""
    m, M_H, M_T, l, r = p
    alpha, beta = 2.0 * (q[0] - q[2]), 2.0 * (q[0] - q[1])
    dalpha, dbeta = 2.0 * (dq[0] - dq[2]), 2.0 * (dq[0] - dq[1])
    D = 4.0 * M_H + 2.0 * M_T * (1.0 - np.cos(alpha)) + m * (3.0 - 2.0 * np.cos(beta))
    dD = 2.0 * M_T * np.sin(alpha) * dalpha + 2.0 * m * np.sin(beta) * dbeta
    s = m * l * l * np.sin(beta) * dalpha - M_T * r * r * np.sin(alpha) * dbeta
    I_e = np.array([[D * l * l, 0.0], [0.0, D * r * r]])
    Gamma = np.array([[0.5 * dD / D, s / (D * l * l)],
                      [-s / (D * r * r), 0.5 * dD / D]])
    return I_e, Gamma


class GeometricPID:
    """The package's ``GeometricPID`` (constant outputs, paper or identity metric) in NumPy."""

    def __init__(self, controller, limits=None):
        outputs = controller.outputs
        if outputs.kind != "constant":
            raise ValueError("the NumPy walker has constant outputs only")
        self.nominal = Model(controller.nominal)
        self.H, self.ref = np.array(outputs.H0, float), np.array(outputs.coefficients[:, 0], float)
        self.kp, self.kd, self.ki = float(controller.kp), float(controller.kd), float(controller.ki)
        self.metric = controller.metric
        self.reset = controller.integral_at_impact == "reset"
        self.n_states = controller.n_states
        p = self.nominal.parameters
        self._p = (p["m"], p["M_H"], p["M_T"], p["l"], p["r"]) if self.metric == "paper" else None
        limit = None if limits is None else limits.torque_limit
        if limit is not None and not limits.saturate:
            raise ValueError("the NumPy walker clips torques only (no torque-limit event)")
        self.torque_limit = limit

    def output_error(self, q, dq):
        return self.H @ q - self.ref, self.H @ dq

    def _geometry(self, q, dq, e):
        if self.metric == "paper":
            I_e, Gamma = paper_metric_and_connection(self._p, q, dq)
        else:
            I_e, Gamma = np.eye(len(e)), np.zeros((len(e), len(e)))
        return np.linalg.solve(I_e, np.sin(e)), Gamma

    def desired_acceleration(self, q, dq, e, de, z):
        eta, Gamma = self._geometry(q, dq, e)
        acc = -Gamma @ de - self.kp * eta - self.kd * de
        if self.n_states:
            acc = acc - self.ki * z
        return acc

    def torque(self, q, dq, z):
        e, de = self.output_error(q, dq)
        u = output_torque(self.nominal, self.H, q, dq, self.desired_acceleration(q, dq, e, de, z))
        if self.torque_limit is not None:
            u = np.clip(u, -self.torque_limit, self.torque_limit)
        return u

    def state_rate(self, q, dq, z):
        if not self.n_states:
            return np.zeros(0)
        e = self.H @ q - self.ref
        eta, Gamma = self._geometry(q, dq, e)
        return eta - Gamma @ z

    def states_after_impact(self, z):
        return np.zeros_like(z) if self.reset else z


# -- the closed loop, the events, the impact ------------------------------------------------------

def impact_map(plant, q, dq):
    """``(q+, dq+, impulse)``: the rigid impact at ``(q, dq)``, then the relabelling."""
    n = plant.n
    A_h = plant.A - plant.hip
    W_h, w_h, total = A_h.T @ (plant.masses[:, None] * A_h), A_h.T @ plant.masses, float(np.sum(plant.masses))
    D = np.zeros((n + 2, n + 2))
    D[:n, :n] = mass_matrix(W_h, plant.J, q)
    D[:n, n:] = (w_h * np.vstack((np.cos(q), -np.sin(q)))).T
    D[n:, :n] = D[:n, n:].T
    D[n:, n:] = np.eye(2) * total
    E = np.hstack((point_jacobian(plant.swing_foot - plant.hip, q), np.eye(2)))
    dqe_minus = np.concatenate((dq, point_velocity(plant.hip, q, dq)))
    kkt = np.zeros((n + 4, n + 4))
    kkt[:n + 2, :n + 2] = D
    kkt[:n + 2, n + 2:] = -E.T
    kkt[n + 2:, :n + 2] = E
    sol = np.linalg.solve(kkt, np.concatenate((D @ dqe_minus, np.zeros(2))))
    R = plant.relabel
    return R @ q, R @ sol[:n], sol[n + 2:]


class NumpyWalker:
    """A ``WalkProblem`` (switching guard) in NumPy: ``f(t, x)``, the two guards, the impact."""

    def __init__(self, problem):
        if problem.guard.kind != "switch":
            raise ValueError("the NumPy walker ends a step on a switching guard only")
        self.plant = Model(problem.plant)
        self.controller = GeometricPID(problem.controller, problem.limits)
        self.n = self.plant.n
        self.phase, self.switch_value = np.array(problem.guard.phase, float), float(problem.guard.value)
        self.fall_hip_height = problem.options.fall_hip_height
        self.max_step_time = problem.options.max_step_time

    def f(self, t, x):
        """``x' = f(t, x)`` for ``x = (q, dq, z)``: the plant driven by the controller."""
        n, plant, controller = self.n, self.plant, self.controller
        q, dq, z = x[:n], x[n:2 * n], x[2 * n:]
        u = controller.torque(q, dq, z)
        return np.concatenate((dq, plant.acceleration(q, dq, u), controller.state_rate(q, dq, z)))

    def switching(self, x):
        return float(self.phase @ x[:self.n]) - self.switch_value

    def ground_clearance(self, x):
        c = np.cos(x[:self.n])
        return min(float(self.plant.hip @ c) - self.fall_hip_height, float(np.min(self.plant.A @ c)))

    def impact(self, x_minus):
        """The post-impact swing state ``(q+, dq+, z+)``."""
        n = self.n
        q_plus, dq_plus, _ = impact_map(self.plant, x_minus[:n], x_minus[n:2 * n])
        return np.concatenate((q_plus, dq_plus, self.controller.states_after_impact(x_minus[2 * n:])))


def main():
    """Agreement with the package: the right-hand side and torques at perturbed states against
    the compiled kernels, the impact map against ``PlanarBiped.impact``, and the 30-step walk
    (SciPy DOP853 at ``rtol = 1e-12``) against the package's walk at ``rtol = 1e-13``."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from scenario import STEPS, options, paper_fig4
    from scipy_walk import scipy_walk
    from hybridgait import walk
    from hybridgait.sim.vector_field import vector_field

    problem, q0, dq0 = paper_fig4()
    walker = NumpyWalker(problem)
    tight = walk(problem.replace(options=options(1e-13)), q0, dq0, STEPS)
    X = np.array([problem.initial_state(q0, dq0)] + [np.concatenate((s.pre_q, s.pre_dq, s.pre_z)) for s in tight.steps]
                 + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in tight.steps])
    F, U = vector_field(problem, X)
    n = problem.n
    f_err = max(np.max(np.abs(walker.f(0.0, x) - f) / (1 + np.abs(f))) for x, f in zip(X, F))
    u_err = max(np.max(np.abs(walker.controller.torque(x[:n], x[n:2 * n], x[2 * n:]) - u) / (1 + np.abs(u)))
                for x, u in zip(X, U))
    i_err = 0.0
    for s in tight.steps:
        q, dq, _ = impact_map(walker.plant, s.pre_q, s.pre_dq)
        i_err = max(i_err, np.max(np.abs(q - s.post_q)), np.max(np.abs(dq - s.post_dq)))
    print(f"right-hand side at {len(X)} states of the walk: largest difference {f_err:.1e} (relative), "
          f"torques {u_err:.1e}; impact map at 30 pre-impact states: {i_err:.1e}")
    ref_states = np.array([np.concatenate((s.pre_q, s.pre_dq, s.pre_z)) for s in tight.steps])
    for method, rtol in (("DOP853", 1e-12), ("RK45", 1e-12)):
        times, states, _ = scipy_walk(problem, problem.initial_state(q0, dq0), STEPS, method, rtol, rtol / 10)
        err = np.inf if len(times) != STEPS else max(np.max(np.abs(times - tight.step_times())),
                                                      np.max(np.abs(states - ref_states)))
        print(f"30-step walk, SciPy {method} at rtol {rtol:.0e} on the NumPy walker against the package's walk "
              f"at rtol 1e-13: {len(times)} steps, largest difference in step times and pre-impact states {err:.1e}")


if __name__ == "__main__":
    main()
