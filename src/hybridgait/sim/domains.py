"""Domains and transitions: a step as a cycle of continuous phases, each left by a guard that is
paired with its reset and the next domain (FROST's directed graph of domains; Drake's witness
function with its reset).

A ``Domain`` is a continuous phase of the walker: its contacts on the ground (the stance contact
pinned: the tree's coordinates keep it at the origin, ``model.kernels``; with ``holds = ("swing
foot",)`` the swing foot held too: double support, constrained dynamics, ``swing``), the
controller's parameters in it (a gain schedule: each domain may change the gains of the
scenario's controller), and the ``Transition`` that leaves it: a guard (``swing.GUARD_NAMES``),
its reset and the next domain. The exits:

* ``"step_end"``, the step's guard (the last domain's, and only its): the rigid impact of the
  swing foot, its impulse checked for sign and friction, then the relabelling (``IMPACT``); into
  a domain that holds the swing foot, the impact keeps the stance foot on the ground too and
  checks both impulses (``IMPACT_HOLD``, ``kernels.held_impact_into``): the step ends there;
* ``"phase"``: the phase ``c q`` reaching the domain's ``exit_phase`` upward, no jump
  (``CONTINUE``);
* in a domain that holds the swing foot, ``"stance_lifts"``: the stance foot's normal force
  reaching zero releases it, the walker pivots on the held foot, whose role the relabelling gives
  it (``RELABEL``, no jump in the velocities); ``"held_lifts"``: the held foot's normal force
  reaching zero releases it (``CONTINUE``).

The other guards (a fall, a limit, the stance foot's forces, scuffing) end the walk in every
domain. A gait is a cycle of domains in order; a step visits them in order, each once, from the
first (entered at the impact) to the last, so a step's record holds each domain's duration
(``result.RECORD.durations``). The step's guard is on in every domain that does not hold the
swing foot: where it fires before the last domain (a foot that touches down early), the step
ends there with the last domain's impact, and the domains it skipped have no duration (NaN).
Today's walkers are one-domain cycles (``single_support``, or a rimless wheel's
``spoke_support``) whose walks are exactly those of before there were domains.

``DOMAINS`` is the cycle's compiled form: per domain, the guards' directions, each guard's reset
(``ENDS_WALK``: the guard's outcome ends the walk) and next domain, the phase guard's value,
whether it holds the swing foot and the controller's parameters.
"""

from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout

ENDS_WALK, IMPACT, CONTINUE, IMPACT_HOLD, RELABEL = -1, 0, 1, 2, 3
RESETS = {"impact": IMPACT, "continue": CONTINUE, "impact_hold": IMPACT_HOLD, "relabel": RELABEL}
EXITS = ("step_end", "phase", "stance_lifts", "held_lifts")
#: the contacts a domain may hold besides the pinned stance contact
HOLDABLE = ("swing foot",)

