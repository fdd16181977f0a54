"""Domains and transitions: a step as a cycle of continuous phases, each left by a guard that is
paired with its reset and the next domain (FROST's directed graph of domains; Drake's witness
function with its reset).

A ``Domain`` is a continuous phase of the walker: its contact points on the ground (by name, the
robot's ``contacts``: the pinned one first, which the tree's coordinates keep at the origin,
``model.kernels``; with ``holds = ("swing foot",)``, or any other contact of the robot, that point
held too: double support, constrained dynamics, ``swing``), the controller's parameters in it
(a gain schedule: each domain may change the gains of the scenario's controller), and the
``Transition`` that leaves it: a guard (``swing.GUARD_NAMES``), its reset and the next domain.
The exits:

* ``"step_end"``, the step's guard (the last domain's, and only its): the rigid impact of the
  swing foot, its impulse checked for sign and friction, then the relabelling (``IMPACT``); into
  a domain that holds the swing foot, the impact keeps the stance foot on the ground too and
  checks both impulses (``IMPACT_HOLD``, ``kernels.held_impact_into``): the step ends there;
  into one that holds a point of the new stance foot (its heel), the foot lands flat
  (``IMPACT_FLAT``, ``impacts``);
* ``"phase"``: the phase ``c q`` reaching the domain's ``exit_phase`` upward, no jump
  (``CONTINUE``);
* ``"touches"``, from a domain that holds the pinned contact only, into one that holds another
  contact point (not the swing foot, whose touchdown is the step's guard): that point reaching
  the ground, its rigid impact keeping the stance foot down, both impulses checked (``TOUCH``,
  the step goes on);
* in a domain that holds a contact, ``"held_lifts"``: its normal force reaching zero releases it
  (``CONTINUE``); where it holds the swing foot, ``"stance_lifts"``: the stance foot's normal
  force reaching zero releases it, the walker pivots on the held foot, whose role the
  relabelling gives it (``RELABEL``, no jump in the velocities).

**Torque curves.** In a domain that holds a contact, motors may follow a designed torque, a
Bezier curve of the domain's phase ``s`` (that of its Bezier outputs: 0 where the domain's curves
start, 1 where they end), ``u_k = sum_j a_kj C(M, j) s^j (1 - s)^(M - j)``, and the controller
solves the other motors for its controlled outputs (``control.regularization.regularize_held_into``):
on a flat foot the stance ankle's torque is the one the five other outputs do not need, and a
designed curve of it unloads the heel towards heel-off, which the least torques leave to chance
(``docs/design.md``). A curve is a feedforward of the phase; the controller's model does not
enter it.

A domain holds at most one contact besides the pinned one. The other guards (a fall, a limit,
the stance foot's forces, scuffing) end the walk in every domain.

A gait is a cycle of domains in order; a step visits them in order, each once, from the
first (entered at the impact) to the last, so a step's record holds each domain's duration
(``result.RECORD.durations``). The step's guard is on in every domain that holds no contact (in
one that does, the swing foot's touchdown and scuffing are off): where it fires before the last
domain (a foot that touches down early), the step ends there with the last domain's impact, and
the domains it skipped have no duration (NaN). Today's walkers are one-domain cycles
(``single_support``, or a rimless wheel's ``spoke_support``) whose walks are exactly those of
before there were domains.

``DOMAINS`` is the cycle's compiled form: per domain, the guards' directions, each guard's reset
(``ENDS_WALK``: the guard's outcome ends the walk) and next domain, the phase guard's value,
the held contact's rows (on the plant and on the controller's model), the outputs each domain
controls and the controller's parameters.
"""

from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout

ENDS_WALK, IMPACT, CONTINUE, IMPACT_HOLD, RELABEL, TOUCH, IMPACT_FLAT = -1, 0, 1, 2, 3, 4, 5
RESETS = {"impact": IMPACT, "continue": CONTINUE, "impact_hold": IMPACT_HOLD, "relabel": RELABEL, "touch": TOUCH,
          "impact_flat": IMPACT_FLAT}
