"""Metrics of the regularized error dynamics on ``G_e = S^1 x S^1`` and their connections.

The geometric PID acts on a simple mechanical system ``I nabla_{w_s} w_e = tau``. Two metrics:

* ``identity``: ``I = 1``, ``Gamma = 0``; the PID then acts on ``sin q_e`` directly.
* ``paper``: the paper's ``I_e(alpha, beta) = D diag(l^2, r^2)`` with
  ``D = 4 M_H + 2 M_T (1 - cos alpha) + m (3 - 2 cos beta)``, ``alpha = 2(q1 - q3)``,
  ``beta = 2(q1 - q2)``, and the paper's connection matrix::

      Gamma = I_e^{-1} [[ D' l^2 / 2,  s ], [ -s, D' r^2 / 2 ]],
      D' = 2 M_T sin(alpha) alpha' + 2 m sin(beta) beta',
      s = m l^2 sin(beta) alpha' - M_T r^2 sin(alpha) beta'.

  Its symmetric part is ``I_e^{-1} I_e' / 2`` and the rest is skew, so the connection is
  compatible with ``I_e`` along the motion: ``d/dt (w^T I_e w / 2) = w^T I_e (w' + Gamma w)``.
  (The paper's ``D`` is ``16 det M / (M_T m l^2 r^4)``, see ``hybridgait.model.derivation``.)
"""

import numpy as np

METRICS = ("paper", "identity")


def paper_metric_terms(m, M_H, M_T, l, r, q, dq):
    """The scalars ``(D, D', s)`` of the paper's metric and connection at ``(q, dq)``.

    Plain floats in and out, so the compiled path (``hybridgait.sim.closed_loop_nb``) shares it.
    """
    alpha, beta = 2.0 * (q[0] - q[2]), 2.0 * (q[0] - q[1])
    dalpha, dbeta = 2.0 * (dq[0] - dq[2]), 2.0 * (dq[0] - dq[1])
    D = 4.0 * M_H + 2.0 * M_T * (1.0 - np.cos(alpha)) + m * (3.0 - 2.0 * np.cos(beta))
    dD = 2.0 * M_T * np.sin(alpha) * dalpha + 2.0 * m * np.sin(beta) * dbeta
    s = m * l * l * np.sin(beta) * dalpha - M_T * r * r * np.sin(alpha) * dbeta
    return D, dD, s


def paper_metric_and_connection(p, q, dq):
    """``(I_e, Gamma)`` at ``(q, dq)`` for nominal parameters ``p = (m, M_H, M_T, l, r)``."""
    m, M_H, M_T, l, r = p
    D, dD, s = paper_metric_terms(m, M_H, M_T, l, r, q, dq)
    I_e = np.array([[D * l * l, 0.0], [0.0, D * r * r]])
    Gamma = np.array([[0.5 * dD / D, s / (D * l * l)],
                      [-s / (D * r * r), 0.5 * dD / D]])
    return I_e, Gamma


def metric_and_connection(kind, p, q, dq):
    if kind == "identity":
        return np.eye(2), np.zeros((2, 2))
    return paper_metric_and_connection(p, q, dq)
