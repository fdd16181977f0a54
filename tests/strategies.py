"""Hypothesis strategies: random robots (every built-in one and the tests' own robot files,
parameters scaled) and random states."""

from pathlib import Path

import numpy as np
from hypothesis import strategies as st

from hybridgait.model import ThreeLinkBiped, builtin_robots, load_robot

#: robot files of the tests: what no built-in robot has (centres of mass off their links' axes)
TEST_ROBOTS = sorted(str(p) for p in (Path(__file__).parent / "data" / "robots").glob("*.toml"))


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


@st.composite
def any_robot(draw):
    """A built-in robot (or a test robot file) with every parameter scaled by U(0.7, 1.3) (centres
    of mass kept on their links), on a random slope, with or without the motors' reflected inertia."""
    name = draw(st.sampled_from(builtin_robots() + TEST_ROBOTS))
    base = load_robot(name)
    scaled = {}
    for key, value in base.parameters.items():
        scaled[key] = value * draw(floats(0.7, 1.3)) if value else value
    for key in list(scaled):          # a centre of mass may not leave its link
        if key.startswith("c_"):
            scaled[key] = min(scaled[key], 0.9 * scaled["l_" + key[2:]])
        if key == "b":
            scaled[key] = min(scaled[key], 0.9 * scaled["l"])
    return load_robot(name, slope=draw(floats(-0.4, 0.4)), g=draw(floats(1, 20)),
                      reflected_inertia=draw(st.booleans()), **scaled)


def vectors(n, lo, hi):
    return st.lists(floats(lo, hi), min_size=n, max_size=n).map(np.array)


def states(n, angle=np.pi, rate=4.0):
    return st.tuples(vectors(n, -angle, angle), vectors(n, -rate, rate))


angles = vectors(3, -np.pi, np.pi)
rates = vectors(3, -4, 4)
