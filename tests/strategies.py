"""Hypothesis strategies: random robots and random states."""

import numpy as np
from hypothesis import strategies as st

from hybridgait.model import ThreeLinkBiped


def floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def robots(draw, inertias=True):
    """A ``ThreeLinkBiped`` with random masses, lengths, gravity, slope (and link inertias)."""
    kw = dict(m=draw(floats(0.2, 10)), M_H=draw(floats(0, 20)), M_T=draw(floats(0.2, 20)),
              l=draw(floats(0.1, 1.5)), r=draw(floats(0.3, 1.5)), g=draw(floats(1, 20)),
              slope=draw(floats(-0.6, 0.6)))
    if inertias:
        kw.update(leg_inertia=draw(floats(0, 0.5)), torso_inertia=draw(floats(0, 0.5)))
    return ThreeLinkBiped(**kw)


def vectors(n, lo, hi):
    return st.lists(floats(lo, hi), min_size=n, max_size=n).map(np.array)


angles = vectors(3, -np.pi, np.pi)
rates = vectors(3, -4, 4)
