"""Per-step records and the result of a walk, with the JSON shape of the command line."""

from dataclasses import dataclass, field

import numpy as np

OUTCOMES = {
    "completed": "walked all requested steps",
    "fell": "the hip dropped below the fall height, or a point mass went below the surface",
    "no_impact": "the switching surface was not reached within the step time limit",
    "negative_normal_impulse": "impact with a non-positive normal impulse (the foot would pull on the ground)",
    "foot_slips": "impact impulse outside the friction cone",
    "stance_foot_stays": "the old stance foot does not leave the ground after the impact",
    "non_finite_state": "the state became non-finite (the simulation blew up)",
    "step_size_underflow": "the integrator could not meet its tolerance with a positive step",
    "step_limit_exceeded": "the swing phase needed more integrator steps than simulation.max_rk_steps "
                           "(too stiff for the explicit method: lower the gains or raise the limit)",
    "torque_limit_exceeded": "a hip torque exceeded the controller's torque limit",
}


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
            "peak_torque": self.peak_torque.tolist(),
            "min_swing_foot_height": self.min_swing_foot_height,
            "integral_state": {"pre_impact": self.pre_z.tolist(), "post_impact": self.post_z.tolist()},
        }


@dataclass
class Trajectory:
    """The continuous motion sampled on a uniform grid, plus each phase's end points.

    ``t`` (s, from the start of the walk), ``x`` rows ``(q, dq, z)``, ``u`` torques,
    ``step`` the index of the swing phase each sample belongs to, ``stance_x`` the position of
    that phase's stance foot along the surface (m).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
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

    @property
    def steps_completed(self):
        return len(self.steps)

    @property
    def walked(self):
        return self.outcome == "completed"

    def step_times(self):
        return np.array([s.step_time for s in self.steps])

    def to_dict(self):
        return {
            "scenario": self.scenario,
            "outcome": self.outcome,
            "steps_completed": self.steps_completed,
            "message": self.message or OUTCOMES.get(self.outcome, ""),
            "steps": [s.to_dict() for s in self.steps],
        }
