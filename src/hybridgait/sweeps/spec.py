"""Sweep specifications: a base scenario, axes over scenario keys, and the samples they make.

A sweep file is TOML::

    name = "uphill-torso-mass"
    scenario = "paper-fig4"            # built-in scenario or a TOML path (relative to this file)
    steps = 30                         # steps per walker
    chunk_size = 32                    # optional: samples per task (default: chosen from the size)

    [set]                              # fixed overrides applied to every sample
    "controller.slope_deg" = 25.0

    [[axis]]                           # grid axes: their Cartesian product, first axis slowest
    key = "controller.kind"
    values = ["geometric-pid", "geometric-pd", "finite-time"]
    [[axis]]
    key = "terrain.slope_deg"
    start = 0.0
    stop = 45.0
    step = 0.5                         # or num = 91 (both ends included)

    [random]                           # optional: seeded random samples (per grid point)
    samples = 200
    seed = 1
    [[random.axis]]
    key = "plant.scale.m"
    low = 0.5
    high = 1.5                         # uniform; or values = [...] for a uniform choice

    [convergence]                      # "converged to the gait": see evaluate.classify
    tolerance = 1e-3
    window = 3

    [maps]                             # optional: the pictures' axes (default: controller.kind
    x = "terrain.slope_deg"              # panels, the first two other grid axes as x and y)
    y = "plant.scale.M_T"
    panel = "controller.kind"

    [basin]                            # optional: centre initial offsets on the settled gait
    center = "gait"
    settle_steps = 40

Keys are any scenario key (``terrain.slope_deg``, ``plant.scale.M_T``, ``controller.kind``,
``controller.kp``, ``controller.torso_ref_deg``, ...) plus the initial-state offsets of
``OFFSET_KEYS``, which are added to the base scenario's ``initial.q_deg`` / ``initial.dq``
(the sweep layer applies them; the scenario schema is unchanged).

Sample ``i`` is a pure function of the file: the grid point ``i // samples`` and random
draw ``i % samples``, the draws made once from ``numpy.random.default_rng(seed)``. So the
samples, and hence the table, do not depend on how (or on how many workers) they are run.
"""

import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..scenarios import Scenario, ScenarioError, load_scenario
from ..scenarios import schema
from ..scenarios.schema import ROBOT_PARAMETER_SECTIONS, SCHEMA
from ..toml_files import beside, builtin_names, read_toml
from ..sim.options import MAX_STEPS
from .budget import MAX_WALKERS, too_big
from .keys import KEYS, TABLES

MAX_COORDINATES = 12   # offsets are offered for coordinates q1 .. q12 (a robot has 2n + bodies)
OFFSET_KEYS = {**{f"initial.offset.q{k + 1}_deg": ("q_deg", k) for k in range(MAX_COORDINATES)},
               **{f"initial.offset.dq{k + 1}": ("dq", k) for k in range(MAX_COORDINATES)}}
VECTOR_OFFSET_KEYS = {"initial.offset.q_deg": "q_deg", "initial.offset.dq": "dq"}

TOP_KEYS = {*KEYS[""], *(table for table in TABLES if table and "." not in table)}


#: scenario keys that a sweep sets itself: in [set] or an axis they would have no effect
SWEEP_OWNED = {"simulation.steps": "give the sweep's own 'steps'",
               "simulation.sample_dt": "a sweep records no trajectories",
               "name": "the scenario's name does not change a walk",
               "description": "the scenario's description does not change a walk",
               "reading": "the scenario's reading does not change a walk"}
#: scenario keys that a basin sweep centred on the gait replaces by the settled gait's state
GAIT_CENTRE_KEYS = ("initial.phase", "initial.q_deg", "initial.dq", "initial.zero_dynamics_dtheta")


class SweepError(ScenarioError):
    """A sweep file that cannot be run, with a message naming the key and the problem."""


