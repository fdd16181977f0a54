"""No control: every torque is zero (a passive walker such as the compass gait, or a robot
left to fall). It has no outputs; the walk skips feedback regularization."""

import numpy as np
from numba import njit

from .law import LAW_SIGNATURE, Controller


@njit(LAW_SIGNATURE, cache=True, _nrt=False)
def no_law(params, q, dq, s, c, y, dy, z, v, dz, work):
    pass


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
