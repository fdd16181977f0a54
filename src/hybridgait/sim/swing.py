"""The swing phase of a walker as a system of the integrator: closed loop, guards, statistics.

State ``x = (q, q', z)``: the configuration, its rate and the controller's internal states.
The right-hand side is the plant driven by the controller::

    u = regularize(nominal model, outputs, v),   (v, z') = law(q, q', y, y', z),
    q'' = M^{-1} (G - C q' + B u)                 on the plant (the true robot and slope).

Torques are clipped to ``+-torque_limit`` when the limit saturates. The system's ``data`` is a
``PROBLEM`` row (the plant, the controller's model, outputs and parameters, the guard, the
limits, the options, the integrator's settings), its ``work`` a ``SWING`` row (scratch,
statistics and samples) and its ``ints`` ``(samples written, next sample, evaluations,
pivots...)``. The right-hand side keeps the state it was last evaluated at, its torques,
accelerations and the sines and cosines of ``q`` (``current``), so that the guards and
statistics at a state the integrator has just evaluated cost no second evaluation. Guards
(events), by name in ``GUARD_NAMES``; a guard that does not apply is off (``directions``:
direction 0, never evaluated):

0. ``step_end``, the end of the step: the phase ``c q`` reaching the switching value upward (the paper's
   ``q1 = q1_ref``), or the swing foot reaching the ground moving down more than
   ``min_step`` ahead of the stance foot: ``max(y_foot, min_step - x_foot)`` crossing zero
   downward (the second term keeps the start of the step and a dip below the surface behind
   ``min_step`` from counting);
1. ``fall``: ``min(hip height - fall height, lowest centre of mass height)`` crossing zero downward;
2. ``torque_limit``, with an unsaturated torque limit, ``limit - max |u_i|`` crossing zero downward;
3. ``speed_limit``, with a speed limit, ``limit - max |(B^T q')_i|``;
4. ``stance_lifts``, with a friction coefficient: the stance foot's normal force ``F_n``;
5. ``stance_slips``, with a friction coefficient: ``mu F_n - |F_t|``;
6. ``scuffs``, with scuffing failing, ``max(y_foot + clearance, min_step - (x_foot - x_lift), x_foot - min_step)``:
   the swing foot below ``-clearance`` more than ``min_step`` past where it lifted off
   (``x_lift``, at the step's start) and behind the step's end region (``min_step`` ahead of the
   stance foot, where a foot that touches the surface ends the step, or, by a switching guard,
   touches down early: the paper's Assumption 1, not checked);
7. ``phase``, in a domain that ends at a phase value (``domains``): ``c q - exit_phase`` upward;
8. ``held_lifts``, in a domain that holds a contact on the ground besides the stance foot: its
   normal force;
9. ``held_slips``, there, with a friction coefficient: ``mu F_n - |F_t|`` of the held contact;
10. ``touches``, in a domain that ends where a contact point touches the ground: that point's
    height over the ground (the next domain's held contact, ``domains``).

In a domain that holds a contact (double support) the dynamics are constrained, ``M q'' =
G - C q' + B u + J^T lambda`` with ``J q'' + J' q' = 0`` (``J`` the held point's Jacobian,
``lambda`` the ground's force on it: ``kernels.constrain_into``); the controller regularizes its
law through the same constraint on its nominal model, giving the domain's controlled outputs
(``domains.Domain.controlled``, at most the held chain's degrees of freedom) their desired
acceleration with the least torque (``regularization.regularize_held_into``). A point of the
stance foot's own link (its heel) is held by its height alone (``kernels.hold_jacobian_into``),
and the stance foot's friction is then the whole foot's (toe and heel). The stance foot's force is then Newton's total
less ``lambda``; the step's guard and scuffing are off there.

Heights are over the ground (``terrain``): ``y_foot = y_stance + y - H_k(x_stance + x)`` for the
swing foot at ``(x, y)`` from the stance foot, which stands at ``(x_stance, y_stance)``
(``tail``); forces are along and across the ground under the stance foot. The base plane's
slope tilts gravity (the plant's row); on it ``H = 0`` and the stance foot stays at ``y = 0``.

Each accepted step folds, at its end point, the peak ``|u_i|``, the peak joint rate
``|(B^T q')_i|`` and mechanical power ``|u_i (B^T q')_i|``, the range of the stance force's
normal component and the largest ``|F_t| / F_n`` (infinite where ``F_n <= 0``), and the swing
foot's lowest height (at the end point and the step's midpoint); when sampling, it appends the
states at ``0, dt, 2 dt, ..`` to the sample buffer.
"""

