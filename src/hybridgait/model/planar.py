"""The planar biped as a tree of point masses (and link inertias) in absolute angles.

Idealizations, stated once here for every model built on this class:

* links are rigid; each one's mass is lumped into point masses, optionally with a rotational
  inertia about its centre of mass (``link_inertia``);
* in the swing phase the stance foot is a frictionless pin: it may rotate but neither slips
  nor lifts (checked only at impacts, see ``hybridgait.model.impact``);
* contact between the swing foot and the ground during the swing (scuffing) is ignored,
  the paper's Assumption 1; the simulator records the swing foot's lowest height so that it
  stays visible.

A three-link walker (``ThreeLinkBiped``) is one instance; a five-link walker with knees is
another choice of coefficient rows, with no change to the code here.
"""

from dataclasses import dataclass, field

import numpy as np

from . import kernels


@dataclass(frozen=True, eq=False)
class PlanarBiped:
    """Point-mass tree in absolute angles on a slope.

    Parameters
    ----------
    coefficients : (K, n) array
        Row ``a_k`` places mass ``k`` at ``sum_i a_ki (sin q_i, cos q_i)`` from the stance foot.
    masses : (K,) array
    hip, swing_foot : (n,) arrays
        Coefficient rows of the hip (the floating base of the impact model) and of the swing foot.
    input_matrix : (n, m) array ``B``
    relabel : (n, n) array ``R``, the coordinate swap applied at impact.
    link_inertia : (n,) array ``J`` added to the diagonal of the mass matrix.
    g, slope : gravity (m/s^2) and inclination (rad, positive uphill).
    """

    coefficients: np.ndarray
    masses: np.ndarray
    hip: np.ndarray
    swing_foot: np.ndarray
    B: np.ndarray
    relabel: np.ndarray
    link_inertia: np.ndarray
    g: float = 9.81
    slope: float = 0.0
    W: np.ndarray = field(init=False, repr=False)
    w: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        A = np.asarray(self.coefficients, dtype=float)
        m = np.asarray(self.masses, dtype=float)
        object.__setattr__(self, "W", A.T @ (m[:, None] * A))
        object.__setattr__(self, "w", A.T @ m)

    @property
    def n(self):
        return self.W.shape[0]

    # -- manipulator terms ---------------------------------------------------------------
    def mass_matrix(self, q):
        return kernels.mass_matrix(self.W, self.link_inertia, np.asarray(q, float))

    def coriolis(self, q, dq):
        return kernels.coriolis(self.W, np.asarray(q, float), np.asarray(dq, float))

    def gravity(self, q):
        return kernels.gravity(self.w, self.g, self.slope, np.asarray(q, float))

    def input_matrix(self):
        return self.B.copy()

    def acceleration(self, q, dq, u):
        """``q''`` of the swing phase under hip torques ``u``."""
        q, dq = np.asarray(q, float), np.asarray(dq, float)
        rhs = self.gravity(q) + self.B @ np.asarray(u, float) - self.coriolis(q, dq) @ dq
        return np.linalg.solve(self.mass_matrix(q), rhs)

    # -- energy --------------------------------------------------------------------------
    def kinetic_energy(self, q, dq):
        return kernels.kinetic_energy(self.W, self.link_inertia, np.asarray(q, float), np.asarray(dq, float))

    def potential_energy(self, q):
        return kernels.potential_energy(self.w, self.g, self.slope, np.asarray(q, float))

    def energy(self, q, dq):
        return self.kinetic_energy(q, dq) + self.potential_energy(q)

    # -- kinematics (surface frame, stance foot at the origin) ---------------------------
    def hip_position(self, q):
        return kernels.point_position(self.hip, np.asarray(q, float))

    def swing_foot_position(self, q):
        return kernels.point_position(self.swing_foot, np.asarray(q, float))

    def swing_foot_velocity(self, q, dq):
        return kernels.point_velocity(self.swing_foot, np.asarray(q, float), np.asarray(dq, float))

    def hip_velocity(self, q, dq):
        return kernels.point_velocity(self.hip, np.asarray(q, float), np.asarray(dq, float))

    def mass_positions(self, q):
        """(K, 2) positions of the point masses."""
        q = np.asarray(q, float)
        return np.array([kernels.point_position(a, q) for a in self.coefficients])

    def impact(self, q, dq):
        """Rigid impact of the swing foot, then relabelling: ``(q+, dq+, (F_t, F_n))``."""
        from .impact import impact_map

        result = impact_map(self, q, dq)
        return result.q, result.dq, result.impulse
