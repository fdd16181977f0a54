"""Walkers shared by the compiled-path tests: one per controller kind, and a falling one."""

import math

import numpy as np

from hybridgait import SimulationOptions, ThreeLinkBiped
from hybridgait.control import FiniteTimePFL, GeometricPD, GeometricPID, paper_outputs

TIGHT = SimulationOptions(rtol=1e-11, atol=1e-12)
PAPER_Q0 = np.radians([11.25, -15.0, 112.0])
PAPER_DQ0 = np.array([1.3, -1.4, 0.0])


def paper_robot(**multipliers):
    return ThreeLinkBiped(m=1.0, M_H=1.0, M_T=3.0, l=0.75, r=1.0, slope=math.radians(25.0)).scaled(**multipliers)


def walker(kind):
    """``(plant, controller, switch_angle, q0, dq0)`` for a controller kind or a named case."""
    nominal = paper_robot()
    outputs = paper_outputs(math.radians(110.0))
    switch = math.radians(15.0)
    if kind == "pid-paper":
        return paper_robot(M_T=1.5), GeometricPID(nominal, outputs, metric="paper"), switch, PAPER_Q0, PAPER_DQ0
    if kind == "pid-identity":
        return paper_robot(m=1.5), GeometricPID(nominal, outputs, metric="identity"), switch, PAPER_Q0, PAPER_DQ0
    if kind == "pid-reset":
        ctrl = GeometricPID(nominal, outputs, metric="identity", integral_at_impact="reset")
        return paper_robot(M_T=1.5), ctrl, switch, PAPER_Q0, PAPER_DQ0
    if kind == "pd":
        return nominal, GeometricPD(nominal, outputs, metric="identity"), switch, PAPER_Q0, PAPER_DQ0
    if kind == "finite-time":
        grizzle = ThreeLinkBiped(m=5.0, M_H=15.0, M_T=10.0, l=0.5, r=1.0, slope=0.0)
        return (grizzle, FiniteTimePFL(grizzle, paper_outputs(math.pi / 6)), math.pi / 8,
                np.array([-math.pi / 8, math.pi / 8, math.pi / 6]), np.array([1.2, -1.2, 0.0]))
    if kind == "falls":
        return (nominal, GeometricPID(nominal, outputs, metric="identity"), switch, PAPER_Q0,
                np.array([0.2, -0.2, 0.0]))
    if kind == "torque-limit":
        ctrl = GeometricPID(nominal, outputs, metric="identity", torque_limit=15.0, saturate=False)
        return nominal, ctrl, switch, PAPER_Q0, PAPER_DQ0
    if kind == "saturated":
        ctrl = GeometricPID(nominal, outputs, metric="identity", torque_limit=15.0, saturate=True)
        return nominal, ctrl, switch, PAPER_Q0, PAPER_DQ0
    raise KeyError(kind)