EXITS = ("step_end", "phase", "touches", "stance_lifts", "held_lifts")

DOMAINS = Layout("Domains", """
    count:int               domains in the cycle
    guards:int              guards (swing.GUARD_NAMES)
    params_size:int         the controller's parameters
    outputs_size:int        the virtual constraints (control.outputs.OUTPUTS)
    n:int                   the robot's coordinates
    p:int                   the controller's outputs
    m:int                   the motors
    tc:int                  the coefficients of a torque curve (Bezier control points; 1 where no domain has one)
    mtc:int                 m tc
    directions:count,guards each domain's guard directions (+1 up, -1 down, 0 off)
    reset:count,guards      each guard's reset: -1 none (its outcome ends the walk), or IMPACT ... RELABEL
    next:count,guards       the domain each guard's transition enters
    exit_phase:count        rad, the value of the phase c q that leaves each domain by its phase guard
    holds:count             1: the domain holds a contact besides the pinned one (double support)
    held:count,n            m, that contact's row a (model.kernels.point_position; 0: none)
    held_b:count,n          m, its row b
    hold_rows:count         the constraints of holding it: 2, or 1 for a point of the pinned link (its height)
    nominal_held:count,n    m, that contact's row a on the controller's model
    nominal_held_b:count,n  m, its row b there
    controlled:count,p      1: the output is controlled in the domain (at most the held chain's degrees of freedom)
    free:count,m            1: the motor's torque is solved for; 0: it follows its torque curve (torque_curves)
    torque_curves:count,mtc N m, each motor's curve in the domain's phase (motor k's points at k tc), where it has one
    params:count,params_size  each domain's controller parameters
    outputs:count,outputs_size  each domain's virtual constraints
""")


@dataclass(frozen=True)
class Transition:
    name: str       # e.g. "touchdown"
    guard: str      # the guard that fires it (``EXITS``)
    reset: str      # ``RESETS``
    next: str       # the domain that follows


@dataclass(frozen=True)
class Domain:
    name: str                    # e.g. "single_support"
    contacts: tuple              # the contact points on the ground: the pinned one first
    exit: Transition             # the transition that leaves it
    exit_phase: float = 0.0      # rad, for ``exit.guard == "phase"``
    gains: dict = field(default_factory=dict)   # the controller's parameters that differ in this domain
    outputs: object = None       # its virtual constraints (``control.VirtualConstraints``); None: the controller's
    controlled: tuple = None     # in a domain that holds a contact, the outputs (rows) it controls; None: all
    torque_curves: tuple = ()    # there, ``(motor, control points N m)``: motors on a Bezier curve of its phase

    @property
    def holds(self):
        """The contacts held besides the pinned one."""
        return self.contacts[1:]


def one_domain(robot):
    """The one-domain cycle of ``robot`` (a ``model.PlanarBiped``): its pinned contact, left by
    the swing contact's impact."""
    wheel = robot.links and robot.links[0].group == "spoke"
    name, strike = ("spoke_support", "spoke_strike") if wheel else ("single_support", "touchdown")
    return (Domain(name, (robot.pinned_contact,), Transition(strike, "step_end", "impact", name)),)


def reset_of(exit, holds, next_holds):
    """The reset of an exit from a domain holding ``holds`` into one holding ``next_holds``: the
    step's impact into a domain that holds a point of the new stance foot (``"stance ..."``, its
    heel) lands that foot flat (``"impact_flat"``)."""
    if exit == "step_end":
        if next_holds and next_holds[0].startswith("stance "):
            return "impact_flat"
        return "impact_hold" if next_holds else "impact"
    return {"stance_lifts": "relabel", "touches": "touch"}.get(exit, "continue")


