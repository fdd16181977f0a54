"""Hybrid simulation: a generic integrator with dense output and events (``integrator``,
``runge_kutta``, ``bdf``), the walker's swing phase as one of its systems (``swing``), and the
compiled hybrid walk (``walk``) with its batches (``batch``)."""

from .options import ActuatorLimits, Contact, SimulationOptions, StepGuard
from .result import StepRecord, Trajectory, WalkResult
from .tableau import DOPRI5, Tableau
from .problem import WalkProblem
from .walk import walk

__all__ = ["SimulationOptions", "ActuatorLimits", "Contact", "StepGuard", "WalkProblem", "walk", "StepRecord", "Trajectory",
           "WalkResult", "DOPRI5", "Tableau"]