DOMAINS = Layout("Domains", """
    count:int               domains in the cycle
    guards:int              guards (swing.GUARD_NAMES)
    params_size:int         the controller's parameters
    directions:count,guards each domain's guard directions (+1 up, -1 down, 0 off)
    reset:count,guards      each guard's reset: -1 none (its outcome ends the walk), or IMPACT ... RELABEL
    next:count,guards       the domain each guard's transition enters
    exit_phase:count        rad, the value of the phase c q that leaves each domain by its phase guard
    holds:count             1: the domain holds the swing foot on the ground (double support)
    params:count,params_size  each domain's controller parameters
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

    @property
    def holds(self):
        """The contacts held besides the pinned one."""
        return self.contacts[1:]


def one_domain(robot):
    """The one-domain cycle of ``robot`` (a ``model.PlanarBiped``): its stance contact pinned,
    left by the swing contact's impact."""
    if robot.links and robot.links[0].group == "spoke":
        name, contact, strike = "spoke_support", "spoke 0", "spoke_strike"
    else:
        name, contact, strike = "single_support", "stance foot", "touchdown"
    return (Domain(name, (contact,), Transition(strike, "step_end", "impact", name)),)


def reset_of(exit, holds, next_holds):
    """The reset of an exit from a domain holding ``holds`` into one holding ``next_holds``."""
    if exit == "step_end":
        return "impact_hold" if next_holds else "impact"
    if exit == "stance_lifts":
        return "relabel"
    return "continue"


def check_cycle(domains):
    """Refuse (``ValueError``) domains that are not a cycle in order whose last exit, and only it,
    is the step's guard, each exit allowed where it is and its reset the one it implies."""
    if not domains:
        raise ValueError("a gait needs at least one domain")
    names = [d.name for d in domains]
    if len(set(names)) != len(names):
        raise ValueError(f"the domains' names must differ, got {names}")
    for k, d in enumerate(domains):
        last = k == len(domains) - 1
        following = domains[0] if last else domains[k + 1]
        unknown = [c for c in d.holds if c not in HOLDABLE]
        if unknown:
            raise ValueError(f"domain {d.name!r}: it can hold only {', '.join(HOLDABLE)} besides its stance contact, "
                             f"not {unknown[0]!r}")
        if d.exit.guard not in EXITS:
            raise ValueError(f"domain {d.name!r}: its exit must be one of {', '.join(EXITS)}, got {d.exit.guard!r}")
        if (d.exit.guard == "step_end") != last:
            raise ValueError(f"domain {d.name!r}: " + ("the last domain ends the step: its exit is step_end" if last
                                                         else "only the last domain ends by the step's guard"))
        if d.exit.guard in ("stance_lifts", "held_lifts") and not d.holds:
            raise ValueError(f"domain {d.name!r}: {d.exit.guard} releases a foot of a domain that holds two")
        if d.exit.guard == "step_end" and d.holds:
            raise ValueError(f"domain {d.name!r}: a domain that holds the swing foot cannot end by its touchdown")
        released = d.exit.guard in ("stance_lifts", "held_lifts")
        if released and following.holds:
            raise ValueError(f"domain {d.name!r}: after {d.exit.guard} one foot is on the ground, but "
                             f"{following.name!r} holds two")
        if not released and d.exit.guard == "phase" and tuple(following.holds) != tuple(d.holds):
            raise ValueError(f"domain {d.name!r}: a phase exit keeps the contacts; {following.name!r} holds others")
        want = reset_of(d.exit.guard, d.holds, following.holds)
        if d.exit.reset != want:
            raise ValueError(f"domain {d.name!r}: its exit's reset must be {want}, not {d.exit.reset}")
        if d.exit.next != following.name:
            raise ValueError(f"domain {d.name!r}: its exit must lead to {following.name!r} (the cycle's order), not "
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
    g = {name: guard_names.index(name)
         for name in ("step_end", "phase", "stance_lifts", "held_lifts", "held_slips", "scuffs")}
    last = domains[-1]
    for k, d in enumerate(domains):
        if d.holds:                     # the swing foot is on the ground: no touchdown, no scuffing
            directions[k, g["step_end"]] = directions[k, g["scuffs"]] = 0.0
        else:                           # an early touchdown ends the step with the last domain's impact
            directions[k, g["held_slips"]] = 0.0
            reset[k, g["step_end"]], nxt[k, g["step_end"]] = RESETS[last.exit.reset], 0
        exit = g[d.exit.guard]
        if d.exit.guard != "step_end":  # (the step's guard keeps its own direction)
            directions[k, exit] = 1.0 if d.exit.guard == "phase" else -1.0
        reset[k, exit], nxt[k, exit] = RESETS[d.exit.reset], index[d.exit.next]
    params = np.array([params_of(d) for d in domains], float).reshape(count, -1)
    return DOMAINS.pack(count=count, guards=G, params_size=params.shape[1], directions=directions, reset=reset,
                        next=nxt, exit_phase=np.array([d.exit_phase for d in domains], float),
                        holds=np.array([1.0 if d.holds else 0.0 for d in domains]), params=params)


def visits(domains):
    """``(domain name, transition name)`` of each domain a step visits, in order."""
    return tuple((d.name, d.exit.name) for d in domains)
