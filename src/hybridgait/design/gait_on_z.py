"""A periodic gait on the zero dynamics, sampled along the phase: everything a design constrains.

For outputs ``y = H0 q - h_d(theta)`` that are impact invariant (``control.impact_invariant``)
a gait on ``Z = {y = 0, y' = 0}`` is fixed by the outputs and one number, the phase rate
``theta'-`` at the end of the step (Westervelt et al. 2007, ch. 6). On ``Z``, with
``Phi = [H0; c]``::

    q = Phi^-1 [h_d; theta],   q_theta = Phi^-1 [h_d'; 1],   q' = q_theta theta',

and the angular momentum about the stance foot ``sigma = I(theta) theta'``,
``I = a^T M q_theta``, obeys ``d(sigma^2/2)/dtheta = I a^T G`` (``analysis.hzd``). So
``zeta(theta) = zeta- - int_theta^theta- I a^T G``, ``theta' = sqrt(2 zeta) / I``. The torques
that keep the robot on ``Z`` there are feedback regularization's with ``y'' = 0``
(``control.regularization``, through the compiled closed loop ``sim.vector_field`` of an
input-output linearization on the robot itself: on ``Z`` its PD law asks ``v = 0``), so that the
inversion of the dynamics is written once.

The step is periodic when ``zeta- = delta^2 zeta- - V_zero`` (``periodicity``; ``delta`` the
impact's ratio of momenta), and then the full robot under a controller that holds ``y = 0``
walks it exactly: the design's periodic orbit is the closed loop's.

The curve ``q(theta)`` is the outputs' (``VirtualConstraints.zero_dynamics_curve``), the impact
ratio ``analysis.hzd``'s. The phases sampled are the ``nodes`` Chebyshev-Lobatto points of
``[theta+, theta-]`` (an odd number, so that mid-step is one of them); integrals over the step
(``zeta``, the time, the cost) integrate the Chebyshev interpolant of the samples
(Clenshaw-Curtis quadrature, cumulative), which converges spectrally for these smooth
integrands: with 41 nodes the designed step time agrees with the simulated orbit's to 8e-11
relative, where Simpson's rule on as many equally spaced nodes missed by 2e-5 (measured on a
three-link design).
"""

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Chebyshev

from ..analysis.hzd import HybridZeroDynamics
from ..control.io_linearization import InputOutputPD
from ..sim import StepGuard, WalkProblem
from ..sim.vector_field import vector_field
from ..model.impact import impact_map
from .sampled_step import SampledStep

RATE_FLOOR = 1e-6   # rad/s


@dataclass(frozen=True)
class GaitOnZ(SampledStep):
    """A step on ``Z`` sampled at ``theta`` (N nodes from ``theta+`` to ``theta-``)."""

    theta: np.ndarray          # (N,) phase, at Chebyshev-Lobatto points
    t: np.ndarray              # (N,) time since the step began, s
    q: np.ndarray              # (N, n)
    dq: np.ndarray             # (N, n)
    u: np.ndarray              # (N, m) torques, N m
    force: np.ndarray          # (N, 2) stance foot force (F_t, F_n), N
    joint_rate: np.ndarray     # (N, m) actuated joint rates B^T q', rad/s
    foot: np.ndarray           # (N, 2) swing foot position, m
    zeta: np.ndarray           # (N,) sigma^2 / 2
    inertia: np.ndarray        # (N,) I(theta)
    dtheta: np.ndarray         # (N,) phase rate theta', rad/s (floored at RATE_FLOOR)
    dtheta_minus: float        # rad/s
    delta: float               # sigma+ / sigma-
    periodicity: float         # (1 - delta^2) zeta- + V_zero: zero on a periodic gait
    impulse: np.ndarray        # (F_t, F_n) of the impact at the step's end, N s
    old_stance_vy: float       # the old stance foot's normal velocity just after it, m/s


    @property
    def multiplier(self):
        """The hybrid zero dynamics' multiplier ``delta^2`` (its restricted map's slope)."""
        return self.delta ** 2

    def integral(self, values):
        """``int values dt`` over the step, for ``values`` (N,) at the nodes."""
        return float(cumulative_integral(self.theta, values / self.dtheta)[-1])


def chebyshev_nodes(a, b, nodes):
    """The ``nodes`` Chebyshev-Lobatto points of ``[a, b]``, from ``a`` to ``b``."""
    return 0.5 * (a + b) - 0.5 * (b - a) * np.cos(np.pi * np.arange(nodes) / (nodes - 1))


def cumulative_integral(x, values):
    """``int_{x_0}^{x_k} v`` at every node ``x_k`` of ``chebyshev_nodes``, from the interpolant."""
    interpolant = Chebyshev.fit(x, values, len(x) - 1, domain=[x[0], x[-1]])
    return interpolant.integ(lbnd=x[0])(x)


def gait_on_z(plant, outputs, dtheta_minus, nodes=41):
    """The step of ``plant`` on ``Z`` of the impact-invariant ``outputs``, ending at the phase
    ``outputs.theta_minus`` with phase rate ``dtheta_minus``.

    Where ``zeta`` is not positive (the walker would stop and fall back) the phase rate is
    taken as ``RATE_FLOOR`` there, so that a solver's trial point still has finite values; the
    design's constraints keep ``zeta`` positive."""
    if nodes < 3 or nodes % 2 == 0:
        raise ValueError(f"nodes must be an odd number of at least 3, got {nodes}")
    hzd = HybridZeroDynamics(plant, outputs, outputs.theta_minus)
    theta = chebyshev_nodes(hzd.theta_plus, hzd.theta_minus, nodes)
    n, B = plant.n, plant.B
    Q, Qt = np.empty((nodes, n)), np.empty((nodes, n))
    inertia, moment = np.empty(nodes), np.empty(nodes)
    for k, th in enumerate(theta):
        Q[k], Qt[k] = outputs.zero_dynamics_curve(th)
        inertia[k] = hzd.a @ plant.mass_matrix(Q[k]) @ Qt[k]
        moment[k] = hzd.a @ plant.gravity(Q[k])
    work = cumulative_integral(theta, inertia * moment)     # zeta(theta) - zeta+
    zeta_minus = 0.5 * (inertia[-1] * dtheta_minus) ** 2
    zeta = zeta_minus - (work[-1] - work)
    rate = np.maximum(np.sqrt(2.0 * np.maximum(zeta, 0.0)) / inertia, RATE_FLOOR)
    t = cumulative_integral(theta, 1.0 / rate)
    dq = Qt * rate[:, None]
    holding = WalkProblem(plant, InputOutputPD(plant, outputs), StepGuard.switch(hzd.theta_minus, outputs.phase))
    u = vector_field(holding, np.hstack((Q, dq)))[1]
    force, foot = np.empty((nodes, 2)), np.empty((nodes, 2))
    for k in range(nodes):
        force[k] = plant.stance_force(Q[k], dq[k], u[k])
        foot[k] = plant.swing_foot_position(Q[k])
    end = impact_map(plant, Q[-1], dq[-1])
    return GaitOnZ(theta=theta, t=t, q=Q, dq=dq, u=u, force=force, joint_rate=dq @ B, foot=foot, zeta=zeta,
                   inertia=inertia, dtheta=rate, dtheta_minus=float(dtheta_minus), delta=hzd.delta,
                   periodicity=float((1.0 - hzd.delta ** 2) * zeta_minus - work[-1]),
                   impulse=end.impulse, old_stance_vy=float(end.old_stance_foot_velocity[1]))
