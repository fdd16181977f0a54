"""Metastability files: a walker, rough ground at several roughness values, Monte Carlo and the
Markov chain. A metastability file is TOML::

    name = "rimless-wheel-rough"
    description = "..."
    scenario = "rimless-wheel"        # built-in scenario or a TOML path (relative to this file)

    [set]                             # scenario keys set for the study
    "limits.profile" = "ideal"

    [terrain]                         # from each footfall a ray whose slope is drawn i.i.d.
    frame = "base"                    # the walker's angles from the base plane's normal, or "ground"
    vary = "slope"                    # or "height": a level ray at a drawn offset
    distribution = "normal"           # or "uniform"
    mean_deg = -8.0                   # the ground's mean slope between footfalls (default: the plane's)
    roughness_deg = [0.0, 3.0, 4.0, 5.0]   # the normal's standard deviation (uniform: half-width)

    [monte_carlo]
    walkers = 1000
    max_steps = 1000                  # the cap: walkers still walking are censored
    seed = 1
    confidence = 0.95

    [markov]
    samples = 41                      # terrain values per mesh point
    span = 6.0                        # a normal's values cover mean +- span sd
    radius = 0.25                     # mesh spacing, in spreads over a pilot walk
    max_points = 4000
    variance = 0.995                  # the pilot's principal directions that hold this much

Every key is checked when the file is read (``keys`` has what each means).
"""

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..scenarios import ScenarioError, load_scenario
from ..scenarios.schema import choice, integer, number, open_unit_interval, positive, text
from ..sim.options import MAX_STEPS
from ..terrain import Terrain, TerrainError
from ..toml_files import builtin_names as toml_names
from ..toml_files import beside, read_toml
from .keys import KEYS, TABLES

DEG = math.pi / 180
DISTRIBUTIONS = ("normal", "uniform")
FRAMES = ("base", "ground")
#: walker-steps one roughness may ask for at most (walkers x cap, mesh points x samples)
MAX_WALKER_STEPS = 10 ** 10
MAX_WALKERS = 10 ** 7


class MetastabilityError(ScenarioError):
    """A metastability file that cannot be run (one line, naming the key)."""


def builtin_names():
    return toml_names(resources.files(__package__))


@dataclass(frozen=True)
class MetastabilitySpec:
    name: str
    description: str
    scenario: str              # as written, resolved against the file's folder
    fixed: dict                # [set]: scenario keys
    frame: str                 # "base" | "ground"
    vary: str                  # "slope" | "height"
    distribution: str          # "normal" | "uniform"
    mean: float                # rad (absolute slope) or m (offset)
    roughness: tuple           # rad or m
    walkers: int
    max_steps: int
    seed: int
    confidence: float
    samples: int
    span: float
    radius: float
    max_points: int
    variance: float = 0.995

    @property
    def unit(self):
        """The roughness's unit at the edges: deg or m."""
        return "deg" if self.vary == "slope" else "m"

    def shown(self, value):
        """A roughness (or mean) in its unit at the edges."""
        return value / DEG if self.vary == "slope" else value

    @classmethod
    def monte_carlo_only(cls, scenario, fixed, roughness, frame="base", walkers=100, max_steps=200, seed=1,
                         name="rough"):
        """A study of one roughness (rad of slope, normal about the scenario's plane) by Monte
        Carlo alone: ``hybridgait tune``'s objective ``mfpt``. Raises ``MetastabilityError`` where
        the frame does not suit the scenario's guard."""
        base = load_scenario(scenario).with_overrides(fixed)
        _check_plane(base, scenario)
        _check_frame(base, frame, "slope")
        return cls(name=name, description="", scenario=scenario, fixed=dict(fixed), frame=frame, vary="slope",
                   distribution="normal", mean=base["terrain.slope_deg"] * DEG, roughness=(float(roughness),),
                   walkers=walkers, max_steps=max_steps, seed=seed, confidence=0.95, samples=1, span=6.0,
                   radius=1.0, max_points=1)

    def base(self):
        """The walker's scenario."""
        return load_scenario(self.scenario).with_overrides(self.fixed)

    def relative_mean(self, plane):
        """The draws' mean relative to the base plane at ``plane`` (rad)."""
        return self.mean - plane if self.vary == "slope" else self.mean

    def terrain(self, plane, roughness, seed):
        """The random ground of ``roughness`` over the base plane at ``plane``, seeded ``seed``."""
        mu = self.relative_mean(plane)
        if self.distribution == "normal":
            return Terrain.random(plane, self.vary, "normal", mu, roughness, seed=seed)
        return Terrain.random(plane, self.vary, "uniform", mu - roughness, mu + roughness, seed=seed)


def _check_plane(base, scenario):
    """Refuse a scenario whose ground is not a plane: the rough ground replaces a plane."""
    if base["terrain.kind"] != "slope":
        raise MetastabilityError(f"scenario {scenario}: its terrain.kind is {base['terrain.kind']!r}; the rough "
                                 "ground replaces a plane (terrain.kind = \"slope\")")


