"""Virtual constraints: outputs ``y = H0 q - h_d(theta)`` on a phase variable ``theta = c q``.

``h_d`` is one of (Westervelt et al. 2007, ch. 6; the paper uses the first):

* ``constant``: ``h_d = a`` (the paper's ``q_e = (q3 - q3_ref, q1 + q2)`` has ``H0 = [[0, 0, 1],
  [1, 1, 0]]``, ``a = (q3_ref, 0)``);
* ``polynomial``: ``h_d(theta) = sum_k a_k theta^k`` in the raw phase (radians), as the book's
  three-link example writes its outputs;
* ``bezier``: ``h_d(s) = sum_k alpha_k C(M, k) s^k (1 - s)^(M - k)`` in the normalized phase
  ``s = (theta - theta+) / (theta- - theta+)``, 0 at the start of a step and 1 at its end.

Differentiating, with ``h'`` and ``h''`` the derivatives in ``theta``::

    y'  = H0 q' - h'(theta) theta',      y'' = J_y q'' - h''(theta) theta'^2,
    J_y = dy/dq = H0 - h'(theta) c.

``outputs_into`` (compiled) computes ``y``, ``y'``, ``J_y`` and the velocity term
``b = -h'' theta'^2`` that feedback regularization needs; ``VirtualConstraints`` holds the
coefficients (radians) and packs them (``OUTPUTS``). On the zero-dynamics manifold
``Z = {y = 0, y' = 0}`` the configuration is a function of the phase:
``[H0; c] q = [h_d(theta); theta]`` (``zero_dynamics_state``), which needs ``[H0; c]``
invertible (one degree of underactuation).
"""

import numpy as np
from numba import njit, types

from ..kernel import kernel
from ..layout import Layout

_v = types.float64[::1]

CONSTANT, POLYNOMIAL, BEZIER = 0, 1, 2
KINDS = {"constant": CONSTANT, "polynomial": POLYNOMIAL, "bezier": BEZIER}

OUTPUTS = Layout("Outputs", """
    p:int         outputs
    n:int         coordinates
    kind:int      CONSTANT, POLYNOMIAL or BEZIER
    d1:int        coefficients per output
    H0:p,n        y = H0 q - h_d(theta)
    c:n           the phase theta = c q
    a:p,d1        rad, the coefficients of h_d (values, ascending powers, or Bezier control points)
    theta_plus    rad, the phase at the start of a step (Bezier)
    theta_minus   rad, the phase at its end (Bezier)
""")


@njit(cache=True, _nrt=False)
def binomial(n, k):
    b = 1.0
    for j in range(1, k + 1):
        b = b * (n - k + j) / j
    return b


@njit(cache=True, _nrt=False)
def bezier_value(a, start, d1, s):
    """The Bezier curve of the ``d1`` control points ``a[start:start + d1]`` at ``s``:
    ``sum_k a_k C(M, k) s^k (1 - s)^(M - k)``, ``M = d1 - 1``."""
    M, v = d1 - 1, 0.0
    for k in range(d1):
        v += a[start + k] * binomial(M, k) * s ** k * (1.0 - s) ** (M - k)
    return v