from math import inf

import numpy as np
from numba import njit

from ..control.outputs import OUTPUTS, bezier_value, outputs_into
from ..control.regularization import regularize_held_into, regularize_into
from ..kernel import kernel
from ..layout import Layout
from ..linalg import lu_factor, lu_solve
from ..model.kernels import (ROBOT, constrain_into, differences_into, drift_into, hold_force_into, hold_jacobian_into,
                             impact_work_size, mass_matrix_into, point_height, point_position, stance_force_into,
                             trig_into)
from ..terrain.kernels import to_ground_frame
from ..views import vector_view
from .integrator import poly_into
from .domains import DOMAINS
from .options import GUARD, LIMITS, OPTIONS, SWITCH
from .system import GUARD_SIGNATURE, ON_STEP_SIGNATURE, RHS_SIGNATURE, START_SIGNATURE

GUARD_NAMES = ("step_end", "fall", "torque_limit", "speed_limit", "stance_lifts", "stance_slips", "scuffs", "phase",
               "held_lifts", "held_slips", "touches")
STEP_END, FALL, TORQUE_LIMIT, SPEED_LIMIT, STANCE_LIFTS, STANCE_SLIPS, SCUFFS, PHASE, HELD_LIFTS, HELD_SLIPS, TOUCHES = \
    range(len(GUARD_NAMES))
#: the sample buffer's row: ``(t, x, u, F_t, F_n, step, stance_x, stance_y, domain)``: six columns past ``u``
SAMPLE_EXTRA = 6

PROBLEM = Layout("Problem", """
    plant_size:int
    nominal_size:int
    outputs_size:int
    params_size:int
    guard_size:int
    limits_size:int
    options_size:int
    settings_size:int
    terrain_size:int
    domains_size:int
    plant:plant_size          the true robot on the true slope (model.kernels.ROBOT)
    nominal:nominal_size      the controller's model: the robot and slope it assumes (ROBOT)
    outputs:outputs_size      the virtual constraints (control.outputs.OUTPUTS)
    params:params_size        the controller's parameters (its own layout), in the cycle's first domain
    guard:guard_size          where a step ends (options.GUARD)
    limits:limits_size        the actuators' limits and the floor (options.LIMITS)
    options:options_size      the walk's options (options.OPTIONS)
    settings:settings_size    the integrator's (integrator.SETTINGS)
    terrain:terrain_size      the ground (terrain.kernels.TERRAIN)
    domains:domains_size      the cycle of domains (domains.DOMAINS)
""")

