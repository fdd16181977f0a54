"""Metrics of the regularized error dynamics and their connections.

The geometric PID acts on a simple mechanical system ``I nabla_{w_s} w_e = tau`` on the
outputs. Two metrics:

* ``identity``: ``I = 1``, ``Gamma = 0``, for any number of outputs; the PID then acts on
  ``sin y`` directly.
* ``paper``: the paper's ``I_e(alpha, beta) = D diag(l^2, r^2)`` of the three-link walker's
  outputs ``q_e = (q3 - q3_ref, q1 + q2)``, with
  ``D = 4 M_H + 2 M_T (1 - cos alpha) + m (3 - 2 cos beta)``, ``alpha = 2(q1 - q3)``,
  ``beta = 2(q1 - q2)``, and the paper's connection matrix::

      Gamma = I_e^{-1} [[ D' l^2 / 2,  s ], [ -s, D' r^2 / 2 ]],
      D' = 2 M_T sin(alpha) alpha' + 2 m sin(beta) beta',
      s = m l^2 sin(beta) alpha' - M_T r^2 sin(alpha) beta'.

  The symmetric part of ``I_e Gamma`` is ``I_e' / 2`` and the rest is skew (``Gamma`` itself is
  not split that way unless ``l = r``), so the connection is compatible with ``I_e`` along the
  motion: ``d/dt (w^T I_e w / 2) = w^T I_e (w' + Gamma w)``.
  (The paper's ``D`` is ``16 det M / (M_T m l^2 r^4)``, see ``hybridgait.model.derivation``.)

``configuration_error_into`` writes the configuration error ``eta`` (``I eta = sin y``) and
``Gamma`` (row by row into a flat array), from ``s = sin q`` and ``c = cos q`` (the double
angles follow by products).
"""

from math import sin

from numba import njit

METRICS = ("paper", "identity")
IDENTITY, PAPER = 0, 1


@njit(cache=True, _nrt=False)
def paper_metric_terms(m, M_H, M_T, l, r, cos_alpha, sin_alpha, cos_beta, sin_beta, dalpha, dbeta):
    """The scalars ``(D, D', s)`` of the paper's metric and connection."""
    D = 4.0 * M_H + 2.0 * M_T * (1.0 - cos_alpha) + m * (3.0 - 2.0 * cos_beta)
    dD = 2.0 * M_T * sin_alpha * dalpha + 2.0 * m * sin_beta * dbeta
    s = m * l * l * sin_beta * dalpha - M_T * r * r * sin_alpha * dbeta
    return D, dD, s


@njit(cache=True, _nrt=False)
def configuration_error_into(metric, mp, s, c, dq, y, eta, Gamma):
    """``eta`` and ``Gamma`` (flat, ``Gamma[i p + j]``) of metric ``metric`` (``mp = (m, M_H, M_T,
    l, r)`` for ``PAPER``)."""
    p = y.size
    if metric == PAPER:
        l, r = mp[3], mp[4]
        ca, sa = c[0] * c[2] + s[0] * s[2], s[0] * c[2] - c[0] * s[2]      # q1 - q3
        cb, sb = c[0] * c[1] + s[0] * s[1], s[0] * c[1] - c[0] * s[1]      # q1 - q2
        D, dD, sk = paper_metric_terms(mp[0], mp[1], mp[2], l, r, ca * ca - sa * sa, 2.0 * sa * ca,
                                       cb * cb - sb * sb, 2.0 * sb * cb, 2.0 * (dq[0] - dq[2]), 2.0 * (dq[0] - dq[1]))
        eta[0], eta[1] = sin(y[0]) / (D * l * l), sin(y[1]) / (D * r * r)
        Gamma[0], Gamma[1] = 0.5 * dD / D, sk / (D * l * l)
        Gamma[2], Gamma[3] = -sk / (D * r * r), 0.5 * dD / D
        return
    for i in range(p):
        eta[i] = sin(y[i])
        for j in range(p):
            Gamma[i * p + j] = 0.0
