"""Planar bipeds from robot files: equations of motion, energy, kinematics, the impact map."""

from .impact import ImpactChecks, ImpactResult, impact_map
from .planar import PlanarBiped, ThreeLinkBiped, load_robot
from .robot_file import builtin_robots, load_robot_file
from .tree import InvalidParameter

__all__ = ["PlanarBiped", "ThreeLinkBiped", "load_robot", "load_robot_file", "builtin_robots", "InvalidParameter",
           "ImpactChecks", "ImpactResult", "impact_map"]
