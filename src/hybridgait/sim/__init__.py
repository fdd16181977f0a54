"""Hybrid simulation: adaptive Runge-Kutta swing phases with event location, impacts, walks."""

from .batch import BatchResult, walk_batch, walk_batch_packed
from .compiled import walk_compiled
from .hybrid import SimulationOptions, closed_loop, walk
from .result import OUTCOMES, StepRecord, Trajectory, WalkResult
from .tableau import DOPRI5, Tableau

__all__ = ["SimulationOptions", "walk", "walk_compiled", "walk_batch", "walk_batch_packed", "BatchResult",
           "closed_loop", "OUTCOMES", "StepRecord", "Trajectory", "WalkResult", "DOPRI5", "Tableau"]
