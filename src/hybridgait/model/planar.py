"""``PlanarBiped``: a robot of a robot file, with its parameters, gravity and slope.

Idealizations, stated once here for every robot:

* links are rigid (a centre of mass on its link's axis, or off it by ``com_across``); point feet;
* in the swing phase the stance foot is a pin: it may rotate but neither slips nor lifts; the
  force the ground must supply for that is ``stance_force``, and a walk with a friction
  coefficient (``sim.Contact``) ends where it leaves the friction cone or pulls on the ground;
* contact between the swing foot and the ground during the swing (scuffing) is ignored (the
  paper's Assumption 1) unless the walk is asked to fail on it (``sim.Contact``); the
  simulator always records the swing foot's lowest height.

The methods are thin wrappers of the compiled kernels of ``kernels`` (the same code the
simulator runs); they take and return NumPy arrays, angles in radians.
"""

import math

import numpy as np

from ..traced import traced
from . import kernels
from .robot_file import load_robot_file
from .tree import InvalidParameter, build_tree


def _finite(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not math.isfinite(value):
        raise InvalidParameter(f"{name} must be a finite number, got {value!r}")
    return float(value)


class PlanarBiped:
    """A planar biped on a slope (``slope`` in radians, positive uphill).

    ``description`` is a robot file's validated content (``load_robot`` reads one);
    ``parameters`` override the file's ``[parameters]``; ``g`` its gravity;
    ``reflected_inertia`` adds the actuators' rotor inertias.
    """

    def __init__(self, description, parameters=None, g=None, slope=0.0, reflected_inertia=False):
        self.description = description
        self.name = description["name"]
        defaults = description.get("parameters", {})
        given = dict(parameters or {})
        unknown = sorted(set(given) - set(defaults))
        if unknown:
            raise InvalidParameter(f"robot {self.name!r} has no parameter {unknown[0]!r}; "
                                   f"its parameters: {', '.join(defaults) or 'none'}")
        self.parameters = {k: _finite(k, given.get(k, v)) for k, v in defaults.items()}
        self.g = _finite("g", description.get("g", 9.81) if g is None else g)
        if not self.g > 0:
            raise InvalidParameter(f"g must be positive, got {self.g:g}")
        self.slope = _finite("slope", slope)
        if not abs(self.slope) < math.pi / 2:
            raise InvalidParameter(f"slope must be an angle in radians within (-pi/2, pi/2), got {slope!r}")
        self.reflected_inertia = bool(reflected_inertia)
        tree = build_tree(description, self.parameters, self.reflected_inertia)
        self.tree = tree
        self.coordinates, self.inputs, self.links = tree.coordinates, tree.inputs, tree.links
        self.coefficients, self.masses, self.J = tree.coefficients, tree.masses, tree.inertia
        self.hip, self.swing_foot, self.B, self.relabel = tree.hip, tree.swing_foot, tree.B, tree.relabel
        self.swing_foot_across, self.relabel_offset = tree.swing_foot_across, tree.relabel_offset
        self.contacts = {name: (a, b) for name, a, b in tree.contacts}
        #: (m, 2) rad, each actuated joint's range of motion (its angle ``B^T q``; -inf, inf where none)
        self.joint_ranges = tree.ranges
        self.coefficients_across = tree.coefficients_across
        A, A_b, m = self.coefficients, self.coefficients_across, self.masses
        with np.errstate(over="ignore", invalid="ignore"):
            self.W = A.T @ (m[:, None] * A) + A_b.T @ (m[:, None] * A_b)
            self.V = A.T @ (m[:, None] * A_b) - A_b.T @ (m[:, None] * A)
            self.w, self.u = A.T @ m, A_b.T @ m
            rel = A - self.hip                          # the hip lies on the links' axes: A_b is its own
            W_h = rel.T @ (m[:, None] * rel) + A_b.T @ (m[:, None] * A_b)
            V_h = rel.T @ (m[:, None] * A_b) - A_b.T @ (m[:, None] * rel)
            w_h = rel.T @ m
            total = float(m.sum())
        if not all(np.all(np.isfinite(a)) for a in (self.W, self.V, self.w, self.u, self.J, W_h, V_h, w_h, total)):
            raise InvalidParameter(f"robot {self.name!r}: its mass matrix overflows (is not finite): a length, "
                                   "mass or inertia is too large")
        self.row = kernels.ROBOT.pack(
            g=self.g, slope=self.slope, cos_slope=math.cos(self.slope), sin_slope=math.sin(self.slope),
            across=int(np.any(A_b != 0)), total_mass=total, W=self.W, V=self.V, w=self.w, u=self.u, J=self.J, A=A,
            A_b=A_b, masses=m, hip=self.hip,
            foot=self.swing_foot, foot_b=self.swing_foot_across, B=self.B, R=self.relabel,
            R_offset=self.relabel_offset, W_h=W_h, V_h=V_h, w_h=w_h)
        rng = np.random.default_rng(0)
        mass_matrix = traced(kernels.mass_matrix, math.sin, math.cos)   # the kernel's own source, not compiled:
        for q in [np.zeros(self.n)] + [rng.uniform(-math.pi, math.pi, self.n) for _ in range(4)]:  # 1.1 s less
            M = mass_matrix(self.row, q)                                 # of compiling for a first result
            with np.errstate(all="ignore"):          # entries near the largest float: no warnings
                singular = np.linalg.eigvalsh(M)[0] <= 1e-12 * max(1.0, np.abs(M).max())
            if singular:
                raise InvalidParameter(f"robot {self.name!r}: the mass matrix is singular "
                                       "(a link that moves carries no mass or inertia)")

    @property
    def n(self):
        return len(self.coordinates)

    @property
    def m(self):
        return self.B.shape[1]

    @property
    def total_mass(self):
        return float(self.masses.sum())

    def replace(self, slope=None, g=None, reflected_inertia=None, **parameters):
        """A copy with some of slope (rad), gravity and parameters changed."""
        return PlanarBiped(self.description, {**self.parameters, **parameters},
                           self.g if g is None else g, self.slope if slope is None else slope,
                           self.reflected_inertia if reflected_inertia is None else reflected_inertia)

    def scaled(self, **multipliers):
        """A copy with parameters multiplied, e.g. ``scaled(M_T=1.5)`` for a 50 % heavier torso."""
        unknown = sorted(set(multipliers) - set(self.parameters))
        if unknown:
            raise InvalidParameter(f"cannot scale {unknown[0]!r}: robot {self.name!r} has parameters "
                                   f"{', '.join(self.parameters)}")
        return self.replace(**{k: self.parameters[k] * v for k, v in multipliers.items()})

    def __repr__(self):
        params = ", ".join(f"{k}={v:g}" for k, v in self.parameters.items())
        return f"PlanarBiped({self.name!r}, {params}, g={self.g:g}, slope={self.slope:g})"

    # -- manipulator terms ---------------------------------------------------------------
    def mass_matrix(self, q):
        return kernels.mass_matrix(self.row, _vec(q))

    def coriolis(self, q, dq):
        return kernels.coriolis_matrix(self.row, _vec(q), _vec(dq))

    def gravity(self, q):
        return kernels.gravity(self.row, _vec(q))

    def input_matrix(self):
        return self.B.copy()

    def acceleration(self, q, dq, u):
        """``q''`` of the swing phase under torques ``u``."""
        return kernels.acceleration(self.row, _vec(q), _vec(dq), _vec(u))

    def contact(self, name):
        """The rows ``(a, b)`` of a contact point (``tree``): ``p = sum_i a_i e(q_i) + b_i e'(q_i)``."""
        if name not in self.contacts:
            raise InvalidParameter(f"robot {self.name!r} has no contact {name!r}; its contacts: "
                                   f"{', '.join(self.contacts)}")
        return self.contacts[name]

    @property
    def pinned_contact(self):
        """The contact the coordinates pin at the origin (the stance foot, a wheel's ``spoke 0``)."""
        return next(iter(self.contacts))

    @property
    def swing_contact(self):
        """The contact whose touchdown ends a step, the stance one after the relabelling."""
        return list(self.contacts)[1]

    def hold_rows(self, name):
        """The constraints that holding contact ``name`` on the ground adds: 1 for a point of the
        pinned link (a foot's heel while its toe is pinned: only its height, its distance to the
        pinned point being fixed), else 2 (``kernels.hold_jacobian_into``)."""
        a, b = self.contact(name)
        return 1 if not (np.any(a[1:]) or np.any(b[1:])) else 2

    def held_acceleration(self, q, dq, u, contact=None):
        """``(q'', lambda)`` in double support: ``contact`` (by default the swing foot) held on
        the ground too, ``lambda`` the ground's force on it (N, surface frame), under torques ``u``."""
        name = contact or self.swing_contact
        return kernels.held_acceleration(self.row, *self.contact(name), self.hold_rows(name), _vec(q), _vec(dq),
                                         _vec(u))

    def held_impact(self, q, dq, contact=None):
        """The rigid impact of ``contact`` (by default the swing foot) into double support (the
        stance foot stays, no relabelling): ``(dq+, impulse on the struck point, impulse on the
        stance foot)``."""
        name = contact or self.swing_contact
        return kernels.held_impact(self.row, *self.contact(name), self.hold_rows(name), _vec(q), _vec(dq))

    def stance_force(self, q, dq, u):
        """``(F_t, F_n)``: the ground's force on the stance foot (N, surface frame) that keeps
        it pinned while the swing moves under torques ``u``."""
        q, dq = _vec(q), _vec(dq)
        return kernels.stance_force(self.row, q, dq, self.acceleration(q, dq, u))

    # -- energy --------------------------------------------------------------------------
    def kinetic_energy(self, q, dq):
        return kernels.kinetic_energy(self.row, _vec(q), _vec(dq))

    def potential_energy(self, q):
        return kernels.potential_energy(self.row, _vec(q))

    def energy(self, q, dq):
        return self.kinetic_energy(q, dq) + self.potential_energy(q)

    # -- kinematics (surface frame, stance foot at the origin) ---------------------------
    def positions(self, rows, q, across=None):
        """``(K, 2)`` positions of the points with coefficient rows ``rows`` (K, n) and, where
        given, offsets ``across`` their links (``kernels.point_position``)."""
        q = _vec(q)
        p = kernels.point_positions(np.ascontiguousarray(np.atleast_2d(rows), dtype=float), q)
        if across is not None:
            b = kernels.point_positions(np.ascontiguousarray(np.atleast_2d(across), dtype=float), q)
            p += np.stack((b[:, 1], -b[:, 0]), axis=1)       # sum b_i (cos q_i, -sin q_i)
        return p

    def hip_position(self, q):
        return self.positions(self.hip, q)[0]

    def swing_foot_position(self, q):
        return self.contact_position(self.swing_contact, q)

    def contact_position(self, name, q):
        a, b = self.contact(name)
        return self.positions(a, q, b)[0]

    def mass_positions(self, q):
        """(K, 2) positions of the point masses (centres of mass)."""
        return self.positions(self.coefficients, q, self.coefficients_across)

    def center_of_mass(self, q):
        return self.masses @ self.mass_positions(q) / self.total_mass

    def hip_velocity(self, q, dq):
        return kernels.point_velocity(self.hip, _vec(q), _vec(dq))

    def swing_foot_velocity(self, q, dq):
        return self.contact_velocity(self.swing_contact, q, dq)

    def contact_velocity(self, name, q, dq):
        a, b = self.contact(name)
        v = kernels.point_velocity(a, _vec(q), _vec(dq))
        w = kernels.point_velocity(b, _vec(q), _vec(dq))
        return v + np.array([w[1], -w[0]])              # d/dt sum b_i (cos q_i, -sin q_i)

    def impact(self, q, dq):
        """Rigid impact of the swing foot, then relabelling: ``(q+, dq+, (F_t, F_n))``."""
        from .impact import impact_map

        result = impact_map(self, q, dq)
        return result.q, result.dq, result.impulse


def _vec(x):
    return np.ascontiguousarray(x, dtype=float).reshape(-1)


def load_robot(name_or_path, g=None, slope=0.0, reflected_inertia=False, **parameters):
    """A built-in robot by name or a robot file by path, with parameters changed."""
    return PlanarBiped(load_robot_file(name_or_path), parameters, g, slope, reflected_inertia)


def ThreeLinkBiped(m=1.0, M_H=1.0, M_T=3.0, l=0.75, r=1.0, g=9.81, slope=0.0, leg_inertia=0.0, torso_inertia=0.0):
    """The paper's three-link walker (``three-link.toml``) in the paper's parameters; slope in radians."""
    return load_robot("three-link", g=g, slope=slope, m=m, M_H=M_H, M_T=M_T, l=l, r=r, leg_inertia=leg_inertia,
                      torso_inertia=torso_inertia)
