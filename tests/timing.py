"""Wall-clock bounds of the tests, scaled for a shared or loaded machine by one environment
variable, ``HYBRIDGAIT_TEST_TIME_SCALE`` (default 1: the bound a quiet machine meets; CI sets it)."""

import os

SCALE = float(os.environ.get("HYBRIDGAIT_TEST_TIME_SCALE", "1"))


def within(seconds):
    """``seconds``, scaled."""
    return seconds * SCALE