def check_cycle(domains, contacts):
    """Refuse (``ValueError``) domains that are not a cycle in order whose last exit, and only it,
    is the step's guard, each exit allowed where it is and its reset the one it implies.
    ``contacts``: the robot's contact names, the pinned one and the swing foot first."""
    if not domains:
        raise ValueError("a gait needs at least one domain")
    names = [d.name for d in domains]
    if len(set(names)) != len(names):
        raise ValueError(f"the domains' names must differ, got {names}")
    for k, d in enumerate(domains):
        last = k == len(domains) - 1
        following = domains[0] if last else domains[k + 1]
        _check_contacts(d, contacts)
        if d.exit.guard not in EXITS:
            raise ValueError(f"domain {d.name!r}: its exit must be one of {', '.join(EXITS)}, got {d.exit.guard!r}")
        if (d.exit.guard == "step_end") != last:
            raise ValueError(f"domain {d.name!r}: " + ("the last domain ends the step: its exit is step_end" if last
                                                         else "only the last domain ends by the step's guard"))
        swing = contacts[1]
        if d.exit.guard in ("stance_lifts", "held_lifts") and not d.holds:
            raise ValueError(f"domain {d.name!r}: {d.exit.guard} releases a contact of a domain that holds two")
        if d.exit.guard == "stance_lifts" and d.holds != (swing,):
            raise ValueError(f"domain {d.name!r}: stance_lifts pivots on the {swing}, which it must hold")
        if d.exit.guard == "step_end" and d.holds:
            raise ValueError(f"domain {d.name!r}: a domain that holds a contact cannot end by the {swing}'s touchdown")
        if (d.exit.guard == "step_end" and following.holds and following.holds != (swing,)
                and not following.holds[0].startswith("stance ")):
            raise ValueError(f"domain {d.name!r}: the step's impact holds the {swing} or a point of the new stance "
                             f"foot, but {following.name!r} holds {following.holds[0]!r}")
        if d.exit.guard == "touches" and (d.holds or not following.holds or following.holds == (swing,)):
            raise ValueError(f"domain {d.name!r}: touches leads from a domain that holds no contact into one that "
                             f"holds another than the {swing} (whose touchdown is step_end)")
        released = d.exit.guard in ("stance_lifts", "held_lifts")
        if released and following.holds:
            raise ValueError(f"domain {d.name!r}: after {d.exit.guard} one contact is on the ground, but "
                             f"{following.name!r} holds two")
        if d.exit.guard == "phase" and tuple(following.holds) != tuple(d.holds):
            raise ValueError(f"domain {d.name!r}: a phase exit keeps the contacts; {following.name!r} holds others")
        want = reset_of(d.exit.guard, d.holds, following.holds)
        if d.exit.reset != want:
            raise ValueError(f"domain {d.name!r}: its exit's reset must be {want}, not {d.exit.reset}")
        if d.exit.next != following.name:
            raise ValueError(f"domain {d.name!r}: its exit must lead to {following.name!r} (the cycle's order), not "
                             f"{d.exit.next!r}")


def _check_contacts(domain, contacts):
    if domain.contacts[0] != contacts[0]:
        raise ValueError(f"domain {domain.name!r}: its first contact must be the pinned {contacts[0]!r}")
    unknown = [c for c in domain.holds if c not in contacts[1:]]
    if unknown:
        raise ValueError(f"domain {domain.name!r}: no contact {unknown[0]!r} to hold; the robot's: "
                         f"{', '.join(contacts[1:])}")
    if len(domain.holds) > 1:
        raise ValueError(f"domain {domain.name!r}: it holds {len(domain.holds)} contacts; a domain holds at most one "
                         "besides the pinned one")


