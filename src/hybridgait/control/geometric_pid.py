"""Feedback regularization plus intrinsic (geometric) PID control of the virtual constraints.

After regularization the output error is a simple mechanical system on ``G_e = S^1 x S^1``
with metric ``I_e`` (see ``metric``): ``I_e nabla_{w_s} w_e = tau~ + tau_d``. The intrinsic
PID of Maithripala and Berg, as written in the paper's eqs. (PID), (integral) and (v_fun)::

    I_e eta_e = (sin q_e1, sin q_e2)                     configuration error (a gradient)
    tau~ = -I_e (K_p eta_e + K_d w_e + K_I w_I)            the paper's I_s read as I_e
    I_e nabla_{w_s} w_I = I_e eta_e,  i.e.  w_I' = eta_e - Gamma w_I.

Hence the desired output acceleration ``q_e'' = -Gamma w_e - K_p eta_e - K_d w_e - K_I w_I``.
With ``metric="identity"`` this is a PID on ``sin q_e``; with ``metric="paper"`` the
configuration error is scaled by ``I_e^{-1}`` (entries ~1/9 to 1/16 for the paper's robot),
which slows the output's slow mode to several seconds. ``K_I = 0`` with no integral state is
the geometric PD. What the integral state does at an impact is ``integral_at_impact``:
``"keep"`` (default; ``w_I`` carries over, since both outputs are invariant under the
relabelling) or ``"reset"`` (zero at every impact).
"""

import numpy as np

from .base import INTEGRAL_AT_IMPACT, OutputController
from .metric import METRICS, metric_and_connection

PAPER_GAINS = dict(kp=1500.0, kd=1250.0, ki=120.0)


class GeometricPID(OutputController):
    kind = "geometric-pid"

    def __init__(self, nominal, outputs, kp=1500.0, kd=1250.0, ki=120.0, metric="paper",
                 integral_at_impact="keep", torque_limit=None, saturate=True):
        super().__init__(nominal, outputs, torque_limit, saturate)
        if metric not in METRICS:
            raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
        if integral_at_impact not in INTEGRAL_AT_IMPACT:
            raise ValueError(f"integral_at_impact must be one of {INTEGRAL_AT_IMPACT}, got {integral_at_impact!r}")
        self.kp, self.kd, self.ki = float(kp), float(kd), float(ki)
        self.metric = metric
        self.integral_at_impact = integral_at_impact
        self.n_states = outputs.H.shape[0] if self.ki != 0.0 else 0
        self.kind = "geometric-pid" if self.n_states else "geometric-pd"
        self._p = (nominal.m, nominal.M_H, nominal.M_T, nominal.l, nominal.r) if metric == "paper" else None

    def _geometry(self, q, dq, e):
        I_e, Gamma = metric_and_connection(self.metric, self._p, q, dq, len(e))
        eta = np.linalg.solve(I_e, np.sin(e))
        return eta, Gamma

    def desired_acceleration(self, q, dq, e, de, z):
        eta, Gamma = self._geometry(q, dq, e)
        acc = -Gamma @ de - self.kp * eta - self.kd * de
        if self.n_states:
            acc = acc - self.ki * z
        return acc

    def state_rate(self, q, dq, z):
        if not self.n_states:
            return np.zeros(0)
        e = self.outputs.error(q)
        eta, Gamma = self._geometry(q, dq, e)
        return eta - Gamma @ z

    def states_after_impact(self, z):
        return np.zeros_like(z) if self.integral_at_impact == "reset" else z


def GeometricPD(nominal, outputs, kp=1500.0, kd=1250.0, metric="paper", **kwargs):
    """The geometric PID with no integral action (``K_I = 0``, no integral state)."""
    return GeometricPID(nominal, outputs, kp=kp, kd=kd, ki=0.0, metric=metric, **kwargs)