def _rule(check):
    """A check of the scenario schema (``check(where, value)``) that raises ``SweepError``."""
    def checked(where, value):
        try:
            return check(where, value)
        except ScenarioError as exc:
            raise SweepError(str(exc)) from None
    return checked


_number, _positive, _text = _rule(schema.number), _rule(schema.positive), _rule(schema.text)


def _integer(low, high=None):
    return _rule(schema.integer(low, high))


def is_known_key(key, robot_parameters=()):
    """A scenario key, an initial-state offset, or (in ``[robot]`` and ``[plant.scale]``) one of
    ``robot_parameters``, the base scenario's robot's parameters."""
    if key in OFFSET_KEYS or key in VECTOR_OFFSET_KEYS:
        return True
    section, _, name = key.rpartition(".")
    if section in ROBOT_PARAMETER_SECTIONS and name in robot_parameters:
        return True
    return section in SCHEMA and name in SCHEMA[section]


def builtin_sweeps():
    return builtin_names(resources.files(__package__))


def _table(value, where):
    """A TOML table (``{}`` when absent), its type checked."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise SweepError(f"{where}: expected a table ([{where.rpartition(': ')[2]}]), got {value!r}")
    return value


def _tables(value, where):
    """An array of tables (``[[axis]]``), its type checked."""
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise SweepError(f"{where}: expected an array of tables ([[{where.rpartition(': ')[2]}]]), got {value!r}")
    return value


def _only(table, known, where):
    """Refuse the keys of ``table`` outside ``known``: a key that is not read has no effect."""
    unknown = set(table) - set(known)
    if unknown:
        names = ", ".join(k if k.isprintable() else repr(k) for k in sorted(unknown))
        raise SweepError(f"{where}: unknown key(s) {names}; known: {', '.join(sorted(known))}")


def _one_of(table, groups, where):
    """Exactly one of the alternative key ``groups`` (tuples) is given, and it completely."""
    given = [g for g in groups if any(k in table for k in g)]
    want = " or ".join(", ".join(g) for g in groups)
    if len(given) != 1 or not all(k in table for k in given[0]):
        raise SweepError(f"{where}: give {want}" + (f" (not both: {'; '.join(', '.join(g) for g in given)})"
                                                   if len(given) > 1 else ""))
    return given[0]


def _values(table, where):
    values = table["values"]
    if not isinstance(values, list) or not values:
        raise SweepError(f"{where}: values must be a non-empty list, got {values!r}")
    return values


def _grid_count(axis, where):
    """The number of values of a grid axis, counted before they are made (an axis too long to
    hold is refused by its length alone)."""
    _only(axis, KEYS["axis"], where)
    if _one_of(axis, [("values",), ("start", "stop")], where) == ("values",):
        return len(_values(axis, where))
    start, stop = _number(f"{where}.start", axis["start"]), _number(f"{where}.stop", axis["stop"])
    if _one_of(axis, [("step",), ("num",)], where) == ("num",):
        num = _integer(1)(f"{where}.num", axis["num"])
        if num > 1 and start == stop:
            raise SweepError(f"{where}: start equals stop, so num must be 1")
        return num
    step = _positive(f"{where}.step", axis["step"])
    if stop < start:
        raise SweepError(f"{where}: stop ({stop:g}) is below start ({start:g})")
    count = (stop - start) / step + 1e-9
    if not math.isfinite(count) or count >= 2 ** 62:
        raise SweepError(f"{where}: step {step:g} makes too many values")
    return int(math.floor(count)) + 1


def _grid_values(axis, count):
    if "values" in axis:
        return list(axis["values"])
    start, stop = float(axis["start"]), float(axis["stop"])
    if "num" in axis:
        return [round(v, 12) for v in np.linspace(start, stop, count).tolist()]
    return [round(start + k * float(axis["step"]), 12) for k in range(count)]


def _random_axis(axis, where):
    _only(axis, KEYS["random.axis"], where)
    key = _key(axis, where)
    if _one_of(axis, [("values",), ("low", "high")], where) == ("values",):
        return Axis(key=key, values=_values(axis, where))
    low, high = _number(f"{where}.low", axis["low"]), _number(f"{where}.high", axis["high"])
    if not low < high:
        raise SweepError(f"{where}: low ({low:g}) must be below high ({high:g})")
    return Axis(key=key, low=low, high=high)


def _key(axis, where):
    if "key" not in axis:
        raise SweepError(f"{where}: missing key")
    return _text(f"{where}.key", axis["key"])


@dataclass
class Axis:
    key: str
    values: list = None          # grid values, or random choices
    low: float = None            # random uniform bounds
    high: float = None

    @property
    def random(self):
        return self.values is None


@dataclass
class SweepSpec:
    name: str
    scenario: Scenario
    steps: int
    axes: list                          # grid axes
    random_axes: list = field(default_factory=list)
    samples_per_point: int = 1
    seed: int = 0
    fixed: dict = field(default_factory=dict)
    tolerance: float = 1e-3
    window: int = 3
    basin: dict | None = None
    chunk_size: int | None = None
    description: str = ""
    maps: dict = field(default_factory=dict)   # {"x", "y", "panel"}: the axes of the pictures
    text: str = ""                      # the canonical form hashed into ``spec_hash``
    _drawn: list = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------------------------
    @property
    def keys(self):
        return [a.key for a in self.axes] + [a.key for a in self.random_axes]

    @property
    def grid_size(self):
        return math.prod(len(a.values) for a in self.axes)

    def __len__(self):
        return self.grid_size * self.samples_per_point

    @property
    def spec_hash(self):
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]

    def _draws(self):
        """The random draws, from the seed alone: one array per random axis over all samples (a
        uniform axis's values, a choice axis's indices into its values); made once."""
        if self._drawn is None:
            rng = np.random.default_rng(self.seed)
            n = len(self)
            self._drawn = [rng.integers(0, len(a.values), n) if a.values is not None else rng.uniform(a.low, a.high, n)
                           for a in self.random_axes]
        return self._drawn

    def sample_values(self, indices):
        """``[{key: value}]`` of the samples ``indices``, made on demand (a sweep's samples are
        never all held at once): sample ``i`` is grid point ``i // samples_per_point`` (the
        axes' Cartesian product, the first axis slowest) and random draw ``i``."""
        indices = np.asarray(indices, np.int64)
        shape = [len(a.values) for a in self.axes]
        coords = np.unravel_index(indices // self.samples_per_point, shape) if self.axes else []
        draws = self._draws()
        out = []
        for k, i in enumerate(indices.tolist()):
            values = {a.key: a.values[int(c[k])] for a, c in zip(self.axes, coords)}
            for a, d in zip(self.random_axes, draws):
                values[a.key] = a.values[int(d[i])] if a.values is not None else float(d[i])
            out.append(values)
        return out

    def samples(self):
        """``[(index, {key: value})]`` for every sample, in index order (all at once: for small
        sweeps and tests; the runner asks ``sample_values`` for a chunk at a time)."""
        return list(enumerate(self.sample_values(range(len(self)))))

    def map_axes(self):
        """``(x, y, panel)`` keys of the pictures (``panel`` may be None)."""
        grid = [a.key for a in self.axes]
        panel = self.maps.get("panel", "controller.kind" if "controller.kind" in grid else None)
        rest = [k for k in grid + [a.key for a in self.random_axes] if k != panel]
        x = self.maps.get("x", rest[0] if rest else None)
        y = self.maps.get("y", next((k for k in rest if k != x), None))
        return x, y, panel

    def summary(self):
        axes = ", ".join(f"{a.key} ({len(a.values)})" for a in self.axes)
        if self.random_axes:
            axes += (" x " if axes else "") + f"{self.samples_per_point} random draws of " + \
                ", ".join(a.key for a in self.random_axes) + f" (seed {self.seed})"
        return f"{self.name}: {len(self)} walkers of {self.steps} steps from {self.scenario.name}; {axes}"


def _check_offsets(scenario, fixed, axes, source):
    """Initial-state offsets must name coordinates the base scenario's robot has (vector
    offsets: one number per coordinate)."""
    offsets = [k for k in list(fixed) + [a.key for a in axes] if k in OFFSET_KEYS or k in VECTOR_OFFSET_KEYS]
    if not offsets:
        return
    robot = scenario.plant_model()
    n, names = robot.n, ", ".join(robot.coordinates)
    for key in offsets:
        if key in OFFSET_KEYS and OFFSET_KEYS[key][1] >= n:
            raise SweepError(f"{source}: {key}: robot {robot.name!r} has {n} coordinates ({names})")
    vectors = [(k, v) for k, v in fixed.items() if k in VECTOR_OFFSET_KEYS]
    vectors += [(a.key, v) for a in axes if a.key in VECTOR_OFFSET_KEYS and a.values for v in a.values]
    for key, value in vectors:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise SweepError(f"{source}: {key}: expected {n} numbers, one per coordinate ({names}), got {value!r}")


def _name(value, source):
    name = _text(f"{source}: name", value)
    if name in ("", ".", "..") or any(c in name for c in "/\\\0"):
        raise SweepError(f"{source}: name: {name!r} cannot name a folder (out/<name>); give one without / or \\")
    return name


def _scenario(value, source, base_dir):
    name = beside(_text(f"{source}: scenario", value), base_dir)
    try:
        return load_scenario(name)
    except ScenarioError as exc:
        raise SweepError(f"{source}: scenario: {exc}") from None


def _with(scenario, overrides, where):
    """``scenario`` with scenario-key ``overrides``, checked by the scenario's own schema."""
    try:
        return scenario.with_overrides(overrides)
    except ScenarioError as exc:
        raise SweepError(f"{where}: {exc}") from None


def _check_values(base, key, values, where):
    """Every value ``key`` takes must be one the scenario accepts (offsets: numbers). Numbers
    are checked finite one by one, then against the scenario at the smallest and largest of
    each type, so a long axis costs two checks."""
    if key in OFFSET_KEYS or key in VECTOR_OFFSET_KEYS:
        rule = _number if key in OFFSET_KEYS else _rule(schema.vector(schema.number))
        for v in values:
            rule(f"{where}: {key}", v)
        return
    numbers = {}
    for v in values:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            _number(f"{where}: {key}", v)
            numbers.setdefault(type(v), []).append(v)
    ends = [f(vs) for vs in numbers.values() for f in (min, max)]
    for v in ends + [v for v in values if type(v) not in numbers]:
        _with(base, {key: v}, where)
    seen = set()
    for v in values:
        token = json.dumps(v, sort_keys=True, default=str)
        if token in seen:
            raise SweepError(f"{where}: {key} = {v!r} appears twice (a walker would be computed twice)")
        seen.add(token)


def _check_keys(fixed, keys, basin, parameters, source):
    """Every key of [set] and the axes is one a sample uses and no other part of the sweep sets."""
    for key in list(fixed) + keys:
        if not is_known_key(key, parameters):
            robot = f"robot.<p> or plant.scale.<p> for a parameter p of the robot ({', '.join(parameters) or 'none'}), "
            raise SweepError(f"{source}: unknown sweep key {key!r}; use a scenario key (section.key, "
                             f"e.g. terrain.slope_deg), {robot}or an initial-state offset (initial.offset.q1_deg, "
                             f"initial.offset.dq1, ..., initial.offset.q_deg, initial.offset.dq)")
        if key in SWEEP_OWNED:
            raise SweepError(f"{source}: {key} would have no effect in a sweep: {SWEEP_OWNED[key]}")
        if basin is not None and basin.get("center", "gait") == "gait" and key in GAIT_CENTRE_KEYS:
            raise SweepError(f"{source}: {key} would have no effect: a basin sweep with center = 'gait' starts "
                             f"every walker from the settled gait (use initial.offset.* keys, or center = 'initial')")
    if len(set(keys)) != len(keys):
        raise SweepError(f"{source}: an axis key appears twice")
    both = sorted(set(fixed) & set(keys))
    if both:
        raise SweepError(f"{source}: {', '.join(both)} is in [set] and is an axis: the [set] value would have no effect")


def _convergence(data, steps, source):
    conv = _table(data.get("convergence"), f"{source}: convergence")
    _only(conv, KEYS["convergence"], f"{source}: convergence")
    tolerance = _positive(f"{source}: convergence.tolerance", conv.get("tolerance", 1e-3))
    window = _integer(2)(f"{source}: convergence.window", conv.get("window", 3))
    if "window" in conv and window > steps:
        raise SweepError(f"{source}: convergence.window: {window} steps is longer than the walk ({steps} steps)")
    return tolerance, window


def _basin(data, source):
    if "basin" not in data:
        return None
    basin = _table(data["basin"], f"{source}: basin")
    _only(basin, KEYS["basin"], f"{source}: basin")
    center = _rule(schema.choice(("gait", "initial")))(f"{source}: basin.center", basin.get("center", "gait"))
    if "settle_steps" in basin:
        _integer(1)(f"{source}: basin.settle_steps", basin["settle_steps"])
        if center != "gait":
            raise SweepError(f"{source}: basin.settle_steps would have no effect with center = 'initial'")
    if "early_exit" in basin:
        _rule(schema.boolean)(f"{source}: basin.early_exit", basin["early_exit"])
    return dict(basin)


def _check_early_exit(basin, keys, source):
    """Early exit walks every sample with the one gait's contraction ball: only initial-state
    offsets may vary."""
    if not (basin or {}).get("early_exit"):
        return
    other = [k for k in keys if k not in OFFSET_KEYS and k not in VECTOR_OFFSET_KEYS]
    if other:
        raise SweepError(f"{source}: basin.early_exit: every axis must be an initial-state offset (the contraction "
                         f"ball belongs to one gait of one problem), but {', '.join(other)} varies")


def _check_maps(spec, source):
    """[maps] names axes of the sweep, the panel a grid axis, all three different."""
    _only(spec.maps, KEYS["maps"], f"{source}: maps")
    grid = [a.key for a in spec.axes]
    for role, key in spec.maps.items():
        _text(f"{source}: maps.{role}", key)
        if key not in spec.keys or (role == "panel" and key not in grid):
            what = "a grid axis ([[axis]])" if role == "panel" else "an axis"
            raise SweepError(f"{source}: maps.{role}: {key!r} is not {what} of the sweep "
                             f"({', '.join(grid if role == 'panel' else spec.keys) or 'none'})")
    drawn = [k for k in spec.map_axes() if k is not None]
    if len(set(drawn)) != len(drawn):
        raise SweepError(f"{source}: maps: x, y and panel must be different axes (panel defaults to "
                         f"controller.kind when it is an axis); got x, y, panel = {', '.join(map(str, spec.map_axes()))}")


def parse_sweep(data, source="<memory>", base_dir=None, max_walkers=MAX_WALKERS):
    """A ``SweepSpec`` from parsed TOML, every key checked: a key or value that could not run,
    or would have no effect, is refused with a ``SweepError`` naming it. A sweep of more than
    ``max_walkers`` walkers (None: no limit), or one too big for this machine's memory, is
    refused from its size alone, before its axes' values or samples exist."""
    _only(data, TOP_KEYS, source)
    if "scenario" not in data:
        raise SweepError(f"{source}: missing 'scenario' (a built-in scenario name or a TOML file)")
    scenario = _scenario(data["scenario"], source, base_dir)
    name = _name(data.get("name", Path(source).stem), source)
    description = _text(f"{source}: description", data.get("description", ""))
    steps = _integer(1, MAX_STEPS)(f"{source}: steps", data.get("steps", scenario.data["simulation"]["steps"]))
    chunk_size = _integer(1)(f"{source}: chunk_size", data["chunk_size"]) if "chunk_size" in data else None
    fixed = dict(_table(data.get("set"), f"{source}: set"))
    grid = _tables(data.get("axis"), f"{source}: axis")
    wheres = [f"{source}: axis[{k}]" for k in range(len(grid))]
    keys = [_key(a, w) for a, w in zip(grid, wheres)]
    counts = [_grid_count(a, f"{w} ({key})") for a, w, key in zip(grid, wheres, keys)]
    rand = _table(data.get("random"), f"{source}: random")
    _only(rand, {*KEYS["random"], "axis"}, f"{source}: random")
    random_axes = [_random_axis(a, f"{source}: random.axis[{k}]")
                   for k, a in enumerate(_tables(rand.get("axis"), f"{source}: random.axis"))]
    if rand and not random_axes:
        raise SweepError(f"{source}: [random] has no [[random.axis]]: its samples and seed would have no effect")
    samples = _integer(1)(f"{source}: random.samples", rand.get("samples", 1))
    seed = _integer(0)(f"{source}: random.seed", rand.get("seed", 0))
    problem = too_big(math.prod(counts) * samples, max_walkers, len(random_axes))
    if problem:
        raise SweepError(f"{source}: {problem}")
    axes = [Axis(key=key, values=_grid_values(a, n)) for a, key, n in zip(grid, keys, counts)]
    basin = _basin(data, source)
    parameters = scenario.robot_description().get("parameters", {})
    _check_keys(fixed, keys + [a.key for a in random_axes], basin, parameters, source)
    _check_early_exit(basin, keys + [a.key for a in random_axes], source)
    plain = {k: v for k, v in fixed.items() if k not in OFFSET_KEYS and k not in VECTOR_OFFSET_KEYS}
    base = _with(scenario, plain, f"{source}: set")
    for key, value in fixed.items():
        _check_values(base, key, [value], f"{source}: set")
    for a, where in zip(axes, wheres):
        _check_values(base, a.key, a.values, f"{where} ({a.key})")
    for k, a in enumerate(random_axes):
        _check_values(base, a.key, a.values if a.values is not None else [a.low, a.high],
                      f"{source}: random.axis[{k}] ({a.key})")
    _check_offsets(scenario, fixed, axes + random_axes, source)
    tolerance, window = _convergence(data, steps, source)
    spec = SweepSpec(
        name=name, scenario=scenario, steps=steps, axes=axes, random_axes=random_axes, samples_per_point=samples,
        seed=seed, fixed=fixed, tolerance=tolerance, window=window, basin=basin, chunk_size=chunk_size,
        description=description, maps=dict(_table(data.get("maps"), f"{source}: maps")))
    _check_maps(spec, source)
    # Everything that changes a row goes into the hash (the base scenario's content, not its name).
    canonical = {"scenario": scenario.data, "steps": steps, "fixed": fixed,
                 "axes": [[a.key, a.values] for a in axes],
                 "random": [[a.key, a.values, a.low, a.high] for a in random_axes],
                 "samples": samples, "seed": spec.seed, "tolerance": spec.tolerance, "window": spec.window,
                 "basin": spec.basin}
    spec.text = json.dumps(canonical, sort_keys=True, default=str)
    return spec


def load_sweep(name_or_path, limits=None, max_walkers=MAX_WALKERS):
    """A built-in sweep by name (see ``builtin_sweeps``) or a sweep TOML file by path;
    ``limits`` (a profile of ``scenarios.profiles``) sets ``limits.profile`` for every sample
    and names the sweep ``<name>-<profile>`` (so that its table goes to its own folder);
    ``max_walkers`` as in ``parse_sweep``."""
    data, source, path = read_toml(name_or_path, resources.files(__package__), "sweep", SweepError)
    if limits is not None:
        data = {**data, "name": f"{data.get('name', Path(source).stem)}-{limits}",
                "set": {**_table(data.get("set"), f"{source}: set"), "limits.profile": limits}}
    return parse_sweep(data, source, None if path is None else path.parent, max_walkers)
