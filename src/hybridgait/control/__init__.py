"""Controllers of the virtual constraints: geometric PID/PD and the finite-time baseline."""

from .base import OutputController
from .finite_time import FiniteTimePFL, bhat_bernstein
from .geometric_pid import PAPER_GAINS, GeometricPD, GeometricPID
from .metric import METRICS
from .outputs import LinearOutputs, paper_outputs
from .regularization import output_torque

CONTROLLER_KINDS = ("geometric-pid", "geometric-pd", "finite-time")

__all__ = ["OutputController", "GeometricPID", "GeometricPD", "FiniteTimePFL", "bhat_bernstein",
           "LinearOutputs", "paper_outputs", "output_torque", "METRICS", "PAPER_GAINS", "CONTROLLER_KINDS"]
