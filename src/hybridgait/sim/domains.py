"""Domains and transitions: a step as a cycle of continuous phases, each left by a guard that is
paired with its reset and the next domain (FROST's directed graph of domains; Drake's witness
function with its reset).

A ``Domain`` is a continuous phase of the walker: the contact held on the ground (pinned: the
tree's coordinates keep it at the origin, ``model.kernels``), the controller's parameters in it
(a gain schedule: each domain may change the gains of the scenario's controller), and the
``Transition`` that leaves it: a guard (``swing.GUARD_NAMES``: ``"step_end"``, the step's guard,
or ``"phase"``, the phase ``c q`` reaching the domain's ``exit_phase`` upward), its reset
(``IMPACT``: the rigid impact of the swing contact, its impulse checked for sign and friction,
then the relabelling: the step ends there; ``CONTINUE``: no jump) and the next domain. The other
guards (a fall, a limit, the stance foot's forces, scuffing) end the walk in every domain.

A gait is a cycle of domains in order, exactly one of whose transitions is an impact, the last's:
a step visits the domains in order, each once, so a step's record holds each domain's duration
(``result.RECORD.durations``). The step's guard is on in every domain: where it fires before the
last domain (a foot that touches down early), the step ends there with the impact, and the
domains it skipped have no duration (NaN). Today's walkers are one-domain cycles (``single_support``, or a
rimless wheel's ``spoke_support``) whose walks are exactly those of before there were domains.
All domains share the closed loop's vector field but for the gains, so that a ``CONTINUE``
transition's saltation matrix is the identity where the gains agree.

``DOMAINS`` is the cycle's compiled form: per domain, the guards' directions, each guard's
reset (``ENDS_WALK``: the guard's outcome ends the walk) and next domain, the phase guard's
value and the controller's parameters.
"""

from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout

ENDS_WALK, IMPACT, CONTINUE = -1, 0, 1
RESETS = {"impact": IMPACT, "continue": CONTINUE}
EXITS = ("step_end", "phase")

DOMAINS = Layout("Domains", """
    count:int               domains in the cycle
    guards:int              guards (swing.GUARD_NAMES)
    params_size:int         the controller's parameters
    directions:count,guards each domain's guard directions (+1 up, -1 down, 0 off)
    reset:count,guards      the reset of each guard's transition: -1 none (its outcome ends the walk), 0 impact, 1 continue
    next:count,guards       the domain each guard's transition enters
    exit_phase:count        rad, the value of the phase c q that leaves each domain by its phase guard
    params:count,params_size  each domain's controller parameters
""")


@dataclass(frozen=True)
class Transition:
    name: str       # e.g. "touchdown"
    guard: str      # the guard that fires it (``EXITS``)
    reset: str      # "impact" or "continue" (``RESETS``)
    next: str       # the domain that follows


@dataclass(frozen=True)
class Domain:
    name: str                    # e.g. "single_support"
    contacts: tuple              # the contact points held on the ground
    exit: Transition             # the transition that leaves it
    exit_phase: float = 0.0      # rad, for ``exit.guard == "phase"``
    gains: dict = field(default_factory=dict)   # the controller's parameters that differ in this domain


def one_domain(robot):
    """The one-domain cycle of ``robot`` (a ``model.PlanarBiped``): its stance contact pinned,
    left by the swing contact's impact."""
    if robot.links and robot.links[0].group == "spoke":
        name, contact, strike = "spoke_support", "spoke 0", "spoke_strike"
    else:
        name, contact, strike = "single_support", "stance foot", "touchdown"
    return (Domain(name, (contact,), Transition(strike, "step_end", "impact", name)),)


def check_cycle(domains):
    """Refuse (``ValueError``) domains that are not a cycle in order whose last transition, and
    only it, is an impact back into the first."""
    if not domains:
        raise ValueError("a gait needs at least one domain")
    names = [d.name for d in domains]
    if len(set(names)) != len(names):
        raise ValueError(f"the domains' names must differ, got {names}")
    for k, d in enumerate(domains):
        last = k == len(domains) - 1
        want = domains[0].name if last else domains[k + 1].name
        if d.exit.guard not in EXITS:
            raise ValueError(f"domain {d.name!r}: its exit guard must be one of {', '.join(EXITS)}, got {d.exit.guard!r}")
        if (d.exit.guard == "step_end") != last:
            raise ValueError(f"domain {d.name!r}: " + ("the last domain ends the step: its exit is step_end" if last
                                                         else "only the last domain ends by the step's guard"))
        if d.exit.reset != ("impact" if last else "continue"):
            raise ValueError(f"domain {d.name!r}: its exit's reset must be {'impact' if last else 'continue'}")
        if d.exit.next != want:
            raise ValueError(f"domain {d.name!r}: its exit must lead to {want!r} (the cycle's order), not "
                             f"{d.exit.next!r}")


def pack(domains, guard_names, base_directions, params_of):
    """The ``DOMAINS`` row of a cycle: every domain has the walk's guards (``base_directions``,
    failures ending the walk) plus its exit; ``params_of(domain)`` its controller's parameters."""
    check_cycle(domains)
    count, G = len(domains), len(guard_names)
    directions = np.tile(np.asarray(base_directions, float), (count, 1))
    reset = np.full((count, G), float(ENDS_WALK))
    nxt = np.zeros((count, G))
    index = {d.name: k for k, d in enumerate(domains)}
    step_end, phase = guard_names.index("step_end"), guard_names.index("phase")
    for k, d in enumerate(domains):
        reset[k, step_end], nxt[k, step_end] = IMPACT, 0
        if d.exit.guard == "phase":
            directions[k, phase] = 1.0
            reset[k, phase], nxt[k, phase] = RESETS[d.exit.reset], index[d.exit.next]
        else:
            directions[k, phase] = 0.0
    params = np.array([params_of(d) for d in domains], float).reshape(count, -1)
    return DOMAINS.pack(count=count, guards=G, params_size=params.shape[1], directions=directions, reset=reset,
                        next=nxt, exit_phase=np.array([d.exit_phase for d in domains], float), params=params)


def visits(domains):
    """``(domain name, transition name)`` of each domain a step visits, in order."""
    return tuple((d.name, d.exit.name) for d in domains)
