"""The benchmark's walker: the paper's Fig. 4 set-up (swap for ``load_scenario("paper-fig4")``);
and, for the cost of one evaluation of a five-link closed loop, RABBIT (``rabbit``).

Plant: ``ThreeLinkBiped(m=1, M_H=1, M_T=3, l=0.75, r=1)`` on a 25 deg slope; controller: the
geometric PID with the paper's gains and metric on the nominal model, torso reference 110 deg;
switching at ``q1 = 15 deg``; the paper's initial state ``q = (11.25, -15, 112) deg``,
``q' = (1.3, -1.4, 0) rad/s``, started as a swing state; 30 steps.
"""

import math

import numpy as np

from hybridgait import SimulationOptions, ThreeLinkBiped
from hybridgait.control import GeometricPID, InputOutputPD, VirtualConstraints, paper_outputs
from hybridgait.model import load_robot
from hybridgait.sim import StepGuard, WalkProblem

STEPS = 30
SWITCH_ANGLE = math.radians(15.0)


def paper_fig4(torso_multiplier=1.0, leg_multiplier=1.0):
    """``(problem, q0, dq0)``; multipliers scale the plant's ``M_T`` and ``m``. The problem has
    the default options (``options`` below sets the tolerance and the method)."""
    nominal = ThreeLinkBiped(m=1.0, M_H=1.0, M_T=3.0, l=0.75, r=1.0, slope=math.radians(25.0))
    plant = nominal.scaled(M_T=torso_multiplier, m=leg_multiplier)
    controller = GeometricPID(nominal, paper_outputs(math.radians(110.0)), kp=1500.0, kd=1250.0, ki=120.0,
                              metric="paper")
    problem = WalkProblem(plant, controller, StepGuard.switch(SWITCH_ANGLE, [1.0, 0.0, 0.0]))
    q0 = np.radians([11.25, -15.0, 112.0])
    dq0 = np.array([1.3, -1.4, 0.0])
    return problem, q0, dq0


def rabbit():
    """``(problem, q0, dq0)``: RABBIT (the built-in ``rabbit``, rotor inertia reflected) on level
    ground, its four actuated joints held at the posture ``q0`` by input-output linearization
    with PD (``kp = 1500, kd = 1250``), at a state with the legs apart and the knees bent. Only
    its right-hand side and impact map are timed: the state need not lie on a gait (none is
    designed for RABBIT yet)."""
    robot = load_robot("rabbit", reflected_inertia=True)
    q0 = np.radians([10.0, -15.0, 20.0, 35.0, 5.0])
    dq0 = np.array([0.8, -1.0, 0.5, -2.0, 0.1])
    H0 = np.array([[0, -1, 0, 0, 1], [0, 0, -1, 0, 1], [-1, 1, 0, 0, 0], [0, 0, 1, -1, 0]], float)
    outputs = VirtualConstraints(H0, [0.5, 0.5, 0, 0, 0], "constant", (H0 @ q0).reshape(-1, 1))
    controller = InputOutputPD(robot, outputs, kp=1500.0, kd=1250.0)
    return WalkProblem(robot, controller, StepGuard.foot_contact(0.05, robot.n)), q0, dq0


def options(rtol, method="dopri5"):
    """The benchmark's options at a tolerance: ``atol = rtol / 10``."""
    return SimulationOptions(rtol=rtol, atol=rtol / 10, method=method)


def pre_states(result):
    """The pre-impact states ``(q, q', z)`` of a ``WalkResult``'s steps."""
    return [np.concatenate((s.pre_q, s.pre_dq, s.pre_z)) for s in result.steps]


def reference_phases(tight, x0):
    """``(starts, durations, ends)`` of a reference walk's swing phases: each phase from the
    reference post-impact state (``x0`` for the first) over the reference step time, to the
    reference pre-impact state (what ``stiff.py`` and numbalsoda's row integrate)."""
    starts = np.array([x0] + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in tight.steps[:-1]])
    return starts, tight.step_times(), np.array(pre_states(tight))
