"""No control: every torque is zero (a passive walker such as the compass gait, or a robot
left to fall). It has no outputs; the walk skips feedback regularization."""

import numpy as np

from ..kernel import kernel
from .law import LAW_SIGNATURE, Controller


@kernel(LAW_SIGNATURE, description="no control")
def no_law(params, q, dq, s, c, y, dy, z, v, dz, work):
    """No torque."""


class Passive(Controller):
    kind = "passive"
    law = no_law

    def __init__(self, nominal, outputs=None, **params):
        from .outputs import VirtualConstraints

        outputs = outputs if outputs is not None else VirtualConstraints(np.zeros((0, nominal.n)), np.eye(nominal.n)[0])
        if outputs.p:
            outputs = VirtualConstraints(np.zeros((0, nominal.n)), outputs.phase)
        self.nominal, self.outputs = nominal, outputs
        self.params = np.zeros(1)
