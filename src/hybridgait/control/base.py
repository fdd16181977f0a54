"""What every output controller shares: a nominal model, outputs, torque limits, internal states."""

import numpy as np

from .regularization import output_torque

INTEGRAL_AT_IMPACT = ("keep", "reset")


class OutputController:
    """Drives the outputs ``q_e = H q - q_ref`` to zero through ``output_torque``.

    ``nominal`` is the controller's own model (parameters and slope it assumes), never the
    plant. ``torque_limit`` (N m, None for none) clips each torque when ``saturate`` is true;
    otherwise the simulator ends a run whose torque exceeds it.
    Subclasses define ``desired_acceleration`` and, if they have internal states, ``n_states``
    and ``state_rate``.
    """

    n_states = 0
    kind = "output"

    def __init__(self, nominal, outputs, torque_limit=None, saturate=True):
        self.nominal = nominal
        self.outputs = outputs
        self.torque_limit = torque_limit
        self.saturate = saturate

    def output_error(self, q, dq):
        return self.outputs.error(q), self.outputs.error_rate(dq)

    def torque(self, q, dq, z):
        e, de = self.output_error(q, dq)
        u = output_torque(self.nominal, self.outputs.H, q, dq, self.desired_acceleration(q, dq, e, de, z))
        if self.torque_limit is not None and self.saturate:
            u = np.clip(u, -self.torque_limit, self.torque_limit)
        return u

    def state_rate(self, q, dq, z):
        return np.zeros(0)

    def initial_states(self):
        return np.zeros(self.n_states)

    def states_after_impact(self, z):
        return z

    def desired_acceleration(self, q, dq, e, de, z):  # pragma: no cover - interface
        raise NotImplementedError
