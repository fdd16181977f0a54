"""Analysis of gaits: return map, fixed points and Floquet multipliers, hybrid zero dynamics,
static balance, a stable gait's contraction ball (early exit of batches)."""

from .contraction import ContractionBall, contraction_ball
from .fixed_point import FixedPointResult, MapFailure, jacobian, newton_fixed_point
from .hzd import HybridZeroDynamics, HZDFixedPoint
from .orbit import OrbitResult, find_orbit, output_distance
from .return_map import ReturnMap
from .statics import balance_ratio_bound, lambda_max, satisfies_static_balance, torso_refs_for_slope

__all__ = ["ContractionBall", "contraction_ball", "FixedPointResult", "MapFailure", "jacobian", "newton_fixed_point", "HybridZeroDynamics",
           "HZDFixedPoint", "OrbitResult", "find_orbit", "output_distance", "ReturnMap",
           "balance_ratio_bound", "lambda_max", "satisfies_static_balance", "torso_refs_for_slope"]
