"""Feedback regularization: the torque that gives the outputs a prescribed acceleration.

With ``q'' = M^{-1}(G + B u - C q')`` the outputs obey ``q_e'' = H M^{-1}(G - C q') + A u``,
``A = H M^{-1} B`` (invertible for the walkers here). Every controller of hybridgait chooses a
desired output acceleration ``q_e''_des`` and inverts this relation with its own *nominal*
model (robot parameters and slope it assumes)::

    u = A^{-1} (q_e''_des - H M^{-1}(G - C q')).

For the geometric PID, ``q_e''_des`` is chosen so that, on the nominal model, the output
error is exactly the mechanical system ``I_e nabla_{q_e'} q_e' = tau~`` on ``S^1 x S^1``
(the paper's "regularizing plus potential shaping" control); for the Grizzle 2001 baseline it
is the finite-time law (partial feedback linearization). On the true plant the mismatch shows
up as the paper's disturbance ``tau_d``.
"""

import numpy as np


def output_torque(nominal, H, q, dq, eddot_des):
    """Hip torques giving outputs ``H q`` the acceleration ``eddot_des`` on the nominal model."""
    M = nominal.mass_matrix(q)
    drift = nominal.gravity(q) - nominal.coriolis(q, dq) @ dq
    Minv_drift, Minv_B = np.split(np.linalg.solve(M, np.column_stack((drift, nominal.B))), [1], axis=1)
    return np.linalg.solve(H @ Minv_B, eddot_des - H @ Minv_drift[:, 0])
