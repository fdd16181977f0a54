"""Hypothesis settings shared by every test (strategies live in ``strategies.py``)."""

from hypothesis import HealthCheck, settings

settings.register_profile("default", deadline=None, max_examples=40,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("default")