SWING = Layout("Swing", """
    n:int          coordinates
    m:int          inputs
    p:int          outputs
    nz:int         the controller's states
    nx:int         2 n + nz, the state x = (q, q', z)
    nd:int         the domains of a step (domains.DOMAINS.count)
    ws:int         the law's scratch
    rows:int       the sample buffer's rows
    cols:int       1 + nx + m + SAMPLE_EXTRA
    nk:int         n + 4, the impact's system
    kw:int         the impact's scratch (model.kernels.impact_work_size)
    s:n            sin q at the state last evaluated (at)
    c:n            cos q there
    cd:n,n         cos(q_i - q_j)
    sd:n,n         sin(q_i - q_j)
    M:n,n          a mass matrix, then its LU factors
    drift:n        G - C q' (nominal), then M^-1 of it
    XB:m,n         (M^-1 B)^T (nominal)
    A:p,m          the decoupling matrix J_y M^-1 B, then its LU factors
    Ac:p,m         the controlled outputs' rows of it through a held contact (regularize_held_into)
    h:p            h_d(theta)
    dh:p           dh_d/dtheta
    ddh:p          d^2h_d/dtheta^2
    y:p            rad, the outputs
    dy:p           rad/s, their rates
    Jy:p,n         dy/dq
    bias:p         -h_d'' theta'^2
    v:p            rad/s^2, the law's desired output acceleration
    dz:nz          the law's state rates
    law_work:ws    the law's scratch
    u:m            N m, the torques at the state last evaluated
    tau:m          N m, the domain's torque curves there (domains.DOMAINS.torque_curves; 0: none)
    acc:n          rad/s^2, q'' there
    at:nx          the state last evaluated (NaN: none yet)
    f:nx           the right-hand side's value where a guard evaluates it
    F:2            N, the stance foot's force (F_t, F_n), in the frame of the ground under it
    sg:n           sin q of a guard's state
    cg:n           cos q of a guard's state
    xtmp:nx        a state on a step's dense output
    peak:m         N m, the step's largest |u_i|
    speed:m        rad/s, its largest |(B^T q')_i|
    power:m        W, its largest |u_i (B^T q')_i|
    force:3        (least F_n N, most F_n N, largest |F_t| / F_n) over the step
    lowest:1       m, the swing foot's lowest height over the ground over the step
    lift:1         m, the swing foot's advance where the step started
    tail:6         (s, 1, m, m, rad, 1) the step's start and index, its stance foot (x, y, ground's incline), domain
    samples:rows,cols  the sampled motion (t, x, u, F_t, F_n, step, stance_x, stance_y, domain)
    x:nx           the walk's state
    x_minus:nx     a swing phase's end state
    x_plus:nx      the state after an impact
    q_plus:n       rad, the configuration after an impact, relabelled
    dq_plus:n      rad/s, its rates
    durations:nd   s, the time the step spends in each domain (NaN: none)
    domain_force:nd,2  N, the least normal force of the stance foot and of the held foot in each domain (inf: none)
    footfall:2     m, where the swing foot lands: (x along the base plane, y over it)
    impulse:2      N s, the impact's (tangential, normal) impulse on the struck foot, along and across the ground
    v_old:2        m/s, the old stance foot's velocity just after the impact, in the frame of the ground under it
    K:nk,nk        the impact's system
    impact_work:kw the impact's scratch
    Jh:2,n         m, the held contact's Jacobian
    Yh:2,n         M^-1 J^T, by rows (kernels.constrain_into)
    Mh:n,n         kg m^2, the mass matrix at an impact into double support
    jbias:2        m/s^2, J' q' of the held foot
    lam:2          N, the ground's force on the held foot (base frame) at the state last evaluated
    Fh:2           N, a guard's (F_t, F_n) on the held foot
    hold:3         (m, m, rad) where the held contact is, and the ground's inclination there
    held_impulse:2 N s, an impact into double support's impulse on the stance foot, in the frame of the ground under it
""")
#: ints: (samples written, index of the next sample time, right-hand-side evaluations), then the
#: pivots of the mass matrix (n), the decoupling matrix (p) and the impact's system (n + 4): ``pivots``
COUNTS = 3


def ints_size(n, p):
    return COUNTS + 2 * n + p + 4


@njit(cache=True, _nrt=False, inline="always")
def pivots(ints, n, p):
    """The pivots of a walker's ``ints``: of the mass matrix, the decoupling matrix, the impact's system."""
    return vector_view(ints, COUNTS, n), vector_view(ints, COUNTS + n, p), vector_view(ints, COUNTS + n + p, n + 4)


def scratch(n, m, p, nz, ws, sample_rows, nd=1):
    """A ``SWING`` row for a walker of these sizes (``nd`` domains a step), its last state none,
    and its ``ints``."""
    nx = 2 * n + nz
    work = SWING.empty(n=n, m=m, p=p, nz=nz, nx=nx, nd=nd, ws=max(ws, 1), rows=max(sample_rows, 1),
                       cols=1 + nx + m + SAMPLE_EXTRA, nk=n + 4, kw=impact_work_size(n))
    SWING.read(work).at[:] = np.nan
    return work, np.zeros(ints_size(n, p), np.int64)


@njit(cache=True, _nrt=False, inline="always")
def _counts(ints):
    return vector_view(ints, 0, COUNTS)


@njit(cache=True, _nrt=False, inline="always")
def holds_contact(system):
    """Whether the walker's current domain holds a contact besides the stance foot."""
    return DOMAINS.holds(PROBLEM.domains(system.data))[int(SWING.tail(system.work)[5])] != 0


@njit(cache=True, _nrt=False, inline="always")
def domain_params(data, domain):
    """The controller's parameters in ``domain`` of the cycle: the problem's in the first, the
    cycle's own in the others (``domains.DOMAINS.params``)."""
    return PROBLEM.params(data) if domain == 0 else DOMAINS.params(PROBLEM.domains(data))[domain]


