"""Tuning files: a base scenario, the keys to tune with their ranges, the objective, CMA-ES.

A tuning file is TOML::

    name = "grizzle-pid-realistic"
    description = "..."
    scenario = "grizzle2001"          # built-in scenario or a TOML path (relative to this file)
    steps = 20                        # steps per walker

    [set]                             # fixed overrides of every walker
    "controller.kind" = "geometric-pid"
    "limits.profile" = "realistic"

    [objective]                       # the range of unknown true slopes walked (terrain.slope_deg)
    kind = "slope_range"
    start = -10.0
    stop = 10.0
    step = 1.0
    # or: the steps before a fall on rough ground (the slope between footfalls normal about the
    # scenario's plane, sd roughness_deg), by Monte Carlo: kind = "mfpt", roughness_deg = 4.0,
    # frame = "ground", walkers = 100, max_steps = 200, seed = 1
    # or: the basin's size, kind = "basin": the fraction of a grid (or draws) of initial-state
    # offsets around the candidate's own settled gait that converge to a gait, the offsets
    # written as a sweep file's tables under [objective] ([[objective.axis]] of initial.offset.*
    # keys, [objective.basin], [objective.convergence]); or kind = "parameter_errors": the
    # fraction of random errors of the true robot's parameters that walk every step
    # ([objective.random] samples and seed, [[objective.random.axis]] of plant.* keys)

    [[parameter]]                     # a scenario key tuned within [low, high]
    key = "controller.kp"
    low = 50.0
    high = 5000.0
    scale = "log"                     # or "linear" (default)
    [[parameter]]                     # an entry of a list key: a Bezier control point, say
    key = "outputs.alpha_deg[1][2]"   # row 1, column 2 (from 0)
    low = 0.0
    high = 20.0

    [cma]                             # CMA-ES (Hansen's pycma) in the parameters scaled to [0, 1]
    population = 8
    generations = 12
    sigma = 0.2                       # initial step, in those scaled units
    seed = 1

The search starts at the base scenario's own values of the tuned keys (after ``[set]``): that
is the baseline the result is compared with. Every key is checked when the file is read.
"""

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..scenarios import ScenarioError, load_scenario
from ..scenarios.scenario import split_key as scenario_split_key
from ..scenarios.schema import choice, integer, number, positive, text
from ..sim.options import MAX_STEPS
from ..toml_files import builtin_names as toml_names
from ..toml_files import beside, read_toml
from .keys import KEYS, TABLES

OBJECTIVES = ("slope_range", "mfpt", "basin", "parameter_errors")
#: the objective's keys of each kind (``kind`` is every kind's); those of basin and
#: parameter_errors are a sweep file's tables (``sweeps.keys``), under [objective]
OBJECTIVE_KEYS = {"slope_range": ("start", "stop", "step"),
                  "mfpt": ("roughness_deg", "frame", "walkers", "max_steps", "seed"),
                  "basin": ("axis", "random", "basin", "convergence"),
                  "parameter_errors": ("axis", "random")}
SCALES = ("linear", "log")
MAX_WALKERS = 100_000         # per generation: population x grid points


class TuneError(ScenarioError):
    """A tuning file that cannot be run (one line, naming the key)."""


def builtin_names():
    return toml_names(resources.files(__package__))


