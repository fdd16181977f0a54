"""The rigid impact of the swing foot, its validity checks, and the Python view of both.

The impact itself is ``kernels.impact_into`` (the model of Grizzle, Abba & Plestan 2001). It
is valid when the normal impulse on the new stance foot is positive, the impulse lies inside
the friction cone ``|F_t| <= mu F_n`` (when the floor has a friction coefficient,
``sim.Contact``) and the old stance foot leaves the ground; ``ImpactChecks`` switches the
first and last on or off, and ``impact_violation`` (compiled, shared by the walk) names the
first condition violated.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..outcomes import Outcome
from . import kernels


@dataclass(frozen=True)
class ImpactChecks:
    """Validity conditions of an impact besides friction (which is the floor's, ``sim.Contact``)."""

    positive_normal_impulse: bool = True
    stance_foot_lifts: bool = True

    def flags(self):
        """``(positive_normal_impulse, stance_foot_lifts)`` as floats, for the compiled walk."""
        return float(self.positive_normal_impulse), float(self.stance_foot_lifts)


@njit(cache=True, _nrt=False)
def impact_violation(positive_normal_impulse, friction, stance_foot_lifts, impulse, old_stance_vy):
    """The ``Outcome`` of the first violated condition, or ``COMPLETED`` when the impact is valid."""
    F_t, F_n = impulse[0], impulse[1]
    if positive_normal_impulse and not F_n > 0:
        return Outcome.NEGATIVE_NORMAL_IMPULSE
    if friction == friction and abs(F_t) > friction * F_n:
        return Outcome.FOOT_SLIPS
    if stance_foot_lifts and not old_stance_vy > 0:
        return Outcome.STANCE_FOOT_STAYS
    return Outcome.COMPLETED


@dataclass(frozen=True)
class ImpactResult:
    q: np.ndarray          # post-impact configuration, relabelled
    dq: np.ndarray         # post-impact velocity, relabelled
    impulse: np.ndarray    # (tangential, normal) impulse on the new stance foot, N s
    old_stance_foot_velocity: np.ndarray  # of the old stance foot just after the impact, surface frame, m/s

    def violation(self, checks, friction=None):
        """The label of the first violated validity condition (``friction``: the floor's
        Coulomb coefficient, None for none), or None."""
        normal, lifts = checks.flags()
        mu = math.nan if friction is None else float(friction)
        code = Outcome(impact_violation(normal, mu, lifts, self.impulse, self.old_stance_foot_velocity[1]))
        return None if code == Outcome.COMPLETED else code.label


def impact_map(model, q, dq):
    """Apply the rigid impact at pre-impact state ``(q, dq)`` and relabel the legs."""
    q_plus, dq_plus, impulse, v = kernels.impact(model.row, np.ascontiguousarray(q, float),
                                                 np.ascontiguousarray(dq, float))
    return ImpactResult(q=q_plus, dq=dq_plus, impulse=impulse, old_stance_foot_velocity=v)