def _check_frame(base, frame, vary):
    """Refuse the base frame for a walker whose step ends at a switching surface."""
    if frame == "base" and vary == "slope" and base["gait.guard"] == "switch":
        raise MetastabilityError("terrain.frame = \"base\" with gait.guard = \"switch\": a step that ends at a stance "
                                 "angle, wherever the swing foot is, would strike the air over a ray going down and "
                                 "walk through one going up; measure from the ground (terrain.frame = \"ground\")")


def _fraction(key, value):
    v = number(key, value)
    if not 0 < v <= 1:
        raise MetastabilityError(f"{key}: must lie in (0, 1], got {v:g}")
    return v


def _only(table, name):
    unknown = set(table) - set(KEYS[name])
    if unknown:
        raise MetastabilityError(f"unknown key '{name + '.' if name else ''}{sorted(unknown)[0]}'; known: "
                                 f"{', '.join(KEYS[name])}")


def _table(data, name):
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise MetastabilityError(f"{name}: expected a table")
    _only(t, name)
    return t


def load_metastability(name_or_path, overrides=None):
    """A built-in metastability file (``builtin_names``) or one by path, checked; its scenario
    is loaded and checked too, with ``overrides`` ({scenario key: value}) over its ``[set]``."""
    data, source, path = read_toml(name_or_path, resources.files(__package__), "metastability file",
                                   MetastabilityError)
    _only({k: v for k, v in data.items() if k not in TABLES or not k}, "")
    name = text("name", data.get("name", Path(str(name_or_path)).stem))
    scenario = text("scenario", data.get("scenario", ""))
    scenario = beside(scenario, None if path is None else path.parent)
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise MetastabilityError("set: expected a table of scenario keys")
    fixed = {**fixed, **(overrides or {})}
    base = load_scenario(scenario).with_overrides(fixed)
    _check_plane(base, scenario)
    t = _table(data, "terrain")
    vary = choice(("slope", "height"))("terrain.vary", t.get("vary", "slope"))
    frame = choice(FRAMES)("terrain.frame", t.get("frame", "base"))
    _check_frame(base, frame, vary)
    unit, scale = ("deg", DEG) if vary == "slope" else ("m", 1.0)
    other = "m" if unit == "deg" else "deg"
    for key in (f"mean_{other}", f"roughness_{other}"):
        if key in t:
            raise MetastabilityError(f"terrain.{key} does not apply to vary = {vary}; it takes mean_{unit} and "
                                     f"roughness_{unit}")
    distribution = choice(DISTRIBUTIONS)("terrain.distribution", t.get("distribution", "normal"))
    plane = base["terrain.slope_deg"] * DEG
    mean = number(f"terrain.mean_{unit}", t[f"mean_{unit}"]) * scale if f"mean_{unit}" in t else \
        (plane if vary == "slope" else 0.0)
    if vary == "slope" and not abs(mean) < math.pi / 2:
        raise MetastabilityError(f"terrain.mean_deg must lie within (-90, 90), got {mean / DEG:g}")
    key = f"terrain.roughness_{unit}"
    values = t.get(f"roughness_{unit}")
    if not isinstance(values, list) or not values:
        raise MetastabilityError(f"{key}: required, a list of roughness values ({unit})")
    roughness = []
    for v in values:
        v = number(key, v)
        if v < 0:
            raise MetastabilityError(f"{key}: a roughness must not be negative, got {v:g}")
        roughness.append(v * scale)
    if len(set(roughness)) != len(roughness):
        raise MetastabilityError(f"{key}: a roughness value is given twice")
    mc, mk = _table(data, "monte_carlo"), _table(data, "markov")
    samples = integer(1, 100_001)("markov.samples", mk.get("samples", 41))
    if samples % 2 == 0:
        raise MetastabilityError(f"markov.samples must be odd (the mean is one of them), got {samples}")
    spec = MetastabilitySpec(
        name=name, description=str(data.get("description", "")), scenario=scenario, fixed=dict(fixed), frame=frame,
        vary=vary,
        distribution=distribution, mean=mean, roughness=tuple(roughness),
        walkers=integer(1, MAX_WALKERS)("monte_carlo.walkers", mc.get("walkers", 1000)),
        max_steps=integer(1, MAX_STEPS)("monte_carlo.max_steps", mc.get("max_steps", 1000)),
        seed=integer(0, 2 ** 52)("monte_carlo.seed", mc.get("seed", 1)),
        confidence=open_unit_interval("monte_carlo.confidence", mc.get("confidence", 0.95)),
        samples=samples, span=positive("markov.span", mk.get("span", 6.0)),
        radius=positive("markov.radius", mk.get("radius", 0.25)),
        max_points=integer(1, 1_000_000)("markov.max_points", mk.get("max_points", 4000)),
        variance=_fraction("markov.variance", mk.get("variance", 0.995)))
    for what, count in (("monte_carlo.walkers x monte_carlo.max_steps", spec.walkers * spec.max_steps),
                        ("markov.max_points x markov.samples", spec.max_points * spec.samples)):
        if count > MAX_WALKER_STEPS:
            raise MetastabilityError(f"{what} = {count:,} walker-steps per roughness, more than "
                                     f"{MAX_WALKER_STEPS:,}")
    for r in spec.roughness:        # every ground can be built (its slopes within +-90 deg)
        try:
            spec.terrain(plane, r, 0)
        except TerrainError as exc:
            raise MetastabilityError(f"terrain: {exc}") from None
    return spec
