"""The step's impact, a kernel for the walk to call through a pointer (its code compiled once, on
its own, and only where a walk needs it): the rigid impact that leaves the new stance foot alone
on the ground (``kernels.impact_into``, then the relabelling: ``foot_strike``) or the one into
double support that keeps the stance foot down too (``kernels.held_impact_into``:
``held_strike``), each impulse split along and across the ground where it acts and checked
(``model.impact.impact_violation``)."""

from numba import types

from ..kernel import kernel
from ..linalg import copy_into
from ..model.impact import impact_violation
from ..model.kernels import held_impact_into, impact_into
from ..outcomes import Outcome
from ..terrain.kernels import to_ground_frame
from .options import LIMITS, OPTIONS
from .swing import PROBLEM, SWING, pivots
from .system import SYSTEM

_f = types.float64
#: ``impact(system, reset, x_minus, ground, stance_ground) -> outcome``
IMPACT_SIGNATURE = types.int64(SYSTEM, types.int64, types.float64[::1], _f, _f)
IMPACT_KERNEL = types.FunctionType(IMPACT_SIGNATURE)


@kernel(IMPACT_SIGNATURE, description="the impact")
def foot_strike(system, reset, x_minus, ground, stance_ground):
    """The impact at ``x_minus`` that leaves the struck foot alone on the ground
    (``kernels.impact_into``, then the relabelling), into ``SWING.q_plus``, ``dq_plus``, its
    impulse along and across the ground where the foot lands (inclination ``ground``) and the old
    stance foot's velocity across the ground it leaves (``stance_ground``). Returns the outcome of
    the impact's checks. (``reset`` is the cycle's, ``IMPACT``.)"""
    data, W = system.data, system.work
    P, L, Opt = PROBLEM.plant(data), PROBLEM.limits(data), PROBLEM.options(data)
    n = SWING.n(W)
    impulse, v_old = SWING.impulse(W), SWING.v_old(W)
    impact_into(P, x_minus[:n], x_minus[n:2 * n], SWING.q_plus(W), SWING.dq_plus(W), impulse, v_old, SWING.K(W),
                SWING.impact_work(W), pivots(system.ints, n, SWING.p(W))[2])
    to_ground_frame(impulse, ground)
    to_ground_frame(v_old, stance_ground)
    return impact_violation(OPTIONS.check_normal_impulse(Opt) != 0, LIMITS.friction(L),
                            OPTIONS.check_stance_foot_lifts(Opt) != 0, impulse, v_old[1])


@kernel(IMPACT_SIGNATURE, description="the impact into double support")
def held_strike(system, reset, x_minus, ground, stance_ground):
    """The impact at ``x_minus`` into double support (``kernels.held_impact_into``: the stance
    foot stays, no relabelling), as ``foot_strike``; both impulses are checked. (``reset`` is the
    cycle's, ``IMPACT_HOLD``.)"""
    data, W = system.data, system.work
    P, L, Opt = PROBLEM.plant(data), PROBLEM.limits(data), PROBLEM.options(data)
    n = SWING.n(W)
    q, dq = x_minus[:n], x_minus[n:2 * n]
    impulse, old = SWING.impulse(W), SWING.held_impulse(W)
    held_impact_into(P, q, dq, SWING.dq_plus(W), impulse, old, SWING.Mh(W), SWING.cd(W), SWING.sd(W), SWING.Jh(W),
                     SWING.Yh(W), SWING.impact_work(W), pivots(system.ints, n, SWING.p(W))[2])
    copy_into(SWING.q_plus(W), q)
    to_ground_frame(impulse, ground)
    to_ground_frame(old, stance_ground)
    check_normal, friction = OPTIONS.check_normal_impulse(Opt) != 0, LIMITS.friction(L)
    outcome = impact_violation(check_normal, friction, False, impulse, 0.0)
    return outcome if outcome != Outcome.COMPLETED else impact_violation(check_normal, friction, False, old, 0.0)


def for_cycle(domains):
    """The impact kernel of a cycle of domains: into double support where the first domain holds
    the swing foot, else the plain one (each compiled only when a walk needs it)."""
    return held_strike if domains[0].holds else foot_strike
