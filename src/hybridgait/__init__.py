"""hybridgait: simulate, stabilize and analyse hybrid models of walking robots."""

from ._cache import install

install()   # numba's cache keyed on each function's real dependencies, before anything compiles

from .model import ImpactChecks, PlanarBiped, ThreeLinkBiped, builtin_robots, impact_map, load_robot  # noqa: E402
from .outcomes import Outcome  # noqa: E402
from .scenarios import Scenario, ScenarioError, load_scenario  # noqa: E402
from .sim import SimulationOptions, WalkProblem, WalkResult, walk  # noqa: E402
from .simulate import simulate, simulate_batch  # noqa: E402

__version__ = "0.2.0"


def __getattr__(name):
    """``hg.analysis`` on first use (it imports SciPy, which a walk does not need)."""
    if name == "analysis":
        import importlib

        return importlib.import_module(".analysis", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["ThreeLinkBiped", "PlanarBiped", "load_robot", "builtin_robots", "ImpactChecks", "impact_map",
           "Outcome", "SimulationOptions", "WalkProblem", "WalkResult", "walk", "Scenario", "ScenarioError",
           "load_scenario", "simulate", "simulate_batch", "analysis", "__version__"]