@njit(cache=True, _nrt=False, inline="always")
def domain_outputs(data, domain):
    """The virtual constraints in ``domain`` of the cycle: the problem's in the first, the
    cycle's own in the others (``domains.DOMAINS.outputs``)."""
    return PROBLEM.outputs(data) if domain == 0 else DOMAINS.outputs(PROBLEM.domains(data))[domain]


@njit(cache=True, _nrt=False, inline="always")
def _torque_curves_into(D, O, domain, q, tau):
    """``tau``: the torque curves of ``domain`` (``DOMAINS`` row ``D``) at ``q``, in the phase of its
    outputs ``O`` (0 for the motors that have none)."""
    free, curves, tc = DOMAINS.free(D)[domain], DOMAINS.torque_curves(D)[domain], DOMAINS.tc(D)
    c = OUTPUTS.c(O)
    theta = 0.0
    for j in range(q.size):
        theta += c[j] * q[j]
    s = (theta - OUTPUTS.theta_plus(O)) / (OUTPUTS.theta_minus(O) - OUTPUTS.theta_plus(O))
    for k in range(tau.size):
        tau[k] = 0.0 if free[k] != 0.0 else bezier_value(curves, k * tc, tc, s)


@njit(cache=True, _nrt=False, inline="always")
def _torques(system, x, holding):
    """``u`` (``SWING.u``): the controller's torques at ``x``, with the trigonometric values of ``q``;
    with ``holding`` (a constant of the kernel), regularized through the held contact where the
    domain holds one."""
    data, W, ints = system.data, system.work, system.ints
    n, p = SWING.n(W), SWING.p(W)
    q, dq = x[:n], x[n:2 * n]
    s, c, cd, sd, u = SWING.s(W), SWING.c(W), SWING.cd(W), SWING.sd(W), SWING.u(W)
    trig_into(q, s, c)
    differences_into(s, c, cd, sd)
    if p == 0:
        for k in range(u.size):
            u[k] = 0.0
        return
    y, dy, Jy, bias, v = SWING.y(W), SWING.dy(W), SWING.Jy(W), SWING.bias(W), SWING.v(W)
    domain = int(SWING.tail(W)[5])
    O = domain_outputs(data, domain)
    outputs_into(O, q, dq, SWING.h(W), SWING.dh(W), SWING.ddh(W), y, dy, Jy, bias)
    system.law(domain_params(data, domain), q, dq, s, c, y, dy, x[2 * n:], v, SWING.dz(W),
               SWING.law_work(W))
    piv, piv_out, _ = pivots(ints, n, p)
    if holding and holds_contact(system):
        D, tau = PROBLEM.domains(data), SWING.tau(W)
        _torque_curves_into(D, O, domain, q, tau)
        regularize_held_into(PROBLEM.nominal(data), s, c, cd, sd, dq, Jy, bias, v, DOMAINS.controlled(D)[domain],
                             DOMAINS.free(D)[domain], tau, DOMAINS.nominal_held(D)[domain],
                             DOMAINS.nominal_held_b(D)[domain],
                             int(DOMAINS.hold_rows(D)[domain]), SWING.hold(W)[2], u, SWING.M(W), piv, SWING.drift(W),
                             SWING.XB(W), SWING.A(W), piv_out, SWING.Jh(W), SWING.jbias(W), SWING.Yh(W), SWING.lam(W),
                             SWING.Ac(W))
    else:
        regularize_into(PROBLEM.nominal(data), s, c, cd, sd, dq, Jy, bias, v, u, SWING.M(W), piv, SWING.drift(W),
                        SWING.XB(W), SWING.A(W), piv_out)
    L = PROBLEM.limits(data)
    limit = LIMITS.torque_limit(L)
    if LIMITS.saturate(L) != 0 and limit < inf:
        for k in range(u.size):
            u[k] = min(max(u[k], -limit), limit)


