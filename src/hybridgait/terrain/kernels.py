"""The ground under a walker, compiled: its height and inclination where a foot is.

The walker's frame is the *base plane*'s: x along it, y along its normal, gravity tilted by the
plane's slope (``model.kernels.ROBOT.slope``, positive uphill). The terrain is a height
``y = H_k(x)`` over that plane, which may depend on the step ``k`` (random ground is drawn
footfall by footfall), and each guard, impact and stance force reads it where the foot is:

* ``SLOPE``: the base plane itself, ``H = 0``;
* ``PROFILE``: piecewise linear through points ``(x_i, y_i)`` (x strictly increasing), level
  beyond its ends: steps, stairs (a riser is a steep segment), gaps, bumps;
* ``RANDOM``: from footfall ``k`` at ``(x_k, y_k)`` the ground ahead is a ray: of inclination
  ``delta_k`` (``vary = SLOPE_DRAWS``: ``H_k(x) = y_k + (x - x_k) tan delta_k``) or level at the
  offset ``delta_k`` (``vary = HEIGHT_DRAWS``: ``H_k(x) = y_k + delta_k``), ``delta_k`` drawn
  i.i.d. (normal, uniform, or one of a list), so the ground between footfalls ``k`` and
  ``k + 1`` has the drawn slope. Footfall ``k`` stands on ray ``k - 1`` (footfall 0 on the base
  plane), which is the ground behind it in step ``k`` (where the trailing foot lifts off).

The draws are a pure function of ``(seed, k)`` (``draw``): a counter-based generator
(SplitMix64's finalizer on ``seed`` and ``k``, Box-Muller for the normal), so that a walk's
ground does not depend on how it is cut into chunks, on other walkers of a batch or on the
order they run in. NumPy's generators cannot be called from compiled code and numba's
``np.random`` keeps one hidden state per thread, which would make the ground depend on all of
that.

Inclinations are relative to the base plane (radians, positive where the ground rises in +x).
"""

from math import atan, cos, log, pi, sin, sqrt, tan

import numpy as np
from numba import njit

from ..kernel import kernel
from ..layout import Layout
from .signature import GROUND_SIGNATURE

SLOPE, PROFILE, RANDOM = 0, 1, 2
SLOPE_DRAWS, HEIGHT_DRAWS = 0, 1
NORMAL, UNIFORM, LIST = 0, 1, 2

TERRAIN = Layout("Terrain", """
    kind:int       0 slope (the base plane), 1 profile, 2 random
    points:int     the profile's points
    values:int     the random ground's list of values
    vary:int       random: 0 the ray's inclination is drawn, 1 its height offset
    law:int        random: 0 normal, 1 uniform, 2 one of the list, each equally likely
    a              random: the normal's mean or the uniform's low end (rad or m, relative to the base plane)
    b              random: the normal's standard deviation or the uniform's high end
    seed:int       random: the seed of the draws
    x:points       m, the profile's points along the base plane, increasing
    y:points       m, their heights over it
    list:values    random: the values drawn from (rad or m, relative to the base plane)
""")

_GOLDEN, _M1, _M2 = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_UNIT = 1.0 / 9007199254740992.0        # 2^-53


