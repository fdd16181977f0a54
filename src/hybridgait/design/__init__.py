"""Gait design: periodic gaits on the hybrid zero dynamics by nonlinear programming.

``load_design`` reads a design file (``spec``), its ``problem()`` is the program (``problem``),
``solve`` runs SLSQP on it (``solve``), and the spec's ``designed(result)`` is the designed
scenario's data, as ``hybridgait design`` writes it.
"""

from .solve import DesignError, DesignResult, solve
from .spec import DesignSpec, builtin_names, load_design

__all__ = ["load_design", "DesignSpec", "builtin_names", "solve", "DesignResult", "DesignError"]
