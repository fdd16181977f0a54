"""An independent walk of the three-link walker for the tests: NumPy right-hand side, SciPy
``solve_ivp`` with its own event location, and an impact map, all written here.

The model is the Westervelt et al. book's printed one (``dynamics_three_link.m``,
``transition_three_link.m``) with the paper's parameters; the controllers' laws are written
again from the papers' equations (geometric PID on ``sin q_e`` or with the paper's ``I_e`` and
``Gamma``, PD, the Bhat-Bernstein finite-time law), regularized by NumPy solves. Nothing
here calls the package's kernels: only its result types are compared with.
"""

import numpy as np
from scipy.integrate import solve_ivp

H = np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
B = np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]])


def model(p, g, slope):
    """``(D(q), h(q, dq) = C dq + G_book)`` with gravity tilted by ``slope`` (uphill positive):
    the book's terms with every ``sin(q_i)`` of gravity replaced by ``sin(q_i - slope)``."""
    m, Mh, Mt, L, r = p["m"], p["M_H"], p["M_T"], p["l"], p["r"]

    def D(q):
        th1, th2, th3 = q
        return np.array([[5 / 4 * m * r**2 + Mh * r**2 + r**2 * Mt, -1 / 2 * r**2 * np.cos(th1 - th2) * m,
                          Mt * r * L * np.cos(th3 - th1)],
                         [-1 / 2 * r**2 * np.cos(th1 - th2) * m, 1 / 4 * m * r**2, 0.0],
                         [Mt * r * L * np.cos(th3 - th1), 0.0, L**2 * Mt]])

    def h(q, dq):
        th1, th2, th3 = q - slope
        a1, a2, a3 = q
        d1, d2, d3 = dq
        C = np.array([[0.0, -1 / 2 * r**2 * np.sin(a1 - a2) * m * d2, -Mt * r * L * np.sin(a3 - a1) * d3],
                      [1 / 2 * r**2 * np.sin(a1 - a2) * m * d1, 0.0, 0.0],
                      [Mt * r * L * np.sin(a3 - a1) * d1, 0.0, 0.0]])
        G = np.array([-3 / 2 * r * np.sin(th1) * m * g - r * np.sin(th1) * Mh * g - r * np.sin(th1) * Mt * g,
                      1 / 2 * r * np.sin(th2) * m * g, -L * np.sin(th3) * Mt * g])
        return C @ dq + G

    return D, h


def impact(p, q, dq):
    """``transition_three_link.m``: post-impact, relabelled ``(q+, dq+)``, impulse, and the old
    stance foot's normal velocity after the impact."""
    m, Mh, Mt, L, r = p["m"], p["M_H"], p["M_T"], p["l"], p["r"]
    th1, th2, th3 = q
    De = np.zeros((5, 5))
    De[0, 0] = 1 / 4 * r**2 * (5 * m + 4 * Mh + 4 * Mt)
    De[0, 1] = De[1, 0] = -1 / 2 * r**2 * m * np.cos(th1 - th2)
    De[0, 2] = De[2, 0] = r * L * Mt * np.cos(th3 - th1)
    De[0, 3] = De[3, 0] = 1 / 2 * r * np.cos(th1) * (3 * m + 2 * Mh + 2 * Mt)
    De[0, 4] = De[4, 0] = -1 / 2 * r * np.sin(th1) * (3 * m + 2 * Mh + 2 * Mt)
    De[1, 1] = 1 / 4 * r**2 * m
    De[1, 3] = De[3, 1] = -1 / 2 * m * r * np.cos(th2)
    De[1, 4] = De[4, 1] = 1 / 2 * r * np.sin(th2) * m
    De[2, 2] = L**2 * Mt
    De[2, 3] = De[3, 2] = L * np.cos(th3) * Mt
    De[2, 4] = De[4, 2] = -Mt * L * np.sin(th3)
    De[3, 3] = De[4, 4] = 2 * m + Mh + Mt
    E = np.zeros((2, 5))
    E[0, 0], E[0, 1], E[0, 3] = r * np.cos(th1), -r * np.cos(th2), 1.0
    E[1, 0], E[1, 1], E[1, 4] = -r * np.sin(th1), r * np.sin(th2), 1.0
    # the book's coordinates put the stance foot at the floating base (x, y): it is at rest before
    sol = np.linalg.solve(np.block([[De, -E.T], [E, np.zeros((2, 2))]]),
                          np.concatenate((De @ np.concatenate((dq, [0.0, 0.0])), [0.0, 0.0])))
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    return R @ q, R @ sol[:3], sol[5:7], sol[4]


def paper_metric(p, q, dq):
    """The paper's ``I_e`` and ``Gamma`` (Section III; ``hybridgait.control.metric`` documents
    the same formulas), written again."""
    m, Mh, Mt, l, r = p["m"], p["M_H"], p["M_T"], p["l"], p["r"]
    al, be = 2 * (q[0] - q[2]), 2 * (q[0] - q[1])
    dal, dbe = 2 * (dq[0] - dq[2]), 2 * (dq[0] - dq[1])
    Dm = 4 * Mh + 2 * Mt * (1 - np.cos(al)) + m * (3 - 2 * np.cos(be))
    dD = 2 * Mt * np.sin(al) * dal + 2 * m * np.sin(be) * dbe
    s = m * l**2 * np.sin(be) * dal - Mt * r**2 * np.sin(al) * dbe
    Ie = np.diag([Dm * l**2, Dm * r**2])
    return Ie, np.linalg.solve(Ie, np.array([[dD * l**2 / 2, s], [-s, dD * r**2 / 2]]))


