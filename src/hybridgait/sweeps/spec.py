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
    key = "plant.slope_deg"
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
    x = "plant.slope_deg"              # panels, the first two other grid axes as x and y)
    y = "plant.scale.M_T"
    panel = "controller.kind"

    [basin]                            # optional: centre initial offsets on the settled gait
    center = "gait"
    settle_steps = 40

Keys are any scenario key (``plant.slope_deg``, ``plant.scale.M_T``, ``controller.kind``,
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
from itertools import product
from pathlib import Path

import numpy as np

from ..scenarios import Scenario, ScenarioError, load_scenario
from ..scenarios.schema import ROBOT_PARAMETER_SECTIONS, SCHEMA
from ..toml_files import builtin_names, read_toml

MAX_COORDINATES = 12   # offsets are offered for coordinates q1 .. q12 (a robot has 2n + bodies)
OFFSET_KEYS = {**{f"initial.offset.q{k + 1}_deg": ("q_deg", k) for k in range(MAX_COORDINATES)},
               **{f"initial.offset.dq{k + 1}": ("dq", k) for k in range(MAX_COORDINATES)}}
VECTOR_OFFSET_KEYS = {"initial.offset.q_deg": "q_deg", "initial.offset.dq": "dq"}

TOP_KEYS = {"name", "description", "scenario", "steps", "chunk_size", "set", "axis", "random",
            "convergence", "basin", "maps"}


class SweepError(ScenarioError):
    """A sweep file that cannot be run, with a message naming the key and the problem."""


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


def _grid_values(axis, where):
    if "values" in axis:
        values = list(axis["values"])
        if not values:
            raise SweepError(f"{where}: 'values' is empty")
        return values
    try:
        start, stop = float(axis["start"]), float(axis["stop"])
    except KeyError:
        raise SweepError(f"{where}: give values = [...], or start and stop with step or num") from None
    if "num" in axis:
        num = int(axis["num"])
    elif "step" in axis:
        step = float(axis["step"])
        if step <= 0:
            raise SweepError(f"{where}: step must be positive")
        num = int(math.floor((stop - start) / step + 1e-9)) + 1
        return [round(start + k * step, 12) for k in range(num)]
    else:
        raise SweepError(f"{where}: give step or num with start and stop")
    if num < 1:
        raise SweepError(f"{where}: num must be at least 1")
    return [round(v, 12) for v in np.linspace(start, stop, num).tolist()]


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
        """All random draws, shape (grid points * samples, random axes), from the seed alone."""
        if not self.random_axes:
            return None
        rng = np.random.default_rng(self.seed)
        n = len(self)
        cols = []
        for a in self.random_axes:
            if a.values is not None:
                cols.append([a.values[k] for k in rng.integers(0, len(a.values), n)])
            else:
                cols.append(rng.uniform(a.low, a.high, n).tolist())
        return list(zip(*cols))

    def samples(self):
        """``[(index, {key: value})]`` for every sample, in index order."""
        draws = self._draws()
        out = []
        grid = product(*(a.values for a in self.axes)) if self.axes else [()]
        i = 0
        for point in grid:
            for r in range(self.samples_per_point):
                values = dict(zip((a.key for a in self.axes), point))
                if draws is not None:
                    values.update(zip((a.key for a in self.random_axes), draws[i]))
                out.append((i, values))
                i += 1
        return out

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


def parse_sweep(data, source="<memory>", base_dir=None):
    """A ``SweepSpec`` from parsed TOML, every key checked."""
    unknown = set(data) - TOP_KEYS
    if unknown:
        raise SweepError(f"{source}: unknown key(s) {', '.join(sorted(unknown))}; known: {', '.join(sorted(TOP_KEYS))}")
    if "scenario" not in data:
        raise SweepError(f"{source}: missing 'scenario' (a built-in scenario name or a TOML file)")
    scen = str(data["scenario"])
    if base_dir is not None and not Path(scen).is_absolute() and (Path(base_dir) / scen).is_file():
        scen = str(Path(base_dir) / scen)
    scenario = load_scenario(scen)
    steps = data.get("steps", scenario.data["simulation"]["steps"])
    if not isinstance(steps, int) or steps < 1:
        raise SweepError(f"{source}: steps must be a positive integer")
    fixed = dict(data.get("set", {}))
    axes = []
    for k, a in enumerate(data.get("axis", [])):
        where = f"{source}: axis[{k}]"
        if "key" not in a:
            raise SweepError(f"{where}: missing key")
        axes.append(Axis(key=a["key"], values=_grid_values(a, f"{where} ({a['key']})")))
    rand = data.get("random", {})
    random_axes = []
    for k, a in enumerate(rand.get("axis", [])):
        where = f"{source}: random.axis[{k}]"
        if "key" not in a:
            raise SweepError(f"{where}: missing key")
        if "values" in a:
            random_axes.append(Axis(key=a["key"], values=list(a["values"])))
        elif "low" in a and "high" in a:
            random_axes.append(Axis(key=a["key"], low=float(a["low"]), high=float(a["high"])))
        else:
            raise SweepError(f"{where} ({a['key']}): give low and high, or values")
    samples = int(rand.get("samples", 1)) if random_axes else 1
    keys = [a.key for a in axes + random_axes]
    parameters = scenario.robot_description().get("parameters", {})
    for key in list(fixed) + keys:
        if not is_known_key(key, parameters):
            robot = f"robot.<p> or plant.scale.<p> for a parameter p of the robot ({', '.join(parameters) or 'none'}), "
            raise SweepError(f"{source}: unknown sweep key {key!r}; use a scenario key (section.key, "
                             f"e.g. plant.slope_deg), {robot}or an initial-state offset (initial.offset.q1_deg, "
                             f"initial.offset.dq1, ..., initial.offset.q_deg, initial.offset.dq)")
    _check_offsets(scenario, fixed, axes + random_axes, source)
    if len(set(keys)) != len(keys):
        raise SweepError(f"{source}: an axis key appears twice")
    conv = data.get("convergence", {})
    basin = data.get("basin")
    if basin is not None and basin.get("center", "gait") not in ("gait", "initial"):
        raise SweepError(f"{source}: basin.center must be 'gait' or 'initial'")
    spec = SweepSpec(
        name=str(data.get("name", Path(source).stem)), scenario=scenario, steps=steps, axes=axes,
        random_axes=random_axes, samples_per_point=samples, seed=int(rand.get("seed", 0)), fixed=fixed,
        tolerance=float(conv.get("tolerance", 1e-3)), window=int(conv.get("window", 3)),
        basin=dict(basin) if basin is not None else None, chunk_size=data.get("chunk_size"),
        description=str(data.get("description", "")), maps=dict(data.get("maps", {})))
    # Everything that changes a row goes into the hash (the base scenario's content, not its name).
    canonical = {"scenario": scenario.data, "steps": steps, "fixed": fixed,
                 "axes": [[a.key, a.values] for a in axes],
                 "random": [[a.key, a.values, a.low, a.high] for a in random_axes],
                 "samples": samples, "seed": spec.seed, "tolerance": spec.tolerance, "window": spec.window,
                 "basin": spec.basin}
    spec.text = json.dumps(canonical, sort_keys=True, default=str)
    if len(spec) == 0:
        raise SweepError(f"{source}: the sweep has no samples")
    return spec


def load_sweep(name_or_path, limits=None):
    """A built-in sweep by name (see ``builtin_sweeps``) or a sweep TOML file by path;
    ``limits`` (a profile of ``scenarios.profiles``) sets ``limits.profile`` for every sample
    and names the sweep ``<name>-<profile>`` (so that its table goes to its own folder)."""
    data, source, path = read_toml(name_or_path, resources.files(__package__), "sweep", SweepError)
    if limits is not None:
        data = {**data, "name": f"{data.get('name', Path(source).stem)}-{limits}",
                "set": {**data.get("set", {}), "limits.profile": limits}}
    return parse_sweep(data, source, None if path is None else path.parent)