@njit(cache=True, _nrt=False)
def shape_into(kind, a, theta, theta_plus, theta_minus, h, dh, ddh):
    """``h_d``, ``dh_d/dtheta`` and ``d^2h_d/dtheta^2`` of every output at ``theta``."""
    p, d1 = a.shape
    if kind == CONSTANT:
        for i in range(p):
            h[i], dh[i], ddh[i] = a[i, 0], 0.0, 0.0
        return
    if kind == POLYNOMIAL:
        for i in range(p):
            v, dv, ddv = a[i, d1 - 1], 0.0, 0.0
            for k in range(d1 - 2, -1, -1):   # Horner, with the derivatives alongside
                ddv = ddv * theta + 2.0 * dv
                dv = dv * theta + v
                v = v * theta + a[i, k]
            h[i], dh[i], ddh[i] = v, dv, ddv
        return
    M = d1 - 1
    scale = 1.0 / (theta_minus - theta_plus)
    s = (theta - theta_plus) * scale
    for i in range(p):
        v, dv, ddv = 0.0, 0.0, 0.0
        for k in range(M + 1):            # Bernstein basis and its first two derivatives
            b = binomial(M, k) * s ** k * (1.0 - s) ** (M - k)
            v += a[i, k] * b
            if k < M:
                dv += M * (a[i, k + 1] - a[i, k]) * binomial(M - 1, k) * s ** k * (1.0 - s) ** (M - 1 - k)
            if k < M - 1:
                ddv += (M * (M - 1) * (a[i, k + 2] - 2.0 * a[i, k + 1] + a[i, k])
                        * binomial(M - 2, k) * s ** k * (1.0 - s) ** (M - 2 - k))
        h[i], dh[i], ddh[i] = v, dv * scale, ddv * scale * scale


@njit(cache=True, _nrt=False)
def outputs_into(O, q, dq, h, dh, ddh, y, dy, Jy, bias):
    """``y``, ``y'``, ``J_y`` and ``b = -h'' theta'^2`` at ``(q, q')`` of the outputs row ``O``
    (``h``, ``dh``, ``ddh`` scratch)."""
    H0, c = OUTPUTS.H0(O), OUTPUTS.c(O)
    p, n = H0.shape
    theta, dtheta = 0.0, 0.0
    for j in range(n):
        theta += c[j] * q[j]
        dtheta += c[j] * dq[j]
    shape_into(OUTPUTS.kind(O), OUTPUTS.a(O), theta, OUTPUTS.theta_plus(O), OUTPUTS.theta_minus(O), h, dh, ddh)
    for i in range(p):
        a, b = -h[i], 0.0
        for j in range(n):
            a += H0[i, j] * q[j]
            b += H0[i, j] * dq[j]
            Jy[i, j] = H0[i, j] - dh[i] * c[j]
        y[i], dy[i] = a, b - dh[i] * dtheta
        bias[i] = -ddh[i] * dtheta * dtheta


