"""Per-step records and the result of a walk, with the JSON shape of the command line."""

import math
from dataclasses import dataclass, field

import numpy as np

from ..outcomes import Outcome


def _finite_or_none(v):
    """JSON has no infinity: a non-finite number is ``null``."""
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class StepRecord:
    index: int
    step_time: float
    t_impact: float
    pre_q: np.ndarray
    pre_dq: np.ndarray
    pre_z: np.ndarray
    post_q: np.ndarray
    post_dq: np.ndarray
    post_z: np.ndarray
    impulse: np.ndarray            # (tangential, normal) on the new stance foot, N s
    output_error: np.ndarray       # q_e at the pre-impact state, rad
    output_error_rate: np.ndarray  # q_e' at the pre-impact state, rad/s
    peak_torque: np.ndarray        # max |u_i| over the swing, N m
    min_swing_foot_height: float   # lowest swing-foot height during the swing, m (negative: scuffing)
    step_length: float             # swing-foot advance along the surface at impact, m
    stance_force: np.ndarray       # over the swing: (min F_n, max F_n, max |F_t| / F_n), N, N, 1 (inf: F_n <= 0)
    peak_power: np.ndarray         # max |u_i (B^T q')_i| over the swing, W
    peak_speed: np.ndarray         # max |(B^T q')_i| over the swing, rad/s

    @property
    def min_normal_force(self):
        return float(self.stance_force[0])

    @property
    def max_friction_ratio(self):
        return float(self.stance_force[2])

    def to_dict(self):
        return {
            "index": self.index,
            "step_time": self.step_time,
            "pre_impact": {"q": self.pre_q.tolist(), "dq": self.pre_dq.tolist()},
            "post_impact": {"q": self.post_q.tolist(), "dq": self.post_dq.tolist()},
            "impulse": self.impulse.tolist(),
            "output_error": {
                "q_e": self.output_error.tolist(),
                "dq_e": self.output_error_rate.tolist(),
                "norm": float(np.sqrt(self.output_error @ self.output_error
                                      + self.output_error_rate @ self.output_error_rate)),
            },
            "stance_force": {"min_normal": _finite_or_none(self.stance_force[0]),
                             "max_normal": _finite_or_none(self.stance_force[1]),
                             "max_friction_ratio": _finite_or_none(self.stance_force[2])},
            "peak_torque": self.peak_torque.tolist(),
            "peak_power": self.peak_power.tolist(),
            "peak_speed": self.peak_speed.tolist(),
            "min_swing_foot_height": self.min_swing_foot_height,
            "step_length": self.step_length,
            "integral_state": {"pre_impact": self.pre_z.tolist(), "post_impact": self.post_z.tolist()},
        }


@dataclass
class Trajectory:
    """The continuous motion sampled on a uniform grid, plus each phase's end points.

    ``t`` (s, from the start of the walk), ``x`` rows ``(q, dq, z)``, ``u`` torques, ``force``
    the stance foot's ``(F_t, F_n)`` (N), ``step`` the index of the swing phase each sample
    belongs to, ``stance_x`` the position of that phase's stance foot along the surface (m).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    force: np.ndarray
    step: np.ndarray
    stance_x: np.ndarray
    n: int

    @property
    def q(self):
        return self.x[:, : self.n]

    @property
    def dq(self):
        return self.x[:, self.n: 2 * self.n]


@dataclass
class WalkResult:
    scenario: str
    outcome: str
    steps: list = field(default_factory=list)
    trajectory: Trajectory | None = None
    final_state: np.ndarray | None = None
    message: str = ""
    evaluations: int = 0          # right-hand-side evaluations of the closed loop
    end_time: float = 0.0         # s from the start, where the walk ended (an event's time when it failed)
    limits: str = ""              # the limits profile it walked under (a scenario's ``limits_label``)

    @property
    def steps_completed(self):
        return len(self.steps)

    @property
    def walked(self):
        return self.outcome in ("completed", "reached_orbit")

    def headline(self):
        """``"fell after 1 step"``: the outcome and the steps completed, as a person reads them."""
        n = self.steps_completed
        return f"{self.outcome} after {n} step{'' if n == 1 else 's'}"

    def step_times(self):
        return np.array([s.step_time for s in self.steps])

    def to_dict(self):
        return {
            "scenario": self.scenario,
            "outcome": self.outcome,
            "limits": self.limits,
            "steps_completed": self.steps_completed,
            "end_time": self.end_time,
            "final_state": None if self.final_state is None else self.final_state.tolist(),
            "message": self.message or Outcome.from_label(self.outcome).description,
            "steps": [s.to_dict() for s in self.steps],
        }
