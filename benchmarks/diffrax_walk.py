"""What a JAX user would write: the same closed loop in ``jax.numpy``, diffrax ``Dopri5`` with
terminal events, ``jax.vmap`` over the walkers, one ``diffeqsolve`` per step.

A port of ``hybridgait.model.kernels`` (plant and impact map), ``control.regularization`` and
``control.geometric_pid`` with the paper's metric (controller) for the benchmark's walker
only (three links, constant outputs, a switching guard); float64 throughout. It reads the
robot's constant arrays (``W``, ``w``, ``J``, ``B``, the coefficient rows, the hip and foot
rows, ``R``) from the problem's plant and nominal model, and forms the impact's floating-base
moments ``W_h = A_h^T diag(m) A_h``, ``w_h = A_h^T m`` with ``A_h = A - 1 hip^T``.
"""

import jax

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_platforms", "cpu")

import diffrax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import optimistix as optx  # noqa: E402


def _mass_matrix(W, J, q):
    return W * jnp.cos(q[:, None] - q[None, :]) + J


def _drift(W, w, g, slope, q, dq):
    return g * w * jnp.sin(q - slope) - (W * jnp.sin(q[:, None] - q[None, :]) * dq[None, :]) @ dq


def make_walk(problem, rtol, atol):
    """A jitted ``step(x) -> (x_plus, x_minus, t_step)`` for a batch of swing states ``x`` (N, 8)
    of ``problem`` (a ``WalkProblem``: its plant, controller, guard; its options' step time
    limit and fall height)."""
    plant, controller, guard = problem.plant, problem.controller, problem.guard
    outputs, nom = controller.outputs, controller.nominal
    if (plant.n != 3 or outputs.kind != "constant" or controller.metric != "paper" or guard.kind != "switch"
            or problem.limits.torque_limit is not None):
        raise ValueError("the diffrax port is of the benchmark's walker only: three links, constant outputs, "
                         "the paper's metric, a switching guard, no torque limit")
    P = {k: jnp.asarray(v) for k, v in dict(W=plant.W, w=plant.w, J=plant.J, B=plant.B, A=plant.coefficients,
                                            hip=plant.hip, foot=plant.swing_foot, R=plant.relabel).items()}
    Wn, wn, Jn, Bn = (jnp.asarray(a) for a in (nom.W, nom.w, nom.J, nom.B))
    A_h = plant.coefficients - plant.hip
    W_h, w_h = jnp.asarray(A_h.T @ (plant.masses[:, None] * A_h)), jnp.asarray(A_h.T @ plant.masses)
    total_mass = float(plant.masses.sum())
    H, ref = jnp.asarray(outputs.H0), jnp.asarray(outputs.coefficients[:, 0])
    kp, kd, ki = controller.kp, controller.kd, controller.ki
    reset = controller.integral_at_impact == "reset"
    m, M_H, M_T, l, r = (nom.parameters[k] for k in ("m", "M_H", "M_T", "l", "r"))
    g, slope, gn, slope_n = plant.g, plant.slope, nom.g, nom.slope
    phase, switch_value = jnp.asarray(guard.phase), guard.value
    max_step_time, fall_hip_height = problem.options.max_step_time, problem.options.fall_hip_height

    def rhs(t, x, args):
        q, dq, z = x[:3], x[3:6], x[6:]
        e, de = H @ q - ref, H @ dq
        alpha, beta = 2 * (q[0] - q[2]), 2 * (q[0] - q[1])
        dalpha, dbeta = 2 * (dq[0] - dq[2]), 2 * (dq[0] - dq[1])
        D = 4 * M_H + 2 * M_T * (1 - jnp.cos(alpha)) + m * (3 - 2 * jnp.cos(beta))
        dD = 2 * M_T * jnp.sin(alpha) * dalpha + 2 * m * jnp.sin(beta) * dbeta
        s = m * l * l * jnp.sin(beta) * dalpha - M_T * r * r * jnp.sin(alpha) * dbeta
        eta = jnp.array([jnp.sin(e[0]) / (D * l * l), jnp.sin(e[1]) / (D * r * r)])
        Gamma = jnp.array([[0.5 * dD / D, s / (D * l * l)], [-s / (D * r * r), 0.5 * dD / D]])
        eddot = -Gamma @ de - kp * eta - kd * de - ki * z
        X = jnp.linalg.solve(_mass_matrix(Wn, Jn, q), jnp.column_stack((_drift(Wn, wn, gn, slope_n, q, dq), Bn)))
        u = jnp.linalg.solve(H @ X[:, 1:], eddot - H @ X[:, 0])
        acc = jnp.linalg.solve(_mass_matrix(P["W"], P["J"], q), _drift(P["W"], P["w"], g, slope, q, dq) + P["B"] @ u)
        return jnp.concatenate((dq, acc, eta - Gamma @ z))

    def switching(t, y, args, **kwargs):
        return phase @ y[:3] - switch_value

    def ground_clearance(t, y, args, **kwargs):
        c = jnp.cos(y[:3])
        return jnp.minimum(P["hip"] @ c - fall_hip_height, jnp.min(P["A"] @ c))

    def impact(x):
        q, dq = x[:3], x[3:6]
        c, s = jnp.cos(q), jnp.sin(q)
        D = jnp.zeros((5, 5))
        D = D.at[:3, :3].set(_mass_matrix(W_h, P["J"], q))
        D = D.at[:3, 3].set(w_h * c).at[:3, 4].set(-w_h * s)
        D = D.at[3, :3].set(w_h * c).at[4, :3].set(-w_h * s)
        D = D.at[3, 3].set(total_mass).at[4, 4].set(total_mass)
        a = P["foot"] - P["hip"]
        E = jnp.zeros((2, 5)).at[0, :3].set(a * c).at[1, :3].set(-a * s).at[0, 3].set(1.0).at[1, 4].set(1.0)
        K = jnp.zeros((7, 7)).at[:5, :5].set(D).at[:5, 5:].set(-E.T).at[5:, :5].set(E)
        dqe = jnp.concatenate((dq, jnp.array([P["hip"] @ (c * dq), -P["hip"] @ (s * dq)])))
        sol = jnp.linalg.solve(K, jnp.concatenate((D @ dqe, jnp.zeros(2))))
        z = jnp.zeros_like(x[6:]) if reset else x[6:]
        return jnp.concatenate((P["R"] @ q, P["R"] @ sol[:3], z))

    event = diffrax.Event(cond_fn=(switching, ground_clearance), root_finder=optx.Newton(rtol=1e-12, atol=1e-12))

    def one(x):
        sol = diffrax.diffeqsolve(diffrax.ODETerm(rhs), diffrax.Dopri5(), 0.0, max_step_time, None, x,
                                  stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol),
                                  event=event, saveat=diffrax.SaveAt(t1=True), max_steps=100_000)
        x_minus = sol.ys[-1]
        return impact(x_minus), x_minus, sol.ts[-1]

    return jax.jit(jax.vmap(one))


def diffrax_walk_batch(step, x0, steps):
    """``(step_times (N, steps), pre_impact_states (N, steps, 8))`` from swing states ``x0`` (N, 8),
    with ``step = make_walk(...)``."""
    x = jnp.asarray(x0)
    times, states = [], []
    for _ in range(steps):
        x, x_minus, t = step(x)
        times.append(t)
        states.append(x_minus)
    return np.asarray(jnp.stack(times, axis=1)), np.asarray(jnp.stack(states, axis=1))
