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
    Outcome.FOOT_SLIPS: "impact impulse outside the friction cone",
    Outcome.STANCE_FOOT_STAYS: "the old stance foot does not leave the ground after the impact",
    Outcome.NON_FINITE_STATE: "the state became non-finite (the simulation blew up)",
    Outcome.STEP_SIZE_UNDERFLOW: "the integrator could not meet its tolerance with a positive step",
    Outcome.STEP_LIMIT_EXCEEDED: "the swing phase needed more integrator steps than simulation.max_rk_steps "
                                 "(too stiff for the explicit method: lower the gains or raise the limit)",
    Outcome.TORQUE_LIMIT_EXCEEDED: "a torque exceeded the torque limit",
}

#: every outcome's label, in code order
LABELS = tuple(o.label for o in Outcome)
