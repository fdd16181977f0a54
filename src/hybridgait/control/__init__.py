"""Controllers of the virtual constraints: each a law on the outputs (``law``), applied
through feedback regularization (``regularization``) on the controller's nominal model.

A new controller is one module here and one line in ``CONTROLLERS``.
"""

from .finite_time import FiniteTimePFL, bhat_bernstein
from .geometric_pid import PAPER_GAINS, GeometricPD, GeometricPID
from .io_linearization import InputOutputPD
from .law import AFTER_IMPACT_SIGNATURE, LAW_SIGNATURE, Controller, Parameter
from .metric import METRICS
from .outputs import VirtualConstraints, constant_outputs, impact_invariant, joined, paper_outputs
from .passive import Passive

CONTROLLERS = {cls.kind: cls for cls in (GeometricPID, GeometricPD, FiniteTimePFL, InputOutputPD, Passive)}
CONTROLLER_KINDS = tuple(CONTROLLERS)


def controller_parameters():
    """Every registered controller's parameters by name (a name two controllers share has one default)."""
    merged = {}
    for cls in CONTROLLERS.values():
        for name, spec in cls.PARAMETERS.items():
            if merged.setdefault(name, spec) != spec:
                raise RuntimeError(f"controllers disagree on the parameter {name!r}")
    return merged


__all__ = ["Controller", "Parameter", "LAW_SIGNATURE", "AFTER_IMPACT_SIGNATURE", "GeometricPID", "GeometricPD",
           "FiniteTimePFL", "InputOutputPD", "Passive", "bhat_bernstein", "VirtualConstraints", "constant_outputs",
           "paper_outputs", "impact_invariant", "joined", "METRICS", "PAPER_GAINS", "CONTROLLERS", "CONTROLLER_KINDS",
           "controller_parameters"]
