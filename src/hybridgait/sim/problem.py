"""A walk's problem, built once: the plant, the controller, the guard, the options and limits,
and their compiled form (the ``swing.PROBLEM`` row, the guards' directions, the kernels).

``WalkProblem`` checks that the controller's model and the plant agree, packs every row once
(``data``) and names the kernels a walk runs (``kernels``): the controller's law and
``after_impact``, the swing phase's hooks, the integration method and the walk itself. A
``walker`` is that problem as the compiled walk takes it (``walker.Walker``), with scratch of
its own. Nothing is packed or validated again on the way down.
"""

from dataclasses import dataclass, field, replace

import numpy as np
from ..terrain import Terrain
from .bdf import BDF, MAX_ORDER, integrate_bdf
from .exponential import EXPONENTIAL, JACOBIAN_STEPS, integrate_exponential
from .impacts import for_cycle
from . import domains as cycles
from .fused import fused_rhs
from .options import ActuatorLimits, Contact, SimulationOptions, limits_row
from .result import StepTable
from .runge_kutta import integrate_rk
from .swing import (GUARD_NAMES, PROBLEM, directions, held_guard, held_on_step, held_rhs, held_start, scratch,
                    swing_guard, swing_on_step, swing_rhs, swing_start)
from .system import Hooks, System
from .tableau import DOPRI5
from .walker import Walker


def integration_method(name, fast_modes):
    """``(kernel, its row)`` of the integration method ``name`` for a closed loop with
    ``fast_modes`` fast output modes (the exponential method's row holds them)."""
    if name == "exponential":
        return integrate_exponential, EXPONENTIAL.pack(modes=fast_modes, jacobian_steps=JACOBIAN_STEPS)
    return {"dopri5": (integrate_rk, DOPRI5.method()), "bdf": (integrate_bdf, BDF.pack(max_order=MAX_ORDER))}[name]


SWING_HOOKS = Hooks(swing_rhs, swing_guard, swing_on_step, swing_start)
#: a cycle with double support's: the closed loop and guards with the held foot's code
HELD_HOOKS = Hooks(held_rhs, held_guard, held_on_step, held_start)

NO_BALL = np.zeros(1)   # a walker's ball row for none


def ball_row(ball, nx):
    """A walker's row of a ``ContractionBall`` (or of none) for walkers of ``nx`` states."""
    if ball is None:
        return NO_BALL
    if ball.center.size != nx:
        raise ValueError(f"the contraction ball is about states of {ball.center.size} entries, "
                         f"the walkers have {nx}")
    return ball.row()


