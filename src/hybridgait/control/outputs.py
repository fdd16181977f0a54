"""Virtual constraints: outputs linear in the configuration, ``q_e = H q - q_ref``.

For the paper's walker ``q_e = (q3 - q3_ref, q1 + q2)``: the torso held at ``q3_ref`` and
the legs symmetric about the surface normal. This is the order used by the paper's
``I_e eta_e = (sin q_e1, sin q_e2)``, ``alpha = 2(q1 - q3)`` and ``beta = 2(q1 - q2)``
(the text of Section III lists them the other way round; the equations decide).
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class LinearOutputs:
    H: np.ndarray      # (p, n)
    ref: np.ndarray    # (p,)

    def error(self, q):
        return self.H @ q - self.ref

    def error_rate(self, dq):
        return self.H @ dq


def paper_outputs(torso_ref):
    """``q_e = (q3 - torso_ref, q1 + q2)`` for the three-link biped; ``torso_ref`` in radians."""
    return LinearOutputs(H=np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]]), ref=np.array([float(torso_ref), 0.0]))
