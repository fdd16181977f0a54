"""A planar five-link biped with knees (torso, two thighs, two shins): the paper's future work,
built from the same point-mass tree as the three-link walker, with no change to the code of
``PlanarBiped`` or of the impact map.

Coordinates, absolute from the surface normal and positive in the walking direction, each
segment pointing from its lower end to its upper end: ``q1`` stance shin (foot to knee),
``q2`` stance thigh (knee to hip), ``q3`` swing thigh (knee to hip), ``q4`` swing shin
(foot to knee), ``q5`` torso (hip to torso mass). Each shin and thigh has its mass at its
midpoint, ``M_H`` sits at the hip and ``M_T`` at ``l`` along the torso. Torques
``u = (stance knee, swing knee, stance hip, swing hip)``, each acting positively on the upper
body of its joint. At impact the legs swap: ``R`` exchanges ``q1 <-> q4`` and ``q2 <-> q3``.
"""

import numpy as np

from .planar import PlanarBiped
from .three_link import InvalidParameter


class FiveLinkBiped(PlanarBiped):
    def __init__(self, m_shin=0.5, m_thigh=0.5, M_H=1.0, M_T=3.0, shin=0.5, thigh=0.5, l=0.75,
                 g=9.81, slope=0.0):
        for name, value in dict(m_shin=m_shin, m_thigh=m_thigh, M_T=M_T, shin=shin, thigh=thigh, l=l,
                                g=g).items():
            if not value > 0:
                raise InvalidParameter(f"{name} must be positive, got {value}")
        if M_H < 0:
            raise InvalidParameter(f"M_H must not be negative, got {M_H}")
        s, t = float(shin), float(thigh)
        hip = np.array([s, t, 0.0, 0.0, 0.0])
        super().__init__(
            coefficients=np.array([
                [s / 2, 0, 0, 0, 0],        # stance shin
                [s, t / 2, 0, 0, 0],        # stance thigh
                hip,                        # hip mass M_H
                [s, t, -t / 2, 0, 0],       # swing thigh
                [s, t, -t, -s / 2, 0],      # swing shin
                [s, t, 0, 0, l],            # torso M_T
            ], dtype=float),
            masses=np.array([m_shin, m_thigh, M_H, m_thigh, m_shin, M_T], dtype=float),
            hip=hip,
            swing_foot=np.array([s, t, -t, -s, 0.0]),
            B=np.array([
                [-1, 0, 0, 0],
                [1, 0, -1, 0],
                [0, 1, 0, -1],
                [0, -1, 0, 0],
                [0, 0, 1, 1],
            ], dtype=float),
            relabel=np.array([
                [0, 0, 0, 1, 0],
                [0, 0, 1, 0, 0],
                [0, 1, 0, 0, 0],
                [1, 0, 0, 0, 0],
                [0, 0, 0, 0, 1],
            ], dtype=float),
            link_inertia=np.zeros(5),
            g=float(g),
            slope=float(slope),
        )
