"""Terrain: the ground a walker walks on, its own object (``kernels`` has its compiled form).

``Terrain.slope(lam)`` is a plane of inclination ``lam`` (rad, positive uphill), the only ground
of the paper; ``Terrain.profile(lam, x, y)`` a piecewise-linear height over that plane (steps,
stairs, stepping stones); ``Terrain.random(lam, vary, ...)`` seeded random ground in the manner
of Byl and Tedrake's metastable walkers: from each footfall a straight ray whose inclination
(``vary="slope"``) or height offset (``vary="height"``) is drawn i.i.d. The plane's slope tilts
gravity in the walker's frame (it is the plant's ``slope``); everything else is a height over
that plane, read where a foot is by the guards, the impact and the stance force.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import types

from ..kernel import kernel
from .kernels import (GROUND_KERNELS, HEIGHT_DRAWS, LIST, NORMAL, PROFILE, RANDOM, SLOPE, SLOPE_DRAWS, TERRAIN,
                      UNIFORM, draw, ground)

KINDS = ("slope", "profile", "random")
VARY = ("slope", "height")
DISTRIBUTIONS = ("normal", "uniform", "list")
MAX_PROFILE_POINTS = 100_000


class TerrainError(ValueError):
    """A terrain no ground can be."""


_v = types.float64[::1]


@kernel(types.UniTuple(_v, 2)(_v, types.int64, types.float64, types.float64, _v), nrt=True,
        description="the ground's heights")
def _heights(T, k, foot_x, foot_y, xs):
    h, a = np.empty(xs.size), np.empty(xs.size)
    for i in range(xs.size):
        h[i], a[i] = ground(T, k, foot_x, foot_y, xs[i])
    return h, a


@kernel(_v(_v, types.int64), nrt=True, description="the random ground's draws")
def _draws(T, count):
    out = np.empty(count)
    for k in range(count):
        out[k] = draw(T, k)
    return out


@dataclass(frozen=True, eq=False)
class Terrain:
    """The ground: ``kind`` (``KINDS``) over a base plane of inclination ``slope`` (rad)."""

    kind: str = "slope"
    slope: float = 0.0
    x: tuple = ()                 # profile: m along the base plane, strictly increasing
    y: tuple = ()                 # profile: m over it
    vary: str = "slope"           # random: what is drawn
    distribution: str = "normal"  # random: how
    a: float = 0.0                # random: the normal's mean or the uniform's low end (rad or m, relative)
    b: float = 0.0                # random: the normal's standard deviation or the uniform's high end
    values: tuple = ()            # random: the list drawn from (rad or m, relative)
    seed: int = 0

    def __post_init__(self):
        if self.kind not in KINDS:
            raise TerrainError(f"terrain kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not (math.isfinite(self.slope) and abs(self.slope) < math.pi / 2):
            raise TerrainError(f"the terrain's slope must be an angle in radians within (-pi/2, pi/2), "
                               f"got {self.slope!r}")
        if self.kind == "profile":
            x, y = np.asarray(self.x, float), np.asarray(self.y, float)
            if x.ndim != 1 or x.size < 2 or x.shape != y.shape or x.size > MAX_PROFILE_POINTS:
                raise TerrainError(f"a terrain profile needs 2 to {MAX_PROFILE_POINTS} points, as many x as y")
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                raise TerrainError("a terrain profile's points must be finite")
            if not np.all(np.diff(x) > 0):
                i = int(np.argmin(np.diff(x) > 0))
                raise TerrainError(f"a terrain profile's x must increase strictly (x[{i + 1}] = {x[i + 1]:g} m "
                                   f"follows x[{i}] = {x[i]:g} m); a riser is a steep segment, not a vertical one")
        if self.kind == "random":
            if self.vary not in VARY:
                raise TerrainError(f"terrain vary must be one of {', '.join(VARY)}, got {self.vary!r}")
            if self.distribution not in DISTRIBUTIONS:
                raise TerrainError(f"terrain distribution must be one of {', '.join(DISTRIBUTIONS)}, "
                                   f"got {self.distribution!r}")
            if not (isinstance(self.seed, (int, np.integer)) and 0 <= self.seed < 2 ** 53):
                raise TerrainError(f"the terrain's seed must be an integer in [0, 2^53), got {self.seed!r}")
            if self.distribution == "list" and not self.values:
                raise TerrainError("random terrain with distribution = list needs values")
            if self.distribution == "normal" and not self.b >= 0:
                raise TerrainError(f"the normal's standard deviation must not be negative, got {self.b:g}")
            if self.distribution == "uniform" and not self.b >= self.a:
                raise TerrainError(f"the uniform's high end ({self.b:g}) lies below its low end ({self.a:g})")
            drawn = {"list": self.values, "uniform": (self.a, self.b), "normal": (self.a,)}[self.distribution]
            if self.vary == "slope" and any(abs(self.slope + v) >= math.pi / 2 for v in drawn):
                raise TerrainError("a drawn ground slope must lie within (-90, 90) deg")

    # -- the kinds -----------------------------------------------------------------------
    @classmethod
    def plane(cls, slope):
        return cls("slope", float(slope))

    @classmethod
    def profile(cls, slope, x, y):
        return cls("profile", float(slope), tuple(map(float, x)), tuple(map(float, y)))

    @classmethod
    def random(cls, slope, vary="slope", distribution="normal", a=0.0, b=0.0, values=(), seed=0):
        """Random rays from each footfall: ``delta_k`` relative to the base plane (rad for
        ``vary="slope"``, m for ``"height"``), normal ``N(a, b^2)``, uniform on ``[a, b]``, or one
        of ``values``."""
        return cls("random", float(slope), vary=vary, distribution=distribution, a=float(a), b=float(b),
                   values=tuple(map(float, values)), seed=int(seed))

    # -- compiled form and views ---------------------------------------------------------
    def row(self):
        """The ``kernels.TERRAIN`` row."""
        kind = {"slope": SLOPE, "profile": PROFILE, "random": RANDOM}[self.kind]
        return TERRAIN.pack(kind=kind, vary=SLOPE_DRAWS if self.vary == "slope" else HEIGHT_DRAWS,
                            law={"normal": NORMAL, "uniform": UNIFORM, "list": LIST}[self.distribution],
                            a=self.a, b=self.b, seed=self.seed, x=np.asarray(self.x, float),
                            y=np.asarray(self.y, float), list=np.asarray(self.values, float))

    @property
    def kernel(self):
        """The ground's compiled kernel (``kernels.GROUND_KERNELS``), which the walk calls."""
        return GROUND_KERNELS[{"slope": SLOPE, "profile": PROFILE, "random": RANDOM}[self.kind]]

    @property
    def is_plane(self):
        return self.kind == "slope"

    def heights(self, x, step=0, foot=(0.0, 0.0)):
        """``(height, inclination)`` arrays of the ground at ``x`` (m along the base plane) in
        step ``step`` whose stance foot is at ``foot``: heights in m over the base plane,
        inclinations in rad relative to it."""
        xs = np.ascontiguousarray(np.atleast_1d(x), dtype=float)
        return _heights(self.row(), int(step), float(foot[0]), float(foot[1]), xs)

    def first_stance(self):
        """Where a walk starts (``sim.walk.walk_core``'s ``start``: ``(t, step, stance foot x, y,
        the ground's inclination under it, domain, held foot x, y, inclination)``): at the origin,
        on the ground there (a profile's height; the base plane for the other kinds, whose first
        ray starts at the first footfall), in the cycle's first domain."""
        start = np.zeros(9)
        if self.kind == "profile":
            height, incline = self.heights(0.0)
            start[3], start[4] = height[0], incline[0]
        return start

    def outline(self, x_from, x_to, footfalls=()):
        """``(N, 2)`` vertices of the ground from ``x_from`` to ``x_to`` (m along the base plane,
        heights over it), for drawing: a profile's own points; for random ground the walk's
        ``footfalls`` (``(x, y)`` of each, in order: the ground between two is straight), the
        base plane before the first and the next ray after the last."""
        if self.kind == "slope":
            return np.array([[x_from, 0.0], [x_to, 0.0]])
        if self.kind == "profile":
            xs = np.unique(np.clip(np.concatenate(([x_from, x_to], self.x)), x_from, x_to))
            return np.stack((xs, self.heights(xs)[0]), axis=1)
        feet = np.concatenate((np.zeros((1, 2)), np.asarray(footfalls, float).reshape(-1, 2)))

        def at(x):      # on the ray from the last footfall at or before x (the base plane before the first)
            k = int(np.searchsorted(feet[:, 0], x, side="right")) - 1
            return [x, 0.0] if k < 0 else [x, self.heights(x, k, feet[k])[0][0]]
        inside = feet[(feet[:, 0] > x_from) & (feet[:, 0] < x_to)]
        return np.vstack(([at(x_from)], inside, [at(x_to)]))

    def draws(self, count):
        """The random ground's first ``count`` values ``delta_k`` (rad or m, relative to the base plane)."""
        if self.kind != "random":
            raise TerrainError("only random terrain has draws")
        return _draws(self.row(), int(count))

    def describe(self):
        """One line for the command line and reports."""
        deg = math.degrees(self.slope)
        if self.kind == "slope":
            return f"plane at {deg:g} deg"
        if self.kind == "profile":
            return f"profile of {len(self.x)} points over a plane at {deg:g} deg"
        if self.vary == "slope":        # slopes shown whole (the base plane's plus the draw), in degrees
            unit, at, width = "deg", lambda v: math.degrees(self.slope + v), math.degrees
        else:                           # heights as offsets from the footfall
            unit, at, width = "m", float, float
        if self.distribution == "normal":
            law = f"normal, mean {at(self.a):g} {unit}, sd {width(self.b):g} {unit}"
        elif self.distribution == "uniform":
            law = f"uniform on [{at(self.a):g}, {at(self.b):g}] {unit}"
        else:
            law = f"one of {len(self.values)} values"
        return f"random {self.vary} from each footfall ({law}, seed {self.seed}) over a plane at {deg:g} deg"
