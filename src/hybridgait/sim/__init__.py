"""Hybrid simulation: adaptive Runge-Kutta swing phases with event location, impacts, walks."""

from .hybrid import SimulationOptions, closed_loop, walk
from .result import OUTCOMES, StepRecord, Trajectory, WalkResult
from .tableau import DOPRI5, Tableau

__all__ = ["SimulationOptions", "walk", "closed_loop", "OUTCOMES", "StepRecord", "Trajectory",
           "WalkResult", "DOPRI5", "Tableau"]
