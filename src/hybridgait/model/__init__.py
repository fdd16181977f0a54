"""Planar bipeds: manipulator terms, energy, kinematics, and the impact map."""

from .impact import ImpactChecks, ImpactResult, impact_map
from .five_link import FiveLinkBiped
from .planar import PlanarBiped
from .three_link import InvalidParameter, ThreeLinkBiped

__all__ = ["PlanarBiped", "FiveLinkBiped", "ThreeLinkBiped", "InvalidParameter", "ImpactChecks", "ImpactResult", "impact_map"]
