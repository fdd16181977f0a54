"""hybridgait: simulate, stabilize and analyse hybrid models of walking robots."""

from .model import ImpactChecks, PlanarBiped, ThreeLinkBiped, impact_map
from .sim import SimulationOptions, WalkResult, walk

__version__ = "0.1.0"

__all__ = ["ThreeLinkBiped", "PlanarBiped", "ImpactChecks", "impact_map", "SimulationOptions",
           "WalkResult", "walk", "__version__"]