@dataclass(frozen=True, eq=False)
class WalkProblem:
    """Everything a walk needs but its initial state: the plant (the true robot and slope), the
    controller (with its own nominal model and outputs), where a step ends, the simulation
    options, the actuators' limits, the floor's friction, the ground (``terrain``: by default
    the plane of the plant's slope; its base plane must be the plant's) and the cycle of domains
    of a step (``domains``: by default the plant's one domain, ``domains.one_domain``). ``rows``
    and ``data`` are its compiled form, packed once."""

    plant: object
    controller: object
    guard: object
    options: SimulationOptions = field(default_factory=SimulationOptions)
    limits: ActuatorLimits = field(default_factory=ActuatorLimits)
    contact: Contact = field(default_factory=Contact)
    terrain: Terrain = None
    domains: tuple = None

    def __post_init__(self):
        if self.domains is None:
            object.__setattr__(self, "domains", cycles.one_domain(self.plant))
        if self.plant.n < 2 and any(d.holds for d in self.domains):
            raise ValueError(f"robot {self.plant.name!r} has one coordinate: no domain can hold a second contact")
        if self.terrain is None:
            object.__setattr__(self, "terrain", Terrain.plane(self.plant.slope))
        if self.terrain.slope != self.plant.slope:
            raise ValueError(f"the terrain's base plane is at {self.terrain.slope!r} rad, the plant's slope "
                             f"{self.plant.slope!r} rad: the plant walks on the terrain's plane")
        c = self.controller
        if c.nominal.n != self.plant.n or c.nominal.m != self.plant.m:
            raise ValueError(f"the controller's model has {c.nominal.n} coordinates and {c.nominal.m} inputs, "
                             f"the plant {self.plant.n} and {self.plant.m}")
        limits = limits_row(self.limits, self.contact)
        modes = self.fast_modes
        gains = {}

        def params_of(domain):
            key = tuple(sorted(domain.gains.items()))
            if key not in gains:
                gains[key] = c.with_gains(**domain.gains).params if domain.gains else c.params
            return gains[key]

        rows = dict(plant=self.plant.row, nominal=c.nominal.row, outputs=c.outputs.row, params=c.params,
                    guard=self.guard.pack(), limits=limits, options=self.options.pack(),
                    settings=self.options.settings(modes), terrain=self.terrain.row(),
                    domains=cycles.pack(self.domains, GUARD_NAMES, directions(self.guard, limits), params_of,
                                        c.outputs, self.plant, c.nominal))
        law, after_impact = c.kernels()
        integrate, method = integration_method(self.options.integration(modes)[0], modes)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "data", PROBLEM.pack(**rows))
        object.__setattr__(self, "law", law)
        object.__setattr__(self, "after_impact", after_impact)
        object.__setattr__(self, "integrate", integrate)
        object.__setattr__(self, "method", method)

    @property
    def n(self):
        return self.plant.n

    @property
    def fast_modes(self):
        """The closed loop's fast output modes (``Controller.fast_modes``), where the exponential
        method integrates them: none through a domain that holds a contact (there fewer outputs
        are controlled: the integrator would look for modes that are not there)."""
        return 0 if any(d.holds for d in self.domains) else self.controller.fast_modes

    @property
    def hooks(self):
        """The swing phase's hooks: with double support's code only for a cycle that has it;
        else with the closed loop generated for the robot's structure (``fused``)."""
        if any(d.holds for d in self.domains):
            return HELD_HOOKS
        if "_hooks" not in self.__dict__:
            self.__dict__["_hooks"] = SWING_HOOKS._replace(rhs=fused_rhs(self))
        return self.__dict__["_hooks"]

    def step_table(self, rows, first=0):
        """A ``result.StepTable`` of this problem's record rows."""
        return StepTable(rows, self.sizes, first, self.plant.slope, cycles.visits(self.domains))

    @property
    def n_states(self):
        return self.controller.n_states

    @property
    def nx(self):
        return 2 * self.n + self.n_states

    @property
    def sizes(self):
        """``(n, n_states, p, m)``: coordinates, controller states, outputs, inputs."""
        return self.n, self.n_states, self.controller.outputs.p, self.plant.m

    def replace(self, **changes):
        if "plant" in changes and "terrain" not in changes and self.terrain.is_plane:
            changes["terrain"] = None          # the plane follows the plant's slope
        if "plant" in changes and "domains" not in changes and self.domains == cycles.one_domain(self.plant):
            changes["domains"] = None
        return replace(self, **changes)

    def start(self, phase="pre-impact", domain=None, x0=None):
        """Where a walk starts (``walk.walk_core``'s ``start``): at the origin, on the ground; a
        pre-impact state's impact enters the cycle's first domain, a swing's first state starts
        in ``domain`` (a name) or the first domain that holds only the pinned contact."""
        start = self.terrain.first_stance()
        if phase == "pre-impact" and domain is None:
            return start
        names = [d.name for d in self.domains]
        if domain is None:
            k = next((k for k, d in enumerate(self.domains) if not d.holds), 0)
        elif domain in names:
            k = names.index(domain)
        else:
            raise ValueError(f"no domain {domain!r}; the cycle's domains: {', '.join(names)}")
        start[5] = k
        if self.domains[k].holds:
            foot = self.plant.contact_position(self.domains[k].holds[0], x0[:self.n])
            x = start[2] + foot[0]
            height, incline = self.terrain.heights(x, 0, start[2:4])
            start[6], start[7], start[8] = x, start[3] + foot[1], incline[0]
        return start

    def initial_state(self, q0, dq0, z0=None):
        z = self.controller.initial_states() if z0 is None else np.asarray(z0, float)
        return np.concatenate((np.asarray(q0, float), np.asarray(dq0, float), z))

    def scratch(self, sample_rows=1):
        """A walker's ``swing.SWING`` row and ``ints`` (fresh scratch: copies of a template made once)."""
        templates = self.__dict__.setdefault("_scratch", {})
        if sample_rows not in templates:
            n, nz, p, m = self.sizes
            templates[sample_rows] = scratch(n, m, p, nz, self.controller.work_size, sample_rows, len(self.domains))
        work, ints = templates[sample_rows]
        return work.copy(), ints.copy()

    def system(self, sample_rows=1, data=None):
        """The swing phase as a ``system.System`` on this problem's data (or ``data``)."""
        work, ints = self.scratch(sample_rows)
        return System(self.data if data is None else data, work, ints, self.law, self.terrain.kernel)

    def walker(self, sample_rows=1, ball=None, data=None):
        """The problem as the compiled walk takes it (``walker.Walker``)."""
        return Walker(self.system(sample_rows, data), self.hooks, self.integrate, self.method, self.after_impact,
                      for_cycle(self.domains), ball_row(ball, self.nx))

    def kernels(self):
        """The kernels a walk of this problem runs (to compile before it, or to name)."""
        from .walk import walk_kernel_of

        return [self.law, self.after_impact, self.terrain.kernel, *self.hooks, for_cycle(self.domains), self.integrate,
                walk_kernel_of(self)]
