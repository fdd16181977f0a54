"""The paper's planar three-link biped: torso and two kneeless legs (Grizzle et al. 2001).

Coordinates ``q = (q1, q2, q3)``: stance leg, swing leg, torso, absolute angles from the
surface normal, positive in the walking direction; a leg angle points from its foot to the
hip, the torso angle from the hip to the torso mass. Masses: each leg ``m`` at ``r/2`` from
the hip, ``M_H`` at the hip, ``M_T`` at ``l`` from the hip along the torso. Torques
``u1`` (torso on stance leg) and ``u2`` (torso on swing leg) enter through
``B = [[-1, 0], [0, -1], [1, 1]]``.
"""

import math

import numpy as np

from .planar import PlanarBiped

PARAMETERS = ("m", "M_H", "M_T", "l", "r")


class InvalidParameter(ValueError):
    """A physical parameter that no robot can have."""


class ThreeLinkBiped(PlanarBiped):
    """``ThreeLinkBiped(m=1, M_H=1, M_T=3, l=0.75, r=1, g=9.81, slope=0)``; slope in radians."""

    def __init__(self, m=1.0, M_H=1.0, M_T=3.0, l=0.75, r=1.0, g=9.81, slope=0.0,
                 leg_inertia=0.0, torso_inertia=0.0):
        values = dict(m=m, M_H=M_H, M_T=M_T, l=l, r=r, g=g, leg_inertia=leg_inertia,
                      torso_inertia=torso_inertia)
        for name, value in values.items():
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise InvalidParameter(f"{name} must be a finite number, got {value!r}")
        for name in ("m", "M_T", "l", "r", "g"):
            if values[name] <= 0:
                raise InvalidParameter(f"{name} must be positive, got {values[name]}")
        for name in ("M_H", "leg_inertia", "torso_inertia"):
            if values[name] < 0:
                raise InvalidParameter(f"{name} must not be negative, got {values[name]}")
        if not isinstance(slope, (int, float)) or not abs(slope) < math.pi / 2:
            raise InvalidParameter(f"slope must be an angle in radians within (-pi/2, pi/2), got {slope!r}")
        self.m, self.M_H, self.M_T, self.l, self.r = float(m), float(M_H), float(M_T), float(l), float(r)
        self.leg_inertia, self.torso_inertia = float(leg_inertia), float(torso_inertia)
        r, l = self.r, self.l
        super().__init__(
            coefficients=np.array([
                [r / 2, 0.0, 0.0],   # stance leg mass m
                [r, 0.0, 0.0],       # hip mass M_H
                [r, -r / 2, 0.0],    # swing leg mass m
                [r, 0.0, l],         # torso mass M_T
            ]),
            masses=np.array([self.m, self.M_H, self.m, self.M_T]),
            hip=np.array([r, 0.0, 0.0]),
            swing_foot=np.array([r, -r, 0.0]),
            B=np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]]),
            relabel=np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
            link_inertia=np.array([self.leg_inertia, self.leg_inertia, self.torso_inertia]),
            g=float(g),
            slope=float(slope),
        )

    @property
    def parameters(self):
        return dict(m=self.m, M_H=self.M_H, M_T=self.M_T, l=self.l, r=self.r, g=self.g,
                    slope=self.slope, leg_inertia=self.leg_inertia, torso_inertia=self.torso_inertia)

    def replace(self, **changes):
        """A copy with some parameters changed (``slope`` in radians)."""
        return ThreeLinkBiped(**{**self.parameters, **changes})

    def scaled(self, **multipliers):
        """A copy with parameters multiplied, e.g. ``scaled(M_T=1.5)`` for a 50% heavier torso."""
        unknown = set(multipliers) - set(PARAMETERS) - {"leg_inertia", "torso_inertia"}
        if unknown:
            raise InvalidParameter(f"cannot scale unknown parameter(s) {sorted(unknown)}")
        p = self.parameters
        return self.replace(**{k: p[k] * v for k, v in multipliers.items()})

    def __repr__(self):
        return ("ThreeLinkBiped(m={m}, M_H={M_H}, M_T={M_T}, l={l}, r={r}, g={g}, slope={slope})"
                .format(**self.parameters))
