"""Walkers shared by the walk tests: one per controller kind, and falling, torque-limited ones."""

import math

import numpy as np

from hybridgait import SimulationOptions, ThreeLinkBiped
from hybridgait.control import FiniteTimePFL, GeometricPD, GeometricPID, InputOutputPD, paper_outputs
from hybridgait.sim import ActuatorLimits, StepGuard, WalkProblem

TIGHT = SimulationOptions(rtol=1e-11, atol=1e-12)
PAPER_Q0 = np.radians([11.25, -15.0, 112.0])
PAPER_DQ0 = np.array([1.3, -1.4, 0.0])
KINDS = ["pid-paper", "pid-identity", "pid-reset", "pd", "io-pd", "finite-time", "falls", "torque-limit", "saturated"]


def paper_robot(**multipliers):
    return ThreeLinkBiped(m=1.0, M_H=1.0, M_T=3.0, l=0.75, r=1.0, slope=math.radians(25.0)).scaled(**multipliers)


def walker(kind, options=TIGHT):
    """``(problem, q0, dq0)`` for a controller kind or a named case."""
    nominal = paper_robot()
    outputs = paper_outputs(math.radians(110.0))
    switch = StepGuard.switch(math.radians(15.0), [1.0, 0.0, 0.0])
    plant, limits, q0, dq0 = nominal, ActuatorLimits(), PAPER_Q0, PAPER_DQ0
    if kind == "pid-paper":
        plant, ctrl = paper_robot(M_T=1.5), GeometricPID(nominal, outputs, metric="paper")
    elif kind == "pid-identity":
        plant, ctrl = paper_robot(m=1.5), GeometricPID(nominal, outputs, metric="identity")
    elif kind == "pid-reset":
        plant = paper_robot(M_T=1.5)
        ctrl = GeometricPID(nominal, outputs, metric="identity", integral_at_impact="reset")
    elif kind == "pd":
        ctrl = GeometricPD(nominal, outputs, metric="identity")
    elif kind == "io-pd":
        plant, ctrl = paper_robot(M_T=1.2), InputOutputPD(nominal, outputs, kp=400.0, kd=40.0)
    elif kind == "finite-time":
        plant = ThreeLinkBiped(m=5.0, M_H=15.0, M_T=10.0, l=0.5, r=1.0, slope=0.0)
        ctrl = FiniteTimePFL(plant, paper_outputs(math.pi / 6))
        switch = StepGuard.switch(math.pi / 8, [1.0, 0.0, 0.0])
        q0, dq0 = np.array([-math.pi / 8, math.pi / 8, math.pi / 6]), np.array([1.2, -1.2, 0.0])
    elif kind == "falls":
        ctrl, dq0 = GeometricPID(nominal, outputs, metric="identity"), np.array([0.2, -0.2, 0.0])
    elif kind in ("torque-limit", "saturated"):
        ctrl = GeometricPID(nominal, outputs, metric="identity")
        limits = ActuatorLimits(torque_limit=15.0, saturate=kind == "saturated")
    else:
        raise KeyError(kind)
    return WalkProblem(plant, ctrl, switch, options, limits), q0, dq0
