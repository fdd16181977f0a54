"""How a walk is simulated and where it stops: tolerances, limits, the step's end, the
actuators. Every default lives here (the scenario files take theirs from these classes)."""

import math
from dataclasses import dataclass, field

import numpy as np

from ..layout import Layout
from ..model.impact import ImpactChecks

METHODS = ("dopri5", "bdf")
H_MIN = 1e-12            # s, the smallest step before "step_size_underflow"
MIN_SAMPLE_DT = 1e-4     # s, the finest sampling of a trajectory (bounds its memory)

OPTIONS = Layout("Options", "rtol atol event_tol max_step_time fall_hip_height sample_dt h_min max_steps:int "
                            "check_normal_impulse friction check_stance_foot_lifts")


@dataclass(frozen=True)
class SimulationOptions:
    rtol: float = 1e-9
    atol: float = 1e-10
    event_tol: float = 1e-12          # s, impact time accuracy on the dense output
    max_step_time: float = 5.0        # s, no impact by then: outcome "no_impact"
    fall_hip_height: float = 0.5      # m, hip height (along the surface normal) below which the walker fell
    sample_dt: float | None = None    # s, sampled trajectory (None: none recorded)
    max_rk_steps: int = 50_000        # integrator steps per swing phase before "step_limit_exceeded"
    method: str = "dopri5"            # "dopri5" (explicit, the default) or "bdf" (variable-order implicit)
    impact_checks: ImpactChecks = field(default_factory=ImpactChecks)

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if self.sample_dt is not None and not self.sample_dt >= MIN_SAMPLE_DT:
            raise ValueError(f"sample_dt must be at least {MIN_SAMPLE_DT:g} s, got {self.sample_dt!r}")

    @property
    def samples_per_step(self):
        """Rows of the per-swing sample buffer (0 when nothing is sampled)."""
        return 0 if not self.sample_dt else int(math.floor(self.max_step_time / self.sample_dt)) + 3

    def pack(self):
        normal, friction, lifts = self.impact_checks.flags()
        return OPTIONS.pack(rtol=self.rtol, atol=self.atol, event_tol=self.event_tol, max_step_time=self.max_step_time,
                            fall_hip_height=self.fall_hip_height, sample_dt=self.sample_dt or 0.0, h_min=H_MIN,
                            max_steps=self.max_rk_steps, check_normal_impulse=normal, friction=friction, check_stance_foot_lifts=lifts)


LIMITS = Layout("Limits", "torque_limit saturate:int")


@dataclass(frozen=True)
class ActuatorLimits:
    """``torque_limit`` (N m, None for none) clips every torque when ``saturate``; otherwise a
    walk whose torque exceeds it ends with ``torque_limit_exceeded``."""

    torque_limit: float | None = None
    saturate: bool = True

    def pack(self):
        return LIMITS.pack(torque_limit=math.inf if self.torque_limit is None else float(self.torque_limit),
                           saturate=int(self.saturate))

    @property
    def guards_torque(self):
        return self.torque_limit is not None and not self.saturate


@dataclass(frozen=True, eq=False)
class StepGuard:
    """Where a step ends (``swing.GUARD``): ``switch``, the phase ``c q`` reaching ``value``
    upward (the paper's ``q1 = q1_ref``), or ``foot``, the swing foot reaching the surface
    moving down at least ``min_step`` (m) ahead of the stance foot."""

    kind: str
    phase: np.ndarray = None
    value: float = 0.0
    min_step: float = 0.0

    @classmethod
    def switch(cls, value, phase):
        return cls("switch", np.asarray(phase, float), float(value))

    @classmethod
    def foot_contact(cls, min_step, n):
        return cls("foot", np.zeros(n), 0.0, float(min_step))

    def pack(self):
        from .swing import FOOT_CONTACT, GUARD, SWITCH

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
        return -robot.swing_foot * np.sin(q)
