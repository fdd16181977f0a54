"""How a walk is simulated and where it stops: tolerances, the step's end, the actuators'
limits and the contact with the floor. Every default lives here (the scenario files take
theirs from these classes)."""

import math
from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout
from ..model.impact import ImpactChecks
from .integrator import SETTINGS

METHODS = ("auto", "dopri5", "bdf", "exponential")
#: ``method = "auto"``: at ``rtol >= AUTO_BDF_RTOL``, BDF (or, for a closed loop with fast output modes, the
#: exponential method) with ``rtol`` and ``atol`` times ``BDF_TIGHTENING``
AUTO_BDF_RTOL, BDF_TIGHTENING = 1e-6, 0.01
H_MIN = 1e-12            # s, the smallest step before "step_size_underflow"
MIN_SAMPLE_DT = 1e-4     # s, the finest sampling of a trajectory (bounds its memory)
MAX_STEPS = 1_000_000    # steps of one walk (its records take about 2 kB a step)
MAX_STEP_TIME = 3600.0   # s, the longest a swing phase may be allowed to last (bounds its sample buffer)
MAX_SAMPLES = 5_000_000  # samples a trajectory may need at most (steps x samples_per_step; about 130 B each)
MIN_STEP = 0.05          # m, how far ahead of the stance foot a touchdown ends a step (guard "foot")
SCUFFING = ("ignore", "fail")

OPTIONS = Layout("Options", """
    max_step_time              s, a swing phase with no impact by then ends the walk (no_impact)
    fall_hip_height            m, the hip height below which the walker fell
    sample_dt                  s, the sampled trajectory's interval (0: none)
    check_normal_impulse:int   1: an impact's normal impulse must be positive
    check_stance_foot_lifts:int  1: the old stance foot must leave the ground at an impact
""")


@dataclass(frozen=True)
class SimulationOptions:
    rtol: float = 1e-9
    atol: float = 1e-10
    event_tol: float = 1e-12          # s, impact time accuracy on the dense output
    max_step_time: float = 5.0        # s, no impact by then: outcome "no_impact"
    fall_hip_height: float = 0.5      # m, hip height (along the surface normal) below which the walker fell
    sample_dt: float | None = None    # s, sampled trajectory (None: none recorded)
    max_rk_steps: int = 50_000        # integrator steps per swing phase before "step_limit_exceeded"
    method: str = "auto"              # "auto" (``integration``), "dopri5" (explicit), "bdf" (implicit), "exponential"
    impact_checks: ImpactChecks = field(default_factory=ImpactChecks)

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if self.sample_dt is not None and not self.sample_dt >= MIN_SAMPLE_DT:
            raise ValueError(f"sample_dt must be at least {MIN_SAMPLE_DT:g} s, got {self.sample_dt!r}")
        if not 0 < self.max_step_time <= MAX_STEP_TIME:
            raise ValueError(f"max_step_time must lie in (0, {MAX_STEP_TIME:g}] s, got {self.max_step_time!r}")

    def integration(self, fast_modes=0):
        """``(method, rtol, atol)`` as the integrator runs them for a closed loop with
        ``fast_modes`` fast output modes (``Controller.fast_modes``). ``"auto"`` chooses, for a
        walk accurate to about ``rtol``, the method measured faster at matched accuracy on the
        Fig. 4 walk (``benchmarks/README.md``): from ``rtol = 1e-6`` up, at tolerances 100 times
        tighter, the exponential method (``sim.exponential``) where the loop has fast modes (its
        30-step walk's error is about 20 times its ``rtol``), else BDF (its interpolant locates the
        impacts less accurately than its steps are: its walk's error is 16 to 70 times its
        ``rtol``); tighter, Dopri5 at ``rtol`` (it is the method of every published number, at the
        default ``rtol = 1e-9``)."""
        if self.method != "auto":
            return self.method, self.rtol, self.atol
        if self.rtol >= AUTO_BDF_RTOL and fast_modes:
            return "exponential", self.rtol * BDF_TIGHTENING, self.atol * BDF_TIGHTENING
        if self.rtol >= AUTO_BDF_RTOL:
            return "bdf", self.rtol * BDF_TIGHTENING, self.atol * BDF_TIGHTENING
        return "dopri5", self.rtol, self.atol

    @property
    def samples_per_step(self):
        """Rows of the per-swing sample buffer (0 when nothing is sampled)."""
        return 0 if not self.sample_dt else int(math.floor(self.max_step_time / self.sample_dt)) + 3

    def pack(self):
        """The ``OPTIONS`` row."""
        normal, lifts = self.impact_checks.flags()
        return OPTIONS.pack(max_step_time=self.max_step_time, fall_hip_height=self.fall_hip_height,
                            sample_dt=self.sample_dt or 0.0, check_normal_impulse=normal, check_stance_foot_lifts=lifts)

    def settings(self, fast_modes=0):
        """The integrator's ``integrator.SETTINGS`` row (the tolerances of ``integration``)."""
        _, rtol, atol = self.integration(fast_modes)
        return SETTINGS.pack(rtol=rtol, atol=atol, event_tol=self.event_tol, h_min=H_MIN, max_steps=self.max_rk_steps)


