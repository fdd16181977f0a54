"""Hybrid simulation: adaptive Runge-Kutta swing phases with event location, impacts, walks.

``walk`` is the plain reference path; ``walk_compiled`` the same walk compiled with numba, and
``walk_batch`` (``walk_batch_packed`` on packed rows) many walkers in parallel on it.
"""

from .batch import BatchResult, walk_batch, walk_batch_packed
from .compiled import walk_compiled
from .hybrid import SimulationOptions, closed_loop, walk
from .result import OUTCOMES, StepRecord, Trajectory, WalkResult
from .tableau import DOPRI5, Tableau

__all__ = ["SimulationOptions", "walk", "walk_compiled", "walk_batch", "walk_batch_packed", "BatchResult",
           "closed_loop", "OUTCOMES", "StepRecord", "Trajectory", "WalkResult", "DOPRI5", "Tableau"]
