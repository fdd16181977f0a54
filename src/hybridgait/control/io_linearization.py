"""Standard input-output linearization with a PD law on the outputs (Isidori; Westervelt et
al. 2007, ch. 6): feedback regularization with ``y'' = -K_p y - K_d y'``. With the paper's
gains it is the geometric PD of ``geometric_pid`` with ``y`` in place of ``sin y`` and the
identity metric, which is what a comparison at equal gains wants.
"""

from ..kernel import kernel
from ..layout import Layout
from .law import LAW_SIGNATURE, Controller, fast_output_modes
from .geometric_pid import GeometricPID

PD = Layout("PD", """
    kp   1/s^2, K_p
    kd   1/s, K_d
""")


@kernel(LAW_SIGNATURE, description="the PD law")
def pd_law(params, q, dq, s, c, y, dy, z, v, dz, work):
    """``y'' = -K_p y - K_d y'``."""
    kp, kd = PD.kp(params), PD.kd(params)
    for i in range(y.size):
        v[i] = -kp * y[i] - kd * dy[i]


class InputOutputPD(Controller):
    """``InputOutputPD(nominal, outputs, kp=1500, kd=1250)``."""

    kind = "io-linearization"
    PARAMETERS = {k: GeometricPID.PARAMETERS[k] for k in ("kp", "kd")}
    law = pd_law

    @property
    def fast_modes(self):
        """``y'' = -K_p y - K_d y'`` on the nominal model."""
        return fast_output_modes(self.outputs.p, [1.0, self.kd, self.kp])

    def pack(self):
        return PD.pack(kp=self.kp, kd=self.kd)