class VirtualConstraints:
    """Outputs ``y = H0 q - h_d(c q)``; ``coefficients`` (p, k) in radians (see the module notes).

    ``kind`` "constant" (``coefficients`` one column), "polynomial" (ascending powers of the raw
    phase) or "bezier" (control points, with ``theta_plus`` < or > ``theta_minus`` the phase at
    the start and the end of a step).
    """

    def __init__(self, H0, phase, kind="constant", coefficients=None, theta_plus=0.0, theta_minus=1.0):
        self.H0 = np.atleast_2d(np.asarray(H0, dtype=float))
        self.phase = np.asarray(phase, dtype=float).reshape(-1)
        if kind not in KINDS:
            raise ValueError(f"outputs kind must be one of {', '.join(KINDS)}, got {kind!r}")
        self.kind = kind
        p, n = self.H0.shape
        if self.phase.size != n:
            raise ValueError(f"the phase has {self.phase.size} entries, the outputs {n} columns")
        a = np.zeros((p, 1)) if coefficients is None else np.atleast_2d(np.asarray(coefficients, dtype=float))
        if kind == "constant" and a.ndim == 2 and a.shape == (1, p) and p > 1:
            a = a.T
        if a.shape[0] != p:
            raise ValueError(f"{a.shape[0]} rows of coefficients for {p} outputs")
        if kind == "bezier" and a.shape[1] < 2:
            raise ValueError("a Bezier curve needs at least two control points")
        if kind == "bezier" and not theta_minus != theta_plus:
            raise ValueError("theta_plus and theta_minus must differ (the phase must advance over a step)")
        if kind == "constant" and a.shape[1] != 1:
            raise ValueError("constant outputs take one value per output")
        self.coefficients = a
        self.theta_plus, self.theta_minus = float(theta_plus), float(theta_minus)
        self.row = OUTPUTS.pack(kind=KINDS[kind], H0=self.H0, c=self.phase, a=a, theta_plus=self.theta_plus,
                                theta_minus=self.theta_minus)

    @property
    def p(self):
        return self.H0.shape[0]

    def replace(self, **changes):
        args = dict(H0=self.H0, phase=self.phase, kind=self.kind, coefficients=self.coefficients,
                    theta_plus=self.theta_plus, theta_minus=self.theta_minus)
        return VirtualConstraints(**{**args, **changes})

    def evaluate(self, q, dq):
        """``(y, y', J_y, b)`` at ``(q, q')``."""
        return _evaluate(self.row, np.ascontiguousarray(q, float), np.ascontiguousarray(dq, float))

    def error(self, q):
        return self.evaluate(q, np.zeros(len(q)))[0]

    def error_rate(self, q, dq):
        return self.evaluate(q, dq)[1]

    def desired(self, theta):
        """``(h_d, h_d', h_d'')`` at phase ``theta`` (derivatives in theta)."""
        h, dh, ddh = np.empty(self.p), np.empty(self.p), np.empty(self.p)
        shape_into(KINDS[self.kind], self.coefficients, float(theta), self.theta_plus, self.theta_minus, h, dh, ddh)
        return h, dh, ddh

    def along(self, Q, dQ):
        """``(y, y')`` at every row of configurations ``Q`` and rates ``dQ`` (N, n): (N, p) each."""
        Q, dQ = np.asarray(Q, float), np.asarray(dQ, float)
        y, dy = np.empty((len(Q), self.p)), np.empty((len(Q), self.p))
        for k, (q, dq) in enumerate(zip(Q, dQ)):
            y[k], dy[k] = self.evaluate(q, dq)[:2]
        return y, dy

    def labels(self):
        """A short name of each output from its row of ``H0``: ``"q3 - h1"``, ``"q1 + q2"``."""
        names = []
        for i, row in enumerate(self.H0):
            terms = []
            for j, v in enumerate(row):
                if v == 0:
                    continue
                coef = "" if abs(v) == 1 else f"{abs(v):g} "
                terms.append(("- " if v < 0 else "+ ") + coef + f"q{j + 1}")
            text = " ".join(terms).lstrip("+ ") if terms else "0"
            if text.startswith("- "):
                text = "-" + text[2:]
            constant_zero = self.kind == "constant" and self.coefficients[i, 0] == 0
            names.append(text if constant_zero else f"{text} - h{i + 1}")
        return names

    def zero_dynamics_curve(self, theta):
        """``(q, q_theta)`` on ``Z`` at phase ``theta``: ``[H0; c] q = [h_d; theta]``,
        ``[H0; c] q_theta = [h_d'; 1]``."""
        Phi = np.vstack((self.H0, self.phase))
        if Phi.shape[0] != Phi.shape[1] or abs(np.linalg.det(Phi)) < 1e-12:
            raise ValueError("the outputs and the phase do not determine the configuration ([H0; c] must be "
                             "square and invertible: one degree of underactuation)")
        h, dh, _ = self.desired(theta)
        return np.linalg.solve(Phi, np.append(h, theta)), np.linalg.solve(Phi, np.append(dh, 1.0))

    def zero_dynamics_state(self, theta, dtheta):
        """``(q, q')`` on ``Z`` at phase ``theta`` and phase rate ``dtheta``."""
        q, q_theta = self.zero_dynamics_curve(theta)
        return q, q_theta * dtheta


@kernel(types.Tuple((_v, _v, types.float64[:, ::1], _v))(_v, _v, _v), nrt=True, description="the outputs")
def _evaluate(row, q, dq):
    p = OUTPUTS.p(row)
    h, dh, ddh = np.empty(p), np.empty(p), np.empty(p)
    y, dy, bias, Jy = np.empty(p), np.empty(p), np.empty(p), np.empty((p, q.size))
    outputs_into(row, q, dq, h, dh, ddh, y, dy, Jy, bias)
    return y, dy, Jy, bias