@njit(cache=True, _nrt=False, inline="always")
def _closed_loop(system, y, dydt, holding):
    """The closed loop's ``x' = f(x)``: the plant driven by the controller's torques; with
    ``holding`` (a constant of the kernel), constrained where the domain holds a contact."""
    x, out, W = y, dydt, system.work
    P = PROBLEM.plant(system.data)
    n, m = SWING.n(W), SWING.m(W)
    dq = x[n:2 * n]
    _torques(system, x, holding)
    dz, u, acc_at, at = SWING.dz(W), SWING.u(W), SWING.acc(W), SWING.at(W)
    for i in range(x.size - 2 * n):
        out[2 * n + i] = dz[i]
    acc = out[n:2 * n]
    M, piv = SWING.M(W), pivots(system.ints, n, SWING.p(W))[0]
    mass_matrix_into(P, SWING.cd(W), SWING.sd(W), M)
    drift_into(P, SWING.s(W), SWING.c(W), SWING.sd(W), dq, acc)
    B = ROBOT.B(P)
    for i in range(n):
        bu = 0.0
        for k in range(m):
            bu += B[i, k] * u[k]
        acc[i] += bu
    lu_factor(M, piv)
    lu_solve(M, piv, acc)
    if holding and holds_contact(system):
        J, jbias, D, d = SWING.Jh(W), SWING.jbias(W), PROBLEM.domains(system.data), int(SWING.tail(W)[5])
        rows, incline, lam = int(DOMAINS.hold_rows(D)[d]), SWING.hold(W)[2], SWING.lam(W)
        hold_jacobian_into(DOMAINS.held(D)[d], DOMAINS.held_b(D)[d], SWING.s(W), SWING.c(W), dq, rows, incline, J,
                           jbias)
        constrain_into(M, piv, J, acc, jbias, SWING.Yh(W), lam, rows)
        hold_force_into(lam, rows, incline)
    for i in range(n):
        out[i] = dq[i]
        acc_at[i] = acc[i]
    for j in range(x.size):
        at[j] = x[j]
    _counts(system.ints)[2] += 1


@kernel(RHS_SIGNATURE, description="the closed loop")
def swing_rhs(system, t, y, dydt):
    """The closed loop's ``x' = f(x)`` of a cycle whose domains hold one contact each, written once
    for every robot: the walks run its form generated for their robot (``fused``), which the
    tests hold to it."""
    _closed_loop(system, y, dydt, False)


@kernel(RHS_SIGNATURE, description="the closed loop in double support")
def held_rhs(system, t, y, dydt):
    """The closed loop's ``x' = f(x)`` of a cycle with double support (``swing``'s notes)."""
    _closed_loop(system, y, dydt, True)


@njit(cache=True, _nrt=False)
def current(system, rhs, x):
    """Make ``u``, ``acc``, ``s``, ``c`` those at ``x``: nothing to do where the right-hand side
    was last evaluated at ``x``; else it is evaluated there (into ``f``)."""
    at = SWING.at(system.work)
    for j in range(x.size):
        if at[j] != x[j]:
            rhs(system, 0.0, x, SWING.f(system.work))
            return


@njit(cache=True, _nrt=False)
def stance_force_at(system, rhs, x):
    """``F = (F_t, F_n)`` on the stance foot at ``x`` (see ``kernels.stance_force_into``), along
    and across the ground under it."""
    current(system, rhs, x)
    W = system.work
    n = SWING.n(W)
    F = SWING.F(W)
    stance_force_into(PROBLEM.plant(system.data), SWING.s(W), SWING.c(W), x[n:2 * n], SWING.acc(W), F)
    if holds_contact(system):
        lam = SWING.lam(W)
        F[0], F[1] = F[0] - lam[0], F[1] - lam[1]
    to_ground_frame(F, SWING.tail(W)[4])


@njit(cache=True, _nrt=False)
def held_force(system, rhs, x, F):
    """``F = (F_t, F_n)``: the ground's force on the held contact at ``x``, along and across the
    ground under it."""
    current(system, rhs, x)
    lam = SWING.lam(system.work)
    F[0], F[1] = lam[0], lam[1]
    to_ground_frame(F, SWING.hold(system.work)[2])


@njit(cache=True, _nrt=False)
def point_over_ground(system, a, b, q):
    """``(advance, height)`` of the point with rows ``a``, ``b`` (``kernels.point_position``) at
    ``q``: ahead of the stance foot along the base plane, and over the ground there (the terrain
    of this step); leaves ``sin q``, ``cos q`` in ``sg``, ``cg``."""
    W, data = system.work, system.data
    sg, cg, tail = SWING.sg(W), SWING.cg(W), SWING.tail(W)
    for j in range(q.size):
        sg[j], cg[j] = np.sin(q[j]), np.cos(q[j])
    x, y = point_position(a, b, sg, cg)
    x_s, y_s = tail[2], tail[3]
    return x, (y_s + y) - system.ground(PROBLEM.terrain(data), int(tail[1]), x_s, y_s, x_s + x)[0]