@njit(cache=True, _nrt=False)
def _mix(z):
    """SplitMix64's finalizer (Steele, Lea & Flood 2014): a bijection of 64-bit words that spreads
    every input bit over every output bit."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True, _nrt=False)
def uniform01(seed, k, j):
    """A uniform number in (0, 1) (53 bits), the ``j``-th of draw ``k`` of ``seed``."""
    z = _mix(np.uint64(seed) * _GOLDEN + np.uint64(k) * np.uint64(2) + np.uint64(j))
    z = _mix(z + _GOLDEN)
    return (float(z >> _S11) + 0.5) * _UNIT


@njit(cache=True, _nrt=False)
def draw(T, k):
    """``delta_k`` of a random terrain row ``T``: its inclination (rad) or height offset (m)."""
    seed, law = TERRAIN.seed(T), TERRAIN.law(T)
    u = uniform01(seed, k, 0)
    if law == NORMAL:
        return TERRAIN.a(T) + TERRAIN.b(T) * sqrt(-2.0 * log(u)) * cos(2.0 * pi * uniform01(seed, k, 1))
    if law == UNIFORM:
        return TERRAIN.a(T) + (TERRAIN.b(T) - TERRAIN.a(T)) * u
    values = TERRAIN.list(T)
    return values[min(int(u * values.size), values.size - 1)]


@njit(cache=True, _nrt=False)
def _segment(xs, x):
    """The profile segment ``i`` (from point ``i`` to ``i + 1``) that holds ``x``; -1 before the
    first point, ``len - 1`` after the last."""
    lo, hi = -1, xs.size - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return hi if xs[hi] <= x else lo


@njit(cache=True, _nrt=False)
def _profile(T, x):
    xs, ys = TERRAIN.x(T), TERRAIN.y(T)
    i = _segment(xs, x)
    if i < 0:
        return ys[0], 0.0
    if i >= xs.size - 1:
        return ys[xs.size - 1], 0.0
    rise, run = ys[i + 1] - ys[i], xs[i + 1] - xs[i]
    return ys[i] + rise * (x - xs[i]) / run, atan(rise / run)


@njit(cache=True, _nrt=False)
def _random(T, k, foot_x, foot_y, x):
    heights = TERRAIN.vary(T) == HEIGHT_DRAWS
    if x < foot_x:                      # behind the stance foot: ray k - 1, through it
        if k <= 0 or heights:
            return foot_y, 0.0
        delta = draw(T, k - 1)
        return foot_y + (x - foot_x) * tan(delta), delta
    delta = draw(T, k)
    if heights:
        return foot_y + delta, 0.0
    return foot_y + (x - foot_x) * tan(delta), delta


@njit(cache=True, _nrt=False)
def ground(T, k, foot_x, foot_y, x):
    """``(H_k(x), its inclination)``: the ground's height over the base plane (m) and its
    inclination relative to it (rad) at ``x`` in step ``k``, whose stance foot is at ``(foot_x,
    foot_y)`` (random ground behind the stance foot: ray ``k - 1``, the base plane for ``k = 0``)."""
    kind = TERRAIN.kind(T)
    if kind == SLOPE:
        return 0.0, 0.0
    if kind == PROFILE:
        return _profile(T, x)
    return _random(T, k, foot_x, foot_y, x)


# The walk calls the ground through a pointer (``System.ground``), one kernel per kind, so that
# its code is compiled once, not into every guard, and only for the kinds walked on.

@kernel(GROUND_SIGNATURE, description="the plane")
def plane_ground(T, k, foot_x, foot_y, x):
    """``ground`` on the base plane: 0 and 0."""
    return 0.0, 0.0


@kernel(GROUND_SIGNATURE, description="the profile")
def profile_ground(T, k, foot_x, foot_y, x):
    """``ground`` of a profile."""
    return _profile(T, x)


@kernel(GROUND_SIGNATURE, description="the random ground")
def random_ground(T, k, foot_x, foot_y, x):
    """``ground`` of random rays from each footfall."""
    return _random(T, k, foot_x, foot_y, x)


#: the ground's kernel of each kind (``SLOPE``, ``PROFILE``, ``RANDOM``)
GROUND_KERNELS = (plane_ground, profile_ground, random_ground)


@njit(cache=True, _nrt=False, inline="always")
def to_ground_frame(F, incline):
    """Rotate ``F = (x, y)`` in place from the base plane's frame into the ground's (tangent,
    normal) at ``incline``; nothing to do on the base plane itself (exactly)."""
    if incline != 0.0:
        c, s = cos(incline), sin(incline)
        F[0], F[1] = c * F[0] + s * F[1], c * F[1] - s * F[0]