@dataclass(frozen=True)
class Parameter:
    key: str
    low: float
    high: float
    scale: str = "linear"

    def value(self, u):
        """The key's value at ``u`` in [0, 1]."""
        if self.scale == "log":
            return float(math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))

    def unit(self, value):
        """``u`` in [0, 1] of ``value``."""
        if self.scale == "log":
            return (math.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (value - self.low) / (self.high - self.low)


@dataclass(frozen=True)
class TuneSpec:
    name: str
    description: str
    scenario: str              # as written, resolved against the file's folder
    steps: int
    fixed: dict
    slopes: tuple
    parameters: tuple
    population: int
    generations: int
    sigma: float
    seed: int
    objective: str = "slope_range"
    rough: dict = None         # objective "mfpt": roughness (rad), frame, walkers, max_steps, seed
    sweep: object = None       # objectives "basin", "parameter_errors": the walkers, a SweepSpec

    def rough_ground(self, params):
        """Objective ``mfpt``: the Monte Carlo study of the candidate ``params``."""
        from ..metastability.spec import MetastabilitySpec

        return MetastabilitySpec.monte_carlo_only(self.scenario, {**self.fixed, **params}, **self.rough)

    @property
    def candidate_walkers(self):
        """The walkers that judge one candidate."""
        if self.objective == "slope_range":
            return len(self.slopes)
        return self.rough["walkers"] if self.objective == "mfpt" else len(self.sweep)

    def walkers(self, params):
        """Objectives ``basin`` and ``parameter_errors``: the sweep that judges the candidate
        ``params``, its base scenario the candidate's."""
        return dataclasses.replace(self.sweep, scenario=self.apply(self.base(), params), fixed={})

    def digest(self):
        """What a checkpoint must match to be resumed: the search (all but its name, description
        and generation count) and the base scenario's content, not only its name."""
        d = {k: v for k, v in self.__dict__.items() if k not in ("name", "description", "generations")}
        d["parameters"] = [p.__dict__ for p in self.parameters]
        d["sweep"] = None if self.sweep is None else self.sweep.text
        d["base"] = self.base().data
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def base(self):
        return load_scenario(self.scenario).with_overrides(self.fixed)

    def apply(self, scenario, params):
        """``scenario`` with the tuned keys set to ``params`` ({key: value}; entries of list keys too)."""
        return scenario.with_overrides(params)

    def baseline(self):
        """The base scenario's values of the tuned keys."""
        base = self.base()
        values = {}
        for p in self.parameters:
            dotted, index = split_key(p.key)
            value = _value(base, dotted)
            try:
                for i in index:
                    value = value[i]
            except (IndexError, TypeError):
                raise TuneError(f"parameter {p.key}: the base scenario's {dotted} has no entry "
                                f"{''.join(f'[{i}]' for i in index)}") from None
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TuneError(f"parameter {p.key}: the base scenario has no number there to start from "
                                f"(it has {value!r})")
            values[p.key] = float(value)
        return values

    def with_generations(self, generations):
        return TuneSpec(**{**self.__dict__, "generations": generations})


def split_key(key):
    """``scenario.split_key``, its refusal a ``TuneError`` naming the parameter."""
    try:
        return scenario_split_key(key)
    except ScenarioError:
        raise TuneError(f"parameter key {key!r}: expected section.key, or section.key[i][j] for an entry") from None


def _value(scenario, dotted):
    section, _, key = dotted.rpartition(".")
    return scenario.data.get(section, {}).get(key)


def _grid(o):
    for key in ("start", "stop", "step"):
        if key not in o:
            raise TuneError(f"objective.{key}: required (the grid of true slopes, deg)")
    start, stop, step = (number(f"objective.{k}", o[k]) for k in ("start", "stop", "step"))
    step = positive("objective.step", step)
    if stop < start:
        raise TuneError(f"objective.stop ({stop:g}) is below objective.start ({start:g})")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return tuple(float(v) for v in np.round(start + step * np.arange(count), 10))


def _only(table, name, where=None):
    """Refuse a key of ``table`` that ``KEYS[name]`` lacks, naming it (a key not read has no effect)."""
    unknown = set(table) - set(KEYS[name])
    if unknown:
        raise TuneError(f"unknown key '{where or name}.{sorted(unknown)[0]}'; known: {', '.join(KEYS[name])}")


def load_tune(name_or_path):
    """A built-in tuning file (``builtin_names``) or one by path, checked."""
    data, source, path = read_toml(name_or_path, resources.files(__package__), "tuning file", TuneError)
    known = {*KEYS[""], *(table for table in TABLES if table)}
    for key in data:
        if key not in known:
            raise TuneError(f"unknown key {key!r}; known: {', '.join(sorted(known))}")
    name = text("name", data.get("name", Path(str(name_or_path)).stem))
    scenario = text("scenario", data.get("scenario", ""))
    scenario = beside(scenario, None if path is None else path.parent)
    steps = integer(1, MAX_STEPS)("steps", data.get("steps", 20))
    fixed = data.get("set", {})
    if not isinstance(fixed, dict):
        raise TuneError("set: expected a table of scenario keys")
    o = data.get("objective", {})
    kind = choice(OBJECTIVES)("objective.kind", o.get("kind", "slope_range"))
    _only(o, "objective")
    for keys in OBJECTIVE_KEYS.values():
        for key in keys:
            if key in o and key not in OBJECTIVE_KEYS[kind]:
                raise TuneError(f"objective.{key} does not apply to kind = {kind}; it takes "
                                f"{', '.join(OBJECTIVE_KEYS[kind])}")
    slopes = _grid(o) if kind == "slope_range" else ()
    rough = None
    if kind == "mfpt":
        if "roughness_deg" not in o:
            raise TuneError("objective.roughness_deg: required (the slope's standard deviation between footfalls)")
        rough = dict(roughness=positive("objective.roughness_deg", o["roughness_deg"]) * math.pi / 180,
                     frame=choice(("base", "ground"))("objective.frame", o.get("frame", "base")),
                     walkers=integer(1, 100_000)("objective.walkers", o.get("walkers", 100)),
                     max_steps=integer(1, MAX_STEPS)("objective.max_steps", o.get("max_steps", 200)),
                     seed=integer(0, 2 ** 52)("objective.seed", o.get("seed", 1)))
    params = []
    for k, p in enumerate(data.get("parameter", [])):
        where = f"parameter[{k}]"
        _only(p, "parameter", where)
        key = text(f"{where}.key", p.get("key"))
        low, high = number(f"{where}.low", p.get("low")), number(f"{where}.high", p.get("high"))
        scale = choice(SCALES)(f"{where}.scale", p.get("scale", "linear"))
        if not low < high:
            raise TuneError(f"{where}: low ({low:g}) must be below high ({high:g})")
        if scale == "log" and low <= 0:
            raise TuneError(f"{where}: a log scale needs low > 0, got {low:g}")
        params.append(Parameter(key, low, high, scale))
    if not params:
        raise TuneError("no [[parameter]] to tune")
    if len({p.key for p in params}) != len(params):
        raise TuneError("a key is tuned twice")
    c = data.get("cma", {})
    _only(c, "cma")
    spec = TuneSpec(name=name, description=str(data.get("description", "")), scenario=scenario, steps=steps,
                    fixed=dict(fixed), slopes=slopes, parameters=tuple(params),
                    population=integer(2, 1000)("cma.population", c.get("population", 8)),
                    generations=integer(1, 10_000)("cma.generations", c.get("generations", 12)),
                    sigma=positive("cma.sigma", c.get("sigma", 0.2)), seed=integer(0)("cma.seed", c.get("seed", 1)),
                    objective=kind, rough=rough,
                    sweep=_sweep(kind, o, scenario, fixed, steps) if kind in ("basin", "parameter_errors") else None)
    walkers = spec.candidate_walkers
    if spec.population * walkers > MAX_WALKERS:
        raise TuneError(f"{spec.population} candidates x {walkers} {'slopes' if kind == 'slope_range' else 'walkers'} "
                        f"= {spec.population * walkers} walkers per generation, more than {MAX_WALKERS}")
    _check(spec)
    if kind == "mfpt":
        from ..metastability.spec import MetastabilityError

        try:
            spec.rough_ground(spec.baseline())
        except MetastabilityError as exc:
            raise TuneError(f"objective: {exc}") from None
    return spec


def _sweep(kind, o, scenario, fixed, steps):
    """The walkers of objective ``basin`` or ``parameter_errors``: a sweep of the base scenario
    made of the sweep tables under [objective], checked as a sweep file is (its messages name
    them ``objective: axis[0] ...``); a basin's axes are initial-state offsets, parameter errors
    the true robot's (``plant.*``)."""
    from ..sweeps.spec import OFFSET_KEYS, VECTOR_OFFSET_KEYS, SweepError, parse_sweep

    data = {"scenario": scenario, "set": fixed, "steps": steps, **{k: o[k] for k in OBJECTIVE_KEYS[kind] if k in o}}
    if kind == "basin":
        data.setdefault("basin", {})
    try:
        sweep = parse_sweep(data, "objective", max_walkers=MAX_WALKERS)
    except SweepError as exc:
        raise TuneError(str(exc)) from None
    if not sweep.keys:
        raise TuneError(f"objective: kind = {kind} walks the walkers of [[objective.axis]] or of [objective.random] "
                        "with [[objective.random.axis]]; it has none")
    for key in sweep.keys:
        if kind == "basin" and key not in OFFSET_KEYS and key not in VECTOR_OFFSET_KEYS:
            raise TuneError(f"objective: a basin's axes are initial-state offsets (initial.offset.q1_deg, "
                            f"initial.offset.dq1, ...), not {key}")
        if kind == "parameter_errors" and not key.startswith("plant."):
            raise TuneError(f"objective: parameter errors are errors of the true robot (plant.scale.<p>, the plant's "
                            f"keys, which the controller does not know), not {key}")
    return sweep


def _check(spec):
    """Every key applies to the base scenario, at both ends of its range and at the baseline."""
    base = spec.base()
    for p in spec.parameters:
        dotted, index = split_key(p.key)
        if not index:
            base.with_overrides({p.key: p.low})      # an unknown key is refused here, by name
    baseline = spec.baseline()
    for p in spec.parameters:
        if not p.low <= baseline[p.key] <= p.high:
            raise TuneError(f"the base scenario's {p.key} = {baseline[p.key]:g} lies outside [{p.low:g}, {p.high:g}]: "
                            "the search starts there")
        at = {"terrain.slope_deg": spec.slopes[0]} if spec.slopes else {}
        ends = [spec.apply(base, {**baseline, p.key: value}).with_overrides(at).build(trajectory=False)
                for value in (p.low, p.high)]
        if np.array_equal(ends[0].problem.data, ends[1].problem.data) and \
                np.array_equal(np.concatenate((ends[0].q0, ends[0].dq0)), np.concatenate((ends[1].q0, ends[1].dq0))):
            raise TuneError(f"parameter {p.key}: the walk is the same at its low and at its high value, so tuning it "
                            f"would change nothing{_why_inert(base, p.key)}")


def _why_inert(base, key):
    dotted, index = split_key(key)
    if dotted == "outputs.alpha_deg" and len(index) == 2 and index[1] in (0, 1) and base["outputs.impact_invariant"]:
        return (" (impact invariance sets the first two control points of each output, columns 0 and 1, from the "
                "last two: tune a later column, or set outputs.impact_invariant = false)")
    return ""