@njit(cache=True, _nrt=False, inline="always")
def swing_foot(system, q):
    """``(advance, height)`` of the swing foot at ``q`` (``point_over_ground``)."""
    P = PROBLEM.plant(system.data)
    return point_over_ground(system, ROBOT.foot(P), ROBOT.foot_b(P), q)


@njit(cache=True, _nrt=False)
def ground_clearance(P, q, cg, sg, fall_height):
    """``min(hip height - fall height, lowest centre of mass height)``: negative, the walker fell
    (``cg``, ``sg``: scratch for ``cos q``, ``sin q``)."""
    across = ROBOT.across(P) != 0
    for j in range(q.size):
        cg[j] = np.cos(q[j])
        sg[j] = np.sin(q[j]) if across else 0.0
    hip, A, A_b = ROBOT.hip(P), ROBOT.A(P), ROBOT.A_b(P)
    lowest = inf
    height = -fall_height
    for j in range(q.size):
        height += hip[j] * cg[j]
    for k in range(A.shape[0]):
        lowest = min(lowest, point_height(A[k], cg) - point_height(A_b[k], sg))
    return min(height, lowest)


@njit(cache=True, _nrt=False)
def joint_rate(B, dq, k):
    """Actuator ``k``'s joint rate ``(B^T q')_k``."""
    w = 0.0
    for i in range(dq.size):
        w += B[i, k] * dq[i]
    return w


@njit(cache=True, _nrt=False, inline="always")
def phase(G, x, n):
    """The gait's phase ``c q`` at ``x`` (``G`` a ``GUARD`` row)."""
    c = GUARD.c(G)
    theta = 0.0
    for j in range(n):
        theta += c[j] * x[j]
    return theta


@njit(cache=True, _nrt=False, inline="always")
def _guard(system, rhs, k, y, holding):
    """The value of guard ``k`` (``GUARD_NAMES``) at ``y``; the held foot's guards with
    ``holding`` (a constant of the kernel) only."""
    x, W, data = y, system.work, system.data
    P, L, G = PROBLEM.plant(data), PROBLEM.limits(data), PROBLEM.guard(data)
    n = SWING.n(W)
    if k == STEP_END:
        if GUARD.kind(G) == SWITCH:
            return phase(G, x, n) - GUARD.value(G)
        advance, height = swing_foot(system, x[:n])
        return max(height, GUARD.min_step(G) - advance)
    if k == PHASE:
        return phase(G, x, n) - DOMAINS.exit_phase(PROBLEM.domains(data))[int(SWING.tail(W)[5])]
    if holding and k == TOUCHES:             # the next domain's held contact
        D = PROBLEM.domains(data)
        d = int(DOMAINS.next(D)[int(SWING.tail(W)[5]), TOUCHES])
        return point_over_ground(system, DOMAINS.held(D)[d], DOMAINS.held_b(D)[d], x[:n])[1]
    if holding and (k == HELD_LIFTS or k == HELD_SLIPS):
        F = SWING.Fh(W)
        held_force(system, rhs, x, F)
        return F[1] if k == HELD_LIFTS else LIMITS.friction(L) * F[1] - abs(F[0])
    if k == FALL:
        return ground_clearance(P, x[:n], SWING.cg(W), SWING.sg(W), OPTIONS.fall_hip_height(PROBLEM.options(data)))
    if k == TORQUE_LIMIT:
        current(system, rhs, x)
        u = SWING.u(W)
        peak = 0.0
        for i in range(u.size):
            peak = max(peak, abs(u[i]))
        return LIMITS.torque_limit(L) - peak
    if k == SPEED_LIMIT:
        B = ROBOT.B(P)
        peak = 0.0
        for i in range(B.shape[1]):
            peak = max(peak, abs(joint_rate(B, x[n:2 * n], i)))
        return LIMITS.speed_limit(L) - peak
    if k == STANCE_LIFTS or k == STANCE_SLIPS:
        stance_force_at(system, rhs, x)
        F = SWING.F(W)
        if k == STANCE_LIFTS:
            return F[1]
        if holding and holds_contact(system) and DOMAINS.hold_rows(PROBLEM.domains(data))[int(SWING.tail(W)[5])] == 1:
            Fh = SWING.Fh(W)                 # a point of the stance foot held too: the whole foot's cone
            held_force(system, rhs, x, Fh)
            return LIMITS.friction(L) * (F[1] + Fh[1]) - abs(F[0] + Fh[0])
        return LIMITS.friction(L) * F[1] - abs(F[0])
    advance, height = swing_foot(system, x[:n])
    min_step = GUARD.min_step(G)
    return max(height + LIMITS.clearance(L), min_step - (advance - SWING.lift(W)[0]), advance - min_step)


