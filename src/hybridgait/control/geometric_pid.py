"""Feedback regularization plus intrinsic (geometric) PID control of the virtual constraints.

After regularization the output error is a simple mechanical system on ``G_e = S^1 x S^1``
with metric ``I_e`` (see ``metric``): ``I_e nabla_{w_s} w_e = tau~ + tau_d``. The intrinsic
PID of Maithripala and Berg, as written in the paper's eqs. (PID), (integral) and (v_fun)::

    I_e eta_e = (sin q_e1, sin q_e2)                     configuration error (a gradient)
    tau~ = -I_e (K_p eta_e + K_d w_e + K_I w_I)            the paper's I_s read as I_e
    I_e nabla_{w_s} w_I = I_e eta_e,  i.e.  w_I' = eta_e - Gamma w_I.

Hence the desired output acceleration ``q_e'' = -Gamma w_e - K_p eta_e - K_d w_e - K_I w_I``.
With ``metric="identity"`` this is a PID on ``sin y`` for any outputs; with ``metric="paper"``
(the three-link walker's outputs only) the configuration error is scaled by ``I_e^{-1}``
(entries ~1/9 to 1/16 for the paper's robot), which slows the output's slow mode to several
seconds. ``K_I = 0`` with no integral state is the geometric PD. What the integral state does
at an impact is ``integral_at_impact``: ``"keep"`` (default; ``w_I`` carries over, since both
outputs are invariant under the relabelling) or ``"reset"`` (zero at every impact).
"""

import numpy as np
from numba import types

from ..kernel import kernel
from ..layout import Layout
from .law import AFTER_IMPACT_SIGNATURE, LAW_SIGNATURE, Controller, Parameter, fast_output_modes
from .metric import IDENTITY, METRICS, PAPER, configuration_error_into

GEOMETRIC = Layout("Geometric", """
    kp          1/s^2, K_p
    kd          1/s, K_d
    ki          1/s^3, K_I
    metric:int  IDENTITY or PAPER
    reset:int   1: the integral state is zeroed at every impact
    mp:5        (m, M_H, M_T, l, r) of the nominal robot, for the paper's metric
""")
PAPER_GAINS = dict(kp=1500.0, kd=1250.0, ki=120.0)
PAPER_H0 = np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
INTEGRAL_AT_IMPACT = ("keep", "reset")


@kernel(LAW_SIGNATURE, description="the geometric PID")
def geometric_law(params, q, dq, s, c, y, dy, z, v, dz, work):
    """The geometric PID's desired output acceleration."""
    p = y.size
    kp, kd, ki = GEOMETRIC.kp(params), GEOMETRIC.kd(params), GEOMETRIC.ki(params)
    eta, Gamma = work[:p], work[p:p + p * p]          # Gamma row by row
    configuration_error_into(GEOMETRIC.metric(params), GEOMETRIC.mp(params), s, c, dq, y, eta, Gamma)
    for i in range(p):
        g_de = 0.0
        for j in range(p):
            g_de += Gamma[i * p + j] * dy[j]
        acc = -g_de - kp * eta[i] - kd * dy[i]
        if z.size:
            acc -= ki * z[i]
        v[i] = acc
    for i in range(z.size):
        g_z = 0.0
        for j in range(p):
            g_z += Gamma[i * p + j] * z[j]
        dz[i] = eta[i] - g_z


@kernel(AFTER_IMPACT_SIGNATURE, description="its integral at impacts")
def geometric_after_impact(params, z):
    """The integral state at an impact: kept, or zeroed (``integral_at_impact = "reset"``)."""
    if GEOMETRIC.reset(params):
        for i in range(z.size):
            z[i] = 0.0


@kernel(types.float64[::1](types.float64[::1], types.float64[::1], types.float64[::1], types.float64[::1]), nrt=True,
        description="the configuration error")
def _configuration_error(params, q, dq, y):
    p = y.size
    eta, Gamma = np.empty(p), np.empty(p * p)
    configuration_error_into(GEOMETRIC.metric(params), GEOMETRIC.mp(params), np.sin(q), np.cos(q), dq, y, eta, Gamma)
    return eta


class GeometricPID(Controller):
    """``GeometricPID(nominal, outputs, kp=1500, kd=1250, ki=120, metric="paper", integral_at_impact="keep")``."""

    kind = "geometric-pid"
    PARAMETERS = {
        "kp": Parameter(1500.0, "positive", "proportional gain K_p, 1/s^2"),
        "kd": Parameter(1250.0, "positive", "derivative gain K_d, 1/s"),
        "ki": Parameter(120.0, "non_negative", "integral gain K_I, 1/s^3"),
        "metric": Parameter("paper", METRICS, "the metric of the error dynamics: the paper's I_e or the identity"),
        "integral_at_impact": Parameter("keep", INTEGRAL_AT_IMPACT, "the integral state at an impact"),
    }
    law = geometric_law
    after_impact = geometric_after_impact

    def __init__(self, nominal, outputs, **params):
        if params.get("metric", self.PARAMETERS["metric"].default) == "paper":
            three_link = set("m M_H M_T l r".split()) <= set(nominal.parameters) and nominal.n == 3
            if not (three_link and outputs.kind == "constant" and np.array_equal(outputs.H0, PAPER_H0)):
                raise ValueError("the paper's metric I_e is defined only for the three-link walker's outputs "
                                 "q_e = (q3 - q3_ref, q1 + q2); use metric = \"identity\"")
        super().__init__(nominal, outputs, **params)

    @property
    def n_states(self):
        return self.outputs.p if getattr(self, "ki", 0.0) != 0.0 else 0

    @property
    def work_size(self):
        return self.outputs.p * (self.outputs.p + 1)

    @property
    def fast_modes(self):
        """From ``y'' = -K_p y - K_d y' - K_I z``, the output dynamics on the nominal model to first
        order with the identity metric; the paper's scales ``K_p`` and ``K_I`` by ``I_e^{-1}`` (slower
        slow poles, the same fast one: ``-K_d``), its ``Gamma`` terms are of second order."""
        coefficients = [1.0, self.kd, self.kp, self.ki] if self.ki else [1.0, self.kd, self.kp]
        return fast_output_modes(self.outputs.p, coefficients)

    def pack(self):
        p = self.nominal.parameters
        mp = [p["m"], p["M_H"], p["M_T"], p["l"], p["r"]] if self.metric == "paper" else [0.0] * 5
        return GEOMETRIC.pack(kp=self.kp, kd=self.kd, ki=self.ki, metric=PAPER if self.metric == "paper" else IDENTITY,
                              reset=int(self.integral_at_impact == "reset"), mp=mp)

    def configuration_error(self, q, dq):
        """``eta``, the configuration error in the controller's metric (``I eta = sin y``)."""
        q, dq = np.ascontiguousarray(q, float), np.ascontiguousarray(dq, float)
        return _configuration_error(self.params, q, dq, self.outputs.evaluate(q, dq)[0])


class GeometricPD(GeometricPID):
    """The geometric PID with no integral action (``K_I = 0``, no integral state)."""

    kind = "geometric-pd"
    PARAMETERS = {k: v for k, v in GeometricPID.PARAMETERS.items() if k not in ("ki", "integral_at_impact")}
    ki = 0.0
    integral_at_impact = "keep"