def controlled_rows(domain, p, robot):
    """The outputs (rows, from 0) that ``domain`` controls, of ``p`` outputs of ``robot`` (a
    ``model.PlanarBiped``): all where it holds no contact; where it holds one, ``domain.controlled``
    (by default all), at most the held chain's degrees of freedom (``n`` less the hold's
    constraints, ``PlanarBiped.hold_rows``). ``ValueError`` otherwise."""
    if domain.controlled is None:
        rows = tuple(range(p))
    elif not domain.holds:
        raise ValueError(f"domain {domain.name!r}: only a domain that holds a contact controls some of its outputs "
                         "(controlled)")
    elif p == 0:
        raise ValueError(f"domain {domain.name!r}: its controller has no outputs to control (controlled)")
    else:
        rows = tuple(domain.controlled)
        bad = [r for r in rows if not (isinstance(r, (int, np.integer)) and 0 <= r < p)]
        if bad or len(set(rows)) != len(rows):
            raise ValueError(f"domain {domain.name!r}: controlled names outputs by their row, 0 to {p - 1}, each "
                             f"once; got {list(rows)}")
    if domain.holds:
        n = robot.n
        free = n - robot.hold_rows(domain.holds[0])
        if len(rows) > free:
            dof = f"{free} degree{'' if free == 1 else 's'} of freedom"
            raise ValueError(f"domain {domain.name!r}: holding {domain.holds[0]!r}, {n} coordinates have {dof}, so "
                             f"its controller zeroes at most {free} of its {p} outputs; name them with controlled "
                             "(rows from 0)")
    motors = robot.m - len(domain.torque_curves)
    if len(rows) > motors:
        raise ValueError(f"domain {domain.name!r}: {len(domain.torque_curves)} of its {robot.m} motors follow torque "
                         f"curves, so the others zero at most {motors} outputs, not {len(rows)} (controlled)")
    return rows


def check_torque_curves(domain, m, outputs):
    """Refuse (``ValueError``) ``domain``'s torque curves unless it holds a contact, each names a
    motor (from 0, below ``m``) once, all have the same number of control points, and the
    domain's outputs (``control.VirtualConstraints``) are Bezier curves (whose phase they share)."""
    curves = domain.torque_curves
    if not curves:
        return
    where = f"domain {domain.name!r}: torque_curves"
    if not domain.holds:
        raise ValueError(f"{where}: only a domain that holds a contact has motors that follow torque curves (in "
                         "one that holds none every motor is needed for the outputs)")
    motors = [k for k, _ in curves]
    if any(not (isinstance(k, (int, np.integer)) and 0 <= k < m) for k in motors) or len(set(motors)) != len(motors):
        raise ValueError(f"{where}: each names a motor (from 0 to {m - 1}) once; got {motors}")
    if len({len(a) for _, a in curves}) != 1 or not len(curves[0][1]):
        raise ValueError(f"{where}: every curve has the same number of control points, at least one")
    if outputs.kind != "bezier":
        raise ValueError(f"{where}: a curve runs in the phase of Bezier outputs; these are {outputs.kind}")