@kernel(GUARD_SIGNATURE, description="its guards")
def swing_guard(system, rhs, k, t, y):
    """The value of guard ``k`` at ``y`` in a cycle whose domains hold one contact each."""
    return _guard(system, rhs, k, y, False)


@kernel(GUARD_SIGNATURE, description="its guards in double support")
def held_guard(system, rhs, k, t, y):
    """The value of guard ``k`` at ``y`` in a cycle with double support."""
    return _guard(system, rhs, k, y, True)


def directions(guard, limits):
    """The direction of each guard's event (``integrator``) for a ``StepGuard`` and a ``LIMITS``
    row: the step's end upward for a switching guard, downward otherwise; a fall and the limits
    downward; 0 for the limits that are off (no torque limit or a saturating one, no speed
    limit, no friction, scuffing ignored), which the integrator then never evaluates."""
    L = LIMITS.read(limits)
    d = np.full(len(GUARD_NAMES), -1.0)
    d[STEP_END] = 1.0 if guard.kind == "switch" else -1.0
    if not (L.torque_limit < inf and L.saturate == 0):
        d[TORQUE_LIMIT] = 0.0
    if not L.speed_limit < inf:
        d[SPEED_LIMIT] = 0.0
    if L.friction != L.friction:
        d[STANCE_LIFTS], d[STANCE_SLIPS], d[HELD_SLIPS] = 0.0, 0.0, 0.0
    if L.scuff == 0:
        d[SCUFFS] = 0.0
    d[PHASE] = d[HELD_LIFTS] = d[TOUCHES] = 0.0      # on in the domains that end by them (domains.pack)
    return d


@njit(cache=True, _nrt=False, inline="always")
def _fold(system, x, ft, fn, normal):
    """Fold the torques, joint rates and powers at ``x``, the stance foot's ``normal`` force and
    the ratio ``|ft| / fn`` of the force whose friction cone binds into the step's statistics."""
    W = system.work
    n = SWING.n(W)
    B, u = ROBOT.B(PROBLEM.plant(system.data)), SWING.u(W)
    peak, speed, power, force = SWING.peak(W), SWING.speed(W), SWING.power(W), SWING.force(W)
    for i in range(u.size):
        w = joint_rate(B, x[n:2 * n], i)
        peak[i] = max(peak[i], abs(u[i]))
        speed[i] = max(speed[i], abs(w))
        power[i] = max(power[i], abs(u[i] * w))
    force[0], force[1] = min(force[0], normal), max(force[1], normal)
    force[2] = max(force[2], abs(ft) / fn if fn > 0 else inf)
    least = SWING.domain_force(W)[int(SWING.tail(W)[5])]
    least[0] = min(least[0], normal)


@njit(cache=True, _nrt=False)
def fold_stats(system, rhs, x):
    """Fold the torques, joint rates, powers and stance force at ``x`` into the step's statistics."""
    stance_force_at(system, rhs, x)
    F = SWING.F(system.work)
    _fold(system, x, F[0], F[1], F[1])


@njit(cache=True, _nrt=False)
def fold_held_stats(system, rhs, x):
    """``fold_stats``, and in a domain that holds a contact, its normal force; where it holds a
    point of the stance foot (its heel), the friction ratio is the whole foot's, whose cone the
    walk asks (``stance_slips``), the normal force the pinned point's (a cycle with double
    support: the walkers of one contact compile none of it; measured 0.8 s of swing_on_step)."""
    if not holds_contact(system):
        fold_stats(system, rhs, x)
        return
    W = system.work
    stance_force_at(system, rhs, x)
    F, Fh = SWING.F(W), SWING.Fh(W)
    held_force(system, rhs, x, Fh)
    if DOMAINS.hold_rows(PROBLEM.domains(system.data))[int(SWING.tail(W)[5])] == 1:
        _fold(system, x, F[0] + Fh[0], F[1] + Fh[1], F[1])
    else:
        _fold(system, x, F[0], F[1], F[1])
    least = SWING.domain_force(W)[int(SWING.tail(W)[5])]
    least[1] = min(least[1], Fh[1])