def law(kind, c, nominal_p, q, dq, e, de, z):
    """``(desired output acceleration, integral state rate)``."""
    if kind == "finite-time":
        a, eps = c["alpha"], c["epsilon"]
        x1, x2 = e, eps * de
        phi = x1 + np.sign(x2) * np.abs(x2) ** (2 - a) / (2 - a)
        return (-np.sign(x2) * np.abs(x2) ** a - np.sign(phi) * np.abs(phi) ** (a / (2 - a))) / eps**2, np.zeros(0)
    if kind == "io-pd":
        return -c["kp"] * e - c["kd"] * de, np.zeros(0)
    if c.get("metric") == "paper":
        Ie, Gamma = paper_metric(nominal_p, q, dq)
        eta = np.linalg.solve(Ie, np.sin(e))
    else:
        Gamma, eta = np.zeros((2, 2)), np.sin(e)
    v = -Gamma @ de - c["kp"] * eta - c["kd"] * de
    if z.size:
        return v - c["ki"] * z, eta - Gamma @ z
    return v, np.zeros(0)


def torque(spec, q, dq, z):
    Dn, hn = model(spec["nominal"], spec["g"], spec["nominal_slope"])
    e, de = H @ q - spec["ref"], H @ dq
    v, dz = law(spec["kind"], spec["gains"], spec["nominal"], q, dq, e, de, z)
    Minv = np.linalg.inv(Dn(q))
    u = np.linalg.solve(H @ Minv @ B, v - H @ Minv @ (-hn(q, dq)))
    if spec.get("torque_limit") is not None and spec.get("saturate", True):
        u = np.clip(u, -spec["torque_limit"], spec["torque_limit"])
    return u, dz


def walk(spec, q0, dq0, steps, rtol=1e-12, atol=1e-12):
    """Steps of ``spec`` (plant and nominal parameters, slopes, kind, gains, references); returns
    ``(outcome, [step dicts], samples of (t, u) per step)``."""
    D, h = model(spec["plant"], spec["g"], spec["slope"])
    n_z = 2 if spec["kind"] == "pid" and spec["gains"]["ki"] else 0
    x = np.concatenate((q0, dq0, np.zeros(n_z)))
    r = spec["plant"]["r"]

    def f(t, x):
        q, dq, z = x[:3], x[3:6], x[6:]
        u, dz = torque(spec, q, dq, z)
        return np.concatenate((dq, np.linalg.solve(D(q), B @ u - h(q, dq)), dz))

    def switching(t, x):
        return x[0] - spec["switch"]
    switching.terminal, switching.direction = True, 1.0

    def fall(t, x):
        P = spec["plant"]
        c = np.cos(x[:3])
        heights = [P["r"] / 2 * c[0], P["r"] * c[0], P["r"] * c[0] - P["r"] / 2 * c[1], P["r"] * c[0] + P["l"] * c[2]]
        return min(P["r"] * c[0] - spec["fall_height"], min(heights))
    fall.terminal, fall.direction = True, -1.0

    def torque_margin(t, x):
        u, _ = torque(spec, x[:3], x[3:6], x[6:])
        return spec["torque_limit"] - np.max(np.abs(u))
    torque_margin.terminal, torque_margin.direction = True, -1.0

    events = [switching, fall]
    if spec.get("torque_limit") is not None and not spec.get("saturate", True):
        events.append(torque_margin)
    records, samples = [], []
    t_walk = 0.0
    for k in range(steps):
        if torque_margin in events and torque_margin(0.0, x) < 0:     # over the limit where the phase starts
            return "torque_limit_exceeded", records, samples
        sol = solve_ivp(f, (0.0, 5.0), x, method="DOP853", rtol=rtol, atol=atol, events=events, dense_output=True)
        ts = np.linspace(0.0, sol.t[-1], 2001)
        samples.append((ts, sol.sol(ts).T))
        if sol.status != 1:
            return "no_impact", records, samples
        fired = [i for i, te in enumerate(sol.t_events) if te.size]
        x_minus = sol.y_events[fired[0]][0]
        t_step = sol.t_events[fired[0]][0]
        if fired[0] == 1:
            return "fell", records, samples
        if fired[0] == 2:
            return "torque_limit_exceeded", records, samples
        q_plus, dq_plus, impulse, vy = impact(spec["plant"], x_minus[:3], x_minus[3:6])
        z_plus = np.zeros(n_z) if spec.get("reset") else x_minus[6:]
        q, dq = x_minus[:3], x_minus[3:6]
        records.append({"step_time": t_step, "t_impact": t_walk + t_step, "pre": x_minus.copy(),
                        "post": np.concatenate((q_plus, dq_plus, z_plus)), "impulse": impulse,
                        "output_error": H @ q - spec["ref"], "output_error_rate": H @ dq,
                        "step_length": r * np.sin(q[0]) - r * np.sin(q[1])})
        t_walk += t_step
        x = np.concatenate((q_plus, dq_plus, z_plus))
        if not impulse[1] > 0:
            return "negative_normal_impulse", records, samples
        if not vy > 0:
            return "stance_foot_stays", records, samples
    return "completed", records, samples