#: the actuators' limits and the floor, one row per walker (``limits_row``)
LIMITS = Layout("Limits", """
    torque_limit   N m, |u_i| at most (inf: none)
    saturate:int   1: torques are clipped at the limit; 0: reaching it ends the walk
    speed_limit    rad/s, |(B^T q')_i| at most (inf: none)
    friction       Coulomb's mu of the floor (NaN: a floor that holds any force)
    scuff:int      1: the swing foot below -clearance ends the walk (swing_foot_scuffs)
    clearance      m, how far the swing foot may go into the floor
""")
#: where a step ends (``StepGuard``)
SWITCH, FOOT_CONTACT = 0, 1
GUARD = Layout("Guard", """
    kind:int   SWITCH (the phase c q reaching value) or FOOT_CONTACT (the swing foot touching down)
    n:int      coordinates
    c:n        the phase of a switching guard
    value      rad, the switching value
    min_step   m, how far ahead of the stance foot a touchdown ends a step (and scuffing's window)
""")


@dataclass(frozen=True)
class ActuatorLimits:
    """``torque_limit`` (N m, None for none) clips every torque when ``saturate``; otherwise a
    walk whose torque exceeds it ends with ``torque_limit_exceeded``. ``speed_limit`` (rad/s,
    None for none) bounds every actuated joint's rate ``|B^T q'|``: a walk that exceeds it
    ends with ``speed_limit_exceeded`` (a motor cannot run faster than its top speed; nothing
    saturates a speed)."""

    torque_limit: float | None = None
    saturate: bool = True
    speed_limit: float | None = None


@dataclass(frozen=True)
class Contact:
    """The floor. ``friction`` (Coulomb's ``mu``, None for a floor that holds any force): the
    stance foot's force must stay inside the cone ``|F_t| <= mu F_n`` with ``F_n > 0`` during
    every swing (else ``stance_foot_slips``, ``stance_foot_lifts``) and so must the impact's
    impulse (else ``foot_slips``). ``scuffing``: ``"ignore"`` (the paper's Assumption 1) or
    ``"fail"``: a walk ends with ``swing_foot_scuffs`` where the swing foot goes below
    ``-clearance`` (m) more than the guard's ``min_step`` past where it lifted off and less
    than ``min_step`` ahead of the stance foot: away from the step's start and its touchdown.
    ``friction = inf``: the foot never slips, but the floor still cannot pull it."""

    friction: float | None = None
    scuffing: str = "ignore"
    clearance: float = 0.0

    def __post_init__(self):
        if self.scuffing not in SCUFFING:
            raise ValueError(f"scuffing must be one of {', '.join(SCUFFING)}, got {self.scuffing!r}")


def limits_row(limits, contact):
    """The ``LIMITS`` row of the actuators' limits and the floor."""
    def inf_if_none(v):
        return math.inf if v is None else float(v)

    return LIMITS.pack(torque_limit=inf_if_none(limits.torque_limit), saturate=int(limits.saturate),
                       speed_limit=inf_if_none(limits.speed_limit),
                       friction=math.nan if contact.friction is None else float(contact.friction),
                       scuff=int(contact.scuffing == "fail"), clearance=float(contact.clearance))


@dataclass(frozen=True, eq=False)
class StepGuard:
    """Where a step ends (``swing.GUARD``): ``switch``, the phase ``c q`` reaching ``value``
    upward (the paper's ``q1 = q1_ref``), or ``foot``, the swing foot reaching the surface
    moving down at least ``min_step`` (m) ahead of the stance foot. For either, ``min_step``
    also bounds the region where scuffing is checked (``Contact``)."""

    kind: str
    phase: np.ndarray = None
    value: float = 0.0
    min_step: float = 0.0

    @classmethod
    def switch(cls, value, phase, min_step=MIN_STEP):
        return cls("switch", np.asarray(phase, float), float(value), float(min_step))

    @classmethod
    def foot_contact(cls, min_step, n, phase=None):
        """The foot's touchdown; ``phase`` (default ``q1``) is the gait's phase, for domains that
        end at a phase value (``domains``)."""
        return cls("foot", np.eye(n)[0] if phase is None else np.asarray(phase, float), 0.0, float(min_step))

    def pack(self):
        """The ``GUARD`` row."""
        return GUARD.pack(kind=SWITCH if self.kind == "switch" else FOOT_CONTACT, c=self.phase, value=self.value,
                          min_step=self.min_step)

    def value_at(self, robot, q):
        """The guard function at ``q`` (zero on the switching surface)."""
        if self.kind == "switch":
            return float(self.phase @ q) - self.value
        x, y = robot.swing_foot_position(q)
        return max(y, self.min_step - x)

    def gradient(self, robot, q):
        """``d(guard)/dq`` at a point of the surface (the foot's height where it touches down)."""
        if self.kind == "switch":
            return self.phase.copy()
        return -robot.swing_foot * np.sin(q) - robot.swing_foot_across * np.cos(q)