def constant_outputs(H0, values, phase):
    return VirtualConstraints(H0, phase, "constant", np.asarray(values, float).reshape(-1, 1))


def paper_outputs(torso_ref):
    """``q_e = (q3 - torso_ref, q1 + q2)`` of the three-link biped; ``torso_ref`` in radians."""
    return constant_outputs([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]], [float(torso_ref), 0.0], [1.0, 0.0, 0.0])


def impact_invariant(outputs, robot, last=None, impact=None):
    """Bezier outputs with ``alpha_0``, ``alpha_1`` and ``theta+`` fixed by the impact map from
    ``alpha_M``, ``alpha_{M-1}`` and ``theta-`` (Westervelt et al. 2007, Theorem 6.5): the
    post-impact state of a gait on ``Z`` is again on ``Z``, so ``Z`` is invariant under the impact.

    On ``Z`` at the end of a step ``q- = [H0; c]^{-1} (alpha_M, theta-)``, so ``theta+ = c R q-``;
    then ``alpha_0 = H0 q+`` puts ``q+`` on ``Z``, and ``alpha_1 = alpha_0 + (theta- - theta+)/M
    H0 q'+ / (c q'+)`` the post-impact velocity, which is linear in ``theta'-``. ``last``: the
    outputs of the step's last domain, whose end the impact follows (a step of several domains,
    ``outputs`` the first's, its ``theta-`` its exit); default ``outputs``, one curve over the step.
    ``impact``: the step's impact map ``(q, dq) -> (q+, dq+, impulse)`` if not ``robot.impact``
    (a foot that lands flat).
    """
    if outputs.kind != "bezier" or (last is not None and last.kind != "bezier"):
        raise ValueError("impact invariance is a condition on Bezier outputs")
    a = outputs.coefficients.copy()
    M = a.shape[1] - 1
    Phi = np.vstack((outputs.H0, outputs.phase))
    end = outputs if last is None else last
    b, th_m = end.coefficients, end.theta_minus
    q_minus = np.linalg.solve(Phi, np.append(b[:, M], th_m))
    th_p = float(outputs.phase @ (robot.relabel @ q_minus))
    span = th_m - th_p if last is None else last.theta_minus - last.theta_plus
    dq_minus = np.linalg.solve(Phi, np.append(M * (b[:, M] - b[:, M - 1]) / span, 1.0))
    q_plus, dq_plus, _ = (impact or robot.impact)(q_minus, dq_minus)
    a[:, 0] = outputs.H0 @ q_plus
    a[:, 1] = a[:, 0] + (outputs.theta_minus - th_p) / M * (outputs.H0 @ dq_plus) / (outputs.phase @ dq_plus)
    return outputs.replace(coefficients=a, theta_plus=th_p)


def joined(before, after):
    """``after`` (Bezier outputs of the next domain, from ``before``'s ``theta-``) with
    ``alpha_0``, ``alpha_1`` fixed by ``before``'s last two control points: the curves join with
    their values and slopes (``dh_d/dtheta = M (alpha_1 - alpha_0) / (theta- - theta+)`` at an end),
    so outputs zero with their rates at ``before``'s exit are zero with them in ``after``."""
    if before.kind != "bezier" or after.kind != "bezier":
        raise ValueError("joining is a condition on Bezier outputs")
    a, b = after.coefficients.copy(), before.coefficients
    M, N = a.shape[1] - 1, b.shape[1] - 1
    slope = N * (b[:, N] - b[:, N - 1]) / (before.theta_minus - before.theta_plus)
    a[:, 0] = b[:, N]
    a[:, 1] = a[:, 0] + slope * (after.theta_minus - after.theta_plus) / M
    return after.replace(coefficients=a, theta_plus=before.theta_minus)