@njit(cache=True, _nrt=False, inline="always")
def _start(system, rhs, y, fold):
    W = system.work
    n = SWING.n(W)
    SWING.lift(W)[0] = swing_foot(system, y[:n])[0]
    peak, speed, power, force = SWING.peak(W), SWING.speed(W), SWING.power(W), SWING.force(W)
    for i in range(peak.size):
        peak[i], speed[i], power[i] = 0.0, 0.0, 0.0
    force[0], force[1], force[2] = inf, -inf, 0.0
    least = SWING.domain_force(W)
    for d in range(least.shape[0]):
        least[d, 0], least[d, 1] = inf, inf
    SWING.lowest(W)[0] = inf
    counts = _counts(system.ints)
    counts[0], counts[1] = 0, 0
    fold(system, rhs, y)


@kernel(START_SIGNATURE, description="its start")
def swing_start(system, rhs, t, y):
    """A step's start: reset the step's statistics and counts, fold in its initial state and note
    where the swing foot lifts off."""
    _start(system, rhs, y, fold_stats)


@kernel(START_SIGNATURE, description="its start in double support")
def held_start(system, rhs, t, y):
    """``swing_start`` of a cycle with double support (its held contacts' forces folded in too)."""
    _start(system, rhs, y, fold_held_stats)


@njit(cache=True, _nrt=False)
def append_sample(system, rhs, t, x):
    """Row ``(t, x, u(x), F(x), step, stance_x, stance_y, domain)`` of the sample buffer (dropped when
    it is full)."""
    W = system.work
    counts, samples = _counts(system.ints), SWING.samples(W)
    k = counts[0]
    if k >= samples.shape[0]:
        return
    stance_force_at(system, rhs, x)
    row, u, F, tail = samples[k], SWING.u(W), SWING.F(W), SWING.tail(W)
    nx, m = x.size, u.size
    row[0] = tail[0] + t
    for j in range(nx):
        row[1 + j] = x[j]
    for j in range(m):
        row[1 + nx + j] = u[j]
    row[1 + nx + m], row[2 + nx + m] = F[0], F[1]
    row[3 + nx + m], row[4 + nx + m], row[5 + nx + m], row[6 + nx + m] = tail[1], tail[2], tail[3], tail[5]
    counts[0] = k + 1


@njit(cache=True, _nrt=False, inline="always")
def _on_step(system, rhs, t, h, coef, t_end, y_end, fold):
    W = system.work
    n = SWING.n(W)
    fold(system, rhs, y_end)
    xtmp = SWING.xtmp(W)
    poly_into(coef, (0.5 * (t + t_end) - t) / h, xtmp)
    lowest = SWING.lowest(W)
    low = min(lowest[0], swing_foot(system, xtmp[:n])[1])
    lowest[0] = min(low, swing_foot(system, y_end[:n])[1])
    dt = OPTIONS.sample_dt(PROBLEM.options(system.data))
    if dt > 0:
        counts = _counts(system.ints)
        k = counts[1]
        while k * dt < t_end:
            poly_into(coef, (k * dt - t) / h, xtmp)
            append_sample(system, rhs, k * dt, xtmp)
            k += 1
        counts[1] = k


@kernel(ON_STEP_SIGNATURE, description="its statistics")
def swing_on_step(system, rhs, t, h, coef, t_end, y_end):
    """An accepted step: fold it into the statistics (at its end and, for the swing foot, its
    midpoint) and sample it."""
    _on_step(system, rhs, t, h, coef, t_end, y_end, fold_stats)


@kernel(ON_STEP_SIGNATURE, description="its statistics in double support")
def held_on_step(system, rhs, t, h, coef, t_end, y_end):
    """``swing_on_step`` of a cycle with double support (its held contacts' forces folded in too)."""
    _on_step(system, rhs, t, h, coef, t_end, y_end, fold_held_stats)
