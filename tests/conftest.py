"""Hypothesis settings shared by every test (strategies live in ``strategies.py``), and the
package's kernels compiled once for the whole run."""

import pytest
from hypothesis import HealthCheck, settings

from hybridgait import kernel

settings.register_profile("default", deadline=None, max_examples=40,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("default")


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels():
    """Every kernel of the package compiled (or loaded from numba's cache) before the first test,
    on every core (``kernel.compile_all``), rather than one by one by whichever test needs it."""
    kernel.compile_all(kernel.package_kernels())