def pack(domains, guard_names, base_directions, params_of, outputs, robot, nominal):
    """The ``DOMAINS`` row of a cycle: every domain has the walk's guards (``base_directions``,
    failures ending the walk) plus its exit; ``params_of(domain)`` its controller's parameters;
    ``outputs`` (``control.VirtualConstraints``) the controller's, of every domain that has none
    of its own; ``robot`` (a ``model.PlanarBiped``) the contacts' rows, ``nominal`` the
    controller's model's."""
    check_cycle(domains, tuple(robot.contacts))
    count, G = len(domains), len(guard_names)
    directions = np.tile(np.asarray(base_directions, float), (count, 1))
    reset = np.full((count, G), float(ENDS_WALK))
    nxt = np.zeros((count, G))
    index = {d.name: k for k, d in enumerate(domains)}
    g = {name: guard_names.index(name)
         for name in EXITS + ("held_slips", "scuffs")}
    last = domains[-1]
    for k, d in enumerate(domains):
        if d.holds:                     # a contact held: no touchdown, no scuffing
            directions[k, g["step_end"]] = directions[k, g["scuffs"]] = 0.0
        else:                           # an early touchdown ends the step with the last domain's impact
            directions[k, g["held_slips"]] = 0.0
            reset[k, g["step_end"]], nxt[k, g["step_end"]] = RESETS[last.exit.reset], 0
        exit = g[d.exit.guard]
        if d.exit.guard != "step_end":  # (the step's guard keeps its own direction)
            directions[k, exit] = 1.0 if d.exit.guard == "phase" else -1.0
        reset[k, exit], nxt[k, exit] = RESETS[d.exit.reset], index[d.exit.next]
    params = np.array([params_of(d) for d in domains], float).reshape(count, -1)
    rows = [outputs.row if d.outputs is None else d.outputs.row for d in domains]
    if any(r.size != outputs.row.size for r in rows):
        raise ValueError("a domain's outputs must be of the kind and sizes of the controller's")
    held, nominal_held = np.zeros((2, count, robot.n)), np.zeros((2, count, robot.n))
    controlled, hold_rows = np.zeros((count, outputs.p)), np.full(count, 2.0)
    m = robot.m
    tc = max([len(a) for d in domains for _, a in d.torque_curves], default=1)
    free, curves = np.ones((count, m)), np.zeros((count, m, tc))
    for k, d in enumerate(domains):
        check_torque_curves(d, m, outputs if d.outputs is None else d.outputs)
        for motor, a in d.torque_curves:
            if len(a) != tc:
                raise ValueError("the domains' torque curves must have the same number of control points")
            free[k, motor], curves[k, motor] = 0.0, a
        if d.holds:
            held[:, k], hold_rows[k] = robot.contact(d.holds[0]), robot.hold_rows(d.holds[0])
            if hold_rows[k] == 1:       # a point of the pinned link takes no tangential force
                directions[k, g["held_slips"]] = 0.0
            elif k == 0 and last.exit.reset == "impact_flat":
                raise ValueError(f"domain {d.name!r}: the step's impact lands the foot flat only on a point of its "
                                 f"link (a heel); {d.holds[0]!r} is on another")
        if outputs.p:                   # (a passive walker has no outputs and needs no model of its contacts)
            controlled[k, list(controlled_rows(d, outputs.p, robot))] = 1.0
            if d.holds:
                nominal_held[:, k] = nominal.contact(d.holds[0])
    return DOMAINS.pack(count=count, guards=G, params_size=params.shape[1], outputs_size=outputs.row.size, n=robot.n,
                        p=outputs.p, m=m, tc=tc, mtc=m * tc, free=free, torque_curves=curves.reshape(count, -1),
                        directions=directions, reset=reset, next=nxt,
                        exit_phase=np.array([d.exit_phase for d in domains], float),
                        holds=np.array([1.0 if d.holds else 0.0 for d in domains]), held=held[0], held_b=held[1],
                        hold_rows=hold_rows,
                        nominal_held=nominal_held[0], nominal_held_b=nominal_held[1], controlled=controlled,
                        params=params, outputs=np.array(rows, float))


def visits(domains):
    """``(domain name, transition name)`` of each domain a step visits, in order."""
    return tuple((d.name, d.exit.name) for d in domains)


def output_errors(trajectory, outputs, controlled=None):
    """Each sample's outputs ``y`` (``sim.result.Trajectory``), in the virtual constraints of the
    domain it is in: ``outputs``, one ``control.VirtualConstraints`` per domain of the cycle;
    ``controlled``, each domain's controlled outputs (``Domain.controlled``; None: all), the others
    NaN there (no law holds them)."""
    y = outputs[0].along(trajectory.q, trajectory.dq)[0]
    for k, o in enumerate(outputs[1:], 1):
        inside = trajectory.domain == k
        if inside.any():
            y[inside] = o.along(trajectory.q[inside], trajectory.dq[inside])[0]
    for k, rows in enumerate(controlled or ()):
        if rows is not None:
            loose = np.setdiff1d(np.arange(y.shape[1]), rows)
            y[np.ix_(trajectory.domain == k, loose)] = np.nan
    return y
