"""How a walk ends: one enumeration, used by the compiled walk (as integers), the results,
the sweeps' tables and the command line (as names)."""

from enum import IntEnum


class Outcome(IntEnum):
    COMPLETED = 0
    FELL = 1
    NO_IMPACT = 2
    NEGATIVE_NORMAL_IMPULSE = 3
    FOOT_SLIPS = 4
    STANCE_FOOT_STAYS = 5
    NON_FINITE_STATE = 6
    STEP_SIZE_UNDERFLOW = 7
    STEP_LIMIT_EXCEEDED = 8
    TORQUE_LIMIT_EXCEEDED = 9
    SPEED_LIMIT_EXCEEDED = 10
    STANCE_FOOT_LIFTS = 11
    STANCE_FOOT_SLIPS = 12
    SWING_FOOT_SCUFFS = 13
    REACHED_ORBIT = 14

    @property
    def label(self):
        """The name used in results, tables and JSON, e.g. ``"negative_normal_impulse"``."""
        return self.name.lower()

    @property
    def description(self):
        return DESCRIPTIONS[self]

    @classmethod
    def from_label(cls, label):
        return cls[label.upper()]


DESCRIPTIONS = {
    Outcome.COMPLETED: "walked all requested steps",
    Outcome.FELL: "the hip dropped below the fall height, or a point mass went below the surface",
    Outcome.NO_IMPACT: "the step did not end within simulation.max_step_time",
    Outcome.NEGATIVE_NORMAL_IMPULSE: "impact with a non-positive normal impulse (the foot would pull on the ground)",
    Outcome.FOOT_SLIPS: "the impact's impulse is outside the friction cone (the new stance foot slips as it lands)",
    Outcome.STANCE_FOOT_STAYS: "the old stance foot does not leave the ground after the impact",
    Outcome.NON_FINITE_STATE: "the state became non-finite (the simulation blew up)",
    Outcome.STEP_SIZE_UNDERFLOW: "the integrator could not meet its tolerance with a positive step",
    Outcome.STEP_LIMIT_EXCEEDED: "the swing phase needed more integrator steps than simulation.max_rk_steps "
                                 "(too stiff for the explicit method: lower the gains or raise the limit)",
    Outcome.TORQUE_LIMIT_EXCEEDED: "a torque exceeded the torque limit",
    Outcome.SPEED_LIMIT_EXCEEDED: "an actuated joint turned faster than the speed limit",
    Outcome.STANCE_FOOT_LIFTS: "the stance foot's normal force reached zero during the swing (the foot would lift off)",
    Outcome.STANCE_FOOT_SLIPS: "the stance foot's force left the friction cone during the swing (the foot would slip)",
    Outcome.SWING_FOOT_SCUFFS: "the swing foot went below the surface before the end of the step (it would scuff)",
    Outcome.REACHED_ORBIT: "a pre-impact state entered the gait's contraction ball: the walker walks on to the "
                           "periodic gait, and no further step was simulated",
}

#: every outcome's label, in code order
LABELS = tuple(o.label for o in Outcome)
