"""Scenarios: a validated description of one walk, and how it becomes models and a controller.

The controller's model (the nominal robot of ``[robot]`` on the slope it assumes,
``controller.slope_deg``) and the plant (the same robot with ``[plant.scale]`` multipliers on
its parameters, on the true slope ``terrain.slope_deg``) are two instances of one model type;
the ground is its own object (``[terrain]``, ``hybridgait.terrain``).
"""

import copy
import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..control import CONTROLLERS, VirtualConstraints, impact_invariant
from ..model import ImpactChecks, InvalidParameter, PlanarBiped, load_robot_file
from ..sim import ActuatorLimits, Contact, SimulationOptions, StepGuard, WalkProblem
from ..sim.domains import Domain, Transition, check_cycle, check_torque_curves, controlled_rows, one_domain, reset_of
from ..terrain import Terrain, TerrainError
from ..toml_files import builtin_names as toml_names
from ..toml_files import read_toml
from .profiles import PROFILE_KEYS, profile_value
from .schema import SCHEMA, ScenarioError, validate

DEG = math.pi / 180.0
#: the keys of ``[terrain]`` that belong to one kind of ground
TERRAIN_KEYS = ("x_m", "height_m", "sigma_deg", "sigma_m", "low_deg", "high_deg", "low_m", "high_m", "values_deg",
                "values_m")
GROUND_TOLERANCE = 1e-9  # m: a foot this far below the surface counts as on it


def builtin_names():
    return toml_names(resources.files(__package__))


@dataclass(frozen=True)
class Setup:
    """Everything ``sim.walk`` needs, built from a scenario (radians, SI)."""

    problem: WalkProblem
    q0: np.ndarray
    dq0: np.ndarray
    phase: str
    steps: int
    domain: str | None = None     # the domain a swing starts in (None: the walk's default, ``sim.walk``)

    @property
    def plant(self):
        return self.problem.plant

    @property
    def controller(self):
        return self.problem.controller

    @property
    def options(self):
        return self.problem.options


def _robot_description(name, source):
    """The robot file named by ``robot.name``: a built-in robot, or a path (relative to the
    scenario file's folder when the scenario is a file)."""
    path = Path(name)
    if not path.is_absolute() and source and Path(source).is_file() and (Path(source).parent / path).is_file():
        name = str(Path(source).parent / path)
    try:
        return load_robot_file(name)
    except InvalidParameter as exc:
        raise ScenarioError(f"robot.name: {exc}") from None


class Scenario:
    def __init__(self, data, source="<memory>"):
        self.source = source
        self._robots, self._models, self._setups = {}, {}, {}
        self.data = validate(data, lambda name: self.robot_description(name).get("parameters", {}))

    def robot_description(self, name=None):
        name = self.data["robot"]["name"] if name is None else name
        if name not in self._robots:
            self._robots[name] = _robot_description(name, self.source)
        return self._robots[name]

    @property
    def name(self):
        return self.data[""]["name"]

    def __getitem__(self, dotted):
        section, _, key = dotted.rpartition(".")
        return self.data[section][key]

    def setting(self, dotted):
        """The value of ``section.key``, with ``"profile"`` resolved to the ``[limits]``
        profile's value for this scenario's robot (see ``profiles``)."""
        section, _, key = dotted.rpartition(".")
        value = self.data[section][key]
        if value != "profile":
            return value
        return profile_value(self.data["limits"]["profile"], section, key,
                             lambda: self._robot(self.data["controller"]["slope_deg"] * DEG, {}, False))

    def with_overrides(self, overrides):
        """A new scenario with ``{"section.key": value}`` replaced (``plant.scale.M_T`` too; an
        entry of a list as ``"outputs.alpha_deg[1][2]"``); none: this scenario itself."""
        if not overrides:
            return self
        raw = copy.deepcopy(self.data)
        for dotted, value in overrides.items():
            whole, index = split_key(dotted)
            section, _, key = whole.rpartition(".")
            if section not in SCHEMA:
                raise ScenarioError(f"unknown key {dotted!r}; keys are section.key, e.g. terrain.slope_deg")
            if index:
                target = raw[section].get(key)
                try:
                    for i in index[:-1]:
                        target = target[i]
                    target[index[-1]] = value
                except (IndexError, TypeError, KeyError):
                    raise ScenarioError(f"{dotted}: {whole} has no entry {''.join(f'[{i}]' for i in index)}") from None
            else:
                raw[section][key] = value
        nested = {}
        for section, values in raw.items():
            target = nested
            for part in filter(None, section.split(".")):
                target = target.setdefault(part, {})
            target.update({k: v for k, v in values.items() if v is not None})
        return Scenario(nested, self.source)

    def limits_label(self):
        """The limits a walk of this scenario runs under, as its output says: the profile, then
        each of its keys the scenario sets otherwise (``"ideal, contact.friction = 0.8"``)."""
        given = [f"{section}.{key} = {value}" for section, key in PROFILE_KEYS
                 if (value := self.data[section][key]) != "profile"]
        return ", ".join([self.data["limits"]["profile"], *given])

    # -- building ------------------------------------------------------------------------
    def _robot(self, slope, scale, reflected_inertia=None):
        """The robot of ``[robot]`` on ``slope`` with parameters multiplied by ``scale``, built once
        (a scenario does not change)."""
        key = (slope, tuple(sorted(scale.items())), reflected_inertia)
        if key not in self._models:
            self._models[key] = self._new_robot(slope, scale, reflected_inertia)
        return self._models[key]

    def _new_robot(self, slope, scale, reflected_inertia):
        r = self.data["robot"]
        params = {k: v for k, v in r.items() if k not in SCHEMA["robot"]}
        description = self.robot_description()
        defaults = description.get("parameters", {})
        for key, factor in scale.items():
            base = params.get(key, defaults[key])
            params[key] = base * factor
            if not math.isfinite(params[key]):
                raise ScenarioError(f"plant.scale.{key} = {factor:g}: robot.{key} = {base:g} times {factor:g} "
                                    "overflows (is not a finite number); give a smaller multiplier")
        try:
            if reflected_inertia is None:
                reflected_inertia = self.setting("robot.reflected_inertia")
            return PlanarBiped(description, params, r.get("g"), slope, reflected_inertia)
        except InvalidParameter as exc:
            given = ", ".join(f"robot.{k} = {v:g}" for k, v in params.items())
            raise ScenarioError(f"{exc}" + (f" (with {given})" if given else "")) from None

    def nominal_model(self):
        return self._robot(self.data["controller"]["slope_deg"] * DEG, {})

    def plant_model(self):
        return self._robot(self.data["terrain"]["slope_deg"] * DEG, self.data["plant.scale"])

    def terrain(self):
        """The ground of ``[terrain]``: each kind's keys, and no key of another kind."""
        t = self.data["terrain"]
        kind, slope = t["kind"], t["slope_deg"] * DEG
        unit = "deg" if t["vary"] == "slope" else "m"
        wanted = {"slope": (), "profile": ("x_m", "height_m"),
                  "random": {"normal": (f"sigma_{unit}",), "uniform": (f"low_{unit}", f"high_{unit}"),
                             "list": (f"values_{unit}",)}[t["distribution"]]}[kind]
        for key in TERRAIN_KEYS:
            if key in t and key not in wanted:
                raise ScenarioError(f"terrain.{key} does not apply to terrain.kind = {kind}"
                                    + (f", vary = {t['vary']}, distribution = {t['distribution']}"
                                       if kind == "random" else "") + (f"; it takes {', '.join(wanted)}"
                                                                       if wanted else ""))
        missing = [key for key in wanted if key not in t]
        if missing:
            raise ScenarioError(f"terrain.{missing[0]}: required for terrain.kind = {kind}")
        try:
            if kind == "slope":
                return Terrain.plane(slope)
            if kind == "profile":
                return Terrain.profile(slope, t["x_m"], t["height_m"])
            scale = DEG if unit == "deg" else 1.0
            base = slope if unit == "deg" else 0.0
            a, b, values = 0.0, 0.0, ()
            if t["distribution"] == "normal":
                b = t[f"sigma_{unit}"] * scale
            elif t["distribution"] == "uniform":
                a, b = t[f"low_{unit}"] * scale - base, t[f"high_{unit}"] * scale - base
            else:
                values = [v * scale - base for v in t[f"values_{unit}"]]
            return Terrain.random(slope, t["vary"], t["distribution"], a, b, values, t["seed"])
        except TerrainError as exc:
            raise ScenarioError(f"terrain: {exc}") from None

    @staticmethod
    def _torso_output(robot, H0):
        """The output that is the first body's (the torso's) angle alone."""
        bodies = [i for i, link in enumerate(robot.links) if link.group == "body"]
        rows = [k for k, row in enumerate(H0) if bodies and np.array_equal(row, np.eye(robot.n)[bodies[0]])]
        if not rows:
            raise ScenarioError("outputs.torso_ref_deg: no output of outputs.H0 is the torso's angle alone")
        return rows[0]

    def phase(self, robot):
        """The phase variable ``c`` of ``[outputs]`` (default: the robot file's)."""
        default = self.robot_description().get("outputs", {}).get("phase", np.eye(robot.n)[0])
        phase = np.array(self.data["outputs"].get("phase", default), dtype=float)
        if phase.size != robot.n:
            raise ScenarioError(f"outputs.phase: expected {robot.n} numbers, one per coordinate "
                                f"({', '.join(robot.coordinates)})")
        return phase

    def outputs(self, robot, changes=None, where="outputs"):
        """The virtual constraints of ``[outputs]`` (defaults ``H0`` and ``phase`` from the robot
        file); with ``changes`` (a later domain's ``outputs`` table, ``where``), those of that domain:
        ``[outputs]`` with its keys changed, impact invariance not applied (the domain is not entered
        at an impact)."""
        o = {**self.data["outputs"], **(changes or {})}
        if changes is not None:
            o["impact_invariant"] = False
        defaults = self.robot_description().get("outputs", {})
        n = robot.n
        H0 = np.array(o.get("H0", defaults.get("H0", np.zeros((0, n)))), dtype=float)
        if H0.size and (H0.ndim != 2 or H0.shape[1] != n):
            raise ScenarioError(f"outputs.H0: expected rows of {n} numbers, one per coordinate "
                                f"({', '.join(robot.coordinates)})")
        H0 = H0.reshape(-1, n)
        phase = self.phase(robot)
        p, kind = H0.shape[0], o["kind"]
        if kind == "constant":
            values = np.array(o.get("values_deg", [0.0] * p), dtype=float) * DEG
            if values.size != p:
                raise ScenarioError(f"{where}.values_deg: expected {p} values, one per output")
            if o["torso_ref_deg"] is not None:
                values[self._torso_output(robot, H0)] = o["torso_ref_deg"] * DEG
            return VirtualConstraints(H0, phase, "constant", values.reshape(-1, 1))
        key = "coefficients" if kind == "polynomial" else "alpha_deg"
        if key not in o:
            raise ScenarioError(f"{where}.{key}: required for {kind} outputs")
        a = np.array(o[key], dtype=float) * (1.0 if kind == "polynomial" else DEG)
        if a.shape[0] != p:
            raise ScenarioError(f"{where}.{key}: expected {p} rows, one per output")
        try:
            if kind == "polynomial":
                return VirtualConstraints(H0, phase, kind, a)
            for k in ("theta_plus_deg", "theta_minus_deg"):
                if k not in o:
                    raise ScenarioError(f"{where}.{k}: required for bezier outputs")
            vc = VirtualConstraints(H0, phase, kind, a, o["theta_plus_deg"] * DEG, o["theta_minus_deg"] * DEG)
            return impact_invariant(vc, robot) if o["impact_invariant"] else vc
        except ValueError as exc:
            raise ScenarioError(f"{where}: {exc}") from None

    def controller(self, nominal=None):
        c = self.data["controller"]
        nominal = nominal or self.nominal_model()
        cls = CONTROLLERS[c["kind"]]
        try:
            return cls(nominal, self.outputs(nominal), **{k: c[k] for k in cls.PARAMETERS})
        except (ValueError, InvalidParameter) as exc:
            if isinstance(exc, ScenarioError):
                raise
            raise ScenarioError(f"controller ({c['kind']}): {exc}") from None

    def guard(self, robot):
        g = self.data["gait"]
        if g["guard"] == "foot":
            return StepGuard.foot_contact(g["min_step_m"], robot.n, self.phase(robot))
        if not 0 < g["switch_deg"]:
            raise ScenarioError(f"gait.switch_deg: must be positive, got {g['switch_deg']:g}")
        return StepGuard.switch(g["switch_deg"] * DEG, self.phase(robot), g["min_step_m"])

    def options(self, trajectory=True):
        """The simulation options (``trajectory=False``: no sampled motion, whatever ``sample_dt``)."""
        s, i = self.data["simulation"], self.data["impact"]
        checks = ImpactChecks(positive_normal_impulse=i["check_normal_impulse"],
                              stance_foot_lifts=i["check_stance_foot_lifts"])
        return SimulationOptions(rtol=s["rtol"], atol=s["atol"], event_tol=s["event_tol"],
                                 max_step_time=s["max_step_time"], fall_hip_height=s["fall_hip_height"],
                                 sample_dt=s["sample_dt"] if trajectory else None, max_rk_steps=s["max_rk_steps"],
                                 method=s["method"],
                                 impact_checks=checks)

    def limits(self):
        """The actuators' limits of ``[actuator]`` (or of the ``[limits]`` profile)."""
        return ActuatorLimits(torque_limit=self.setting("actuator.torque_limit"),
                              saturate=self.setting("actuator.saturate"),
                              speed_limit=self.setting("actuator.speed_limit"))

    def contact(self):
        """The floor of ``[contact]`` (or of the ``[limits]`` profile)."""
        return Contact(friction=self.setting("contact.friction"), scuffing=self.setting("contact.scuffing"),
                       clearance=self.setting("contact.clearance_m"))

    def domains(self, robot, controller):
        """The step's cycle of domains: ``[[domain]]``'s, or the robot's one domain."""
        tables = self.data[""].get("domain")
        if not tables:
            return one_domain(robot)
        (single,) = one_domain(robot)
        cycle = []
        for k, t in enumerate(tables):
            last = k == len(tables) - 1
            following = tables[0] if last else tables[k + 1]
            exit = Transition(single.exit.name if last else f"{t['name']}_to_{following['name']}", t["exit"],
                              reset_of(t["exit"], t["holds"], following["holds"]), following["name"])
            unknown = sorted(set(t["gains"]) - set(controller.PARAMETERS))
            if unknown:
                raise ScenarioError(f"domain[{k}].gains: the {controller.kind} controller has no parameter "
                                    f"{unknown[0]!r}; its parameters: {', '.join(controller.PARAMETERS) or 'none'}")
            try:
                if t["gains"]:
                    controller.with_gains(**t["gains"])
            except (ValueError, InvalidParameter) as exc:
                raise ScenarioError(f"domain[{k}].gains: {exc}") from None
            outputs = self.outputs(controller.nominal, t["outputs"], f"domain[{k}].outputs") if t["outputs"] else None
            if outputs is not None and outputs.coefficients.shape != controller.outputs.coefficients.shape:
                raise ScenarioError(f"domain[{k}].outputs: {outputs.coefficients.shape[1]} coefficients an output, "
                                    f"[outputs] has {controller.outputs.coefficients.shape[1]}: a domain's outputs "
                                    "are of the same kind and degree")
            cycle.append(Domain(t["name"], single.contacts + tuple(t["holds"]), exit, t.get("exit_deg", 0.0) * DEG,
                                t["gains"], outputs, t.get("controlled"),
                                tuple((c["motor"], tuple(c["bezier_nm"])) for c in t["torque_curves"])))
        try:
            check_cycle(cycle, tuple(robot.contacts))
            for d in cycle:
                check_torque_curves(d, robot.m, controller.outputs if d.outputs is None else d.outputs)
                controlled_rows(d, controller.outputs.p, robot)
        except ValueError as exc:
            raise ScenarioError(f"[[domain]]: {exc}") from None
        return tuple(cycle)

    def controlled_outputs(self):
        """The outputs each domain of the step controls (``Domain.controlled``; None: all)."""
        controller = self.controller()
        return tuple(d.controlled for d in self.domains(controller.nominal, controller))

    def domain_outputs(self):
        """The virtual constraints in each domain of the step (the controller's where a domain has
        none of its own)."""
        controller = self.controller()
        return tuple(controller.outputs if d.outputs is None else d.outputs
                     for d in self.domains(controller.nominal, controller))

    def problem(self, trajectory=True):
        plant = self.plant_model()
        controller = self.controller()
        return WalkProblem(plant, controller, self.guard(plant), self.options(trajectory), self.limits(),
                           self.contact(), self.terrain(), self.domains(plant, controller))

    def initial_state(self, problem):
        """``(q0, dq0)`` of ``[initial]``: given, or on the zero-dynamics manifold at the step's
        end (``phase = "pre-impact"``) or start with phase rate ``zero_dynamics_dtheta``."""
        init, n = self.data["initial"], problem.n
        if "zero_dynamics_dtheta" in init:
            if "q_deg" in init or "dq" in init:
                raise ScenarioError("initial: give either q_deg and dq, or zero_dynamics_dtheta")
            outputs, guard = problem.controller.outputs, problem.guard
            if guard.kind != "switch" or outputs.p != n - 1:
                raise ScenarioError("initial.zero_dynamics_dtheta needs outputs that fix the configuration but "
                                    "for the phase and a switching guard (gait.guard = \"switch\")")
            theta = guard.value
            try:
                q, dq = outputs.zero_dynamics_state(theta, init["zero_dynamics_dtheta"])
            except ValueError as exc:
                raise ScenarioError(f"initial.zero_dynamics_dtheta: {exc}") from None
            if init["phase"] == "swing":
                result = problem.plant.impact(q, dq)
                q, dq = result[0], result[1]
            return q, dq
        for key in ("q_deg", "dq"):
            if key not in init:
                raise ScenarioError(f"missing required key 'initial.{key}' (or give initial.zero_dynamics_dtheta)")
        return self.start_state(problem, init["q_deg"], init["dq"])

    def start_state(self, problem, q_deg, dq):
        """``(q0, dq0)`` (radians, rad/s) of initial angles ``q_deg`` (degrees) and rates ``dq``,
        checked as ``[initial]``'s are: a sweep's offsets give a sample's start without a new
        scenario."""
        n = problem.n
        q_deg = SCHEMA["initial"]["q_deg"]("initial.q_deg", q_deg)
        dq = SCHEMA["initial"]["dq"]("initial.dq", dq)
        for key, value in (("q_deg", q_deg), ("dq", dq)):
            if len(value) != n:
                raise ScenarioError(f"initial.{key}: expected {n} values, one per coordinate "
                                    f"({', '.join(problem.plant.coordinates)})")
        return np.array(q_deg) * DEG, np.array(dq, dtype=float)

    def build(self, steps=None, check_start=True, trajectory=True):
        """The problem and the initial state, checked for consistency (``check_start``, see
        ``check_start``); ``trajectory=False``: a problem that samples no motion. Built once
        for each ``(check_start, trajectory)``: a command that checks its scenario first walks the
        problem it checked."""
        key = (check_start, trajectory)
        if key not in self._setups:
            problem = self.problem(trajectory)
            q0, dq0 = self.initial_state(problem)
            if check_start:
                self.check_start(problem, q0)
            self._setups[key] = Setup(problem=problem, q0=q0, dq0=dq0, phase=self.data["initial"]["phase"], steps=0,
                                      domain=self._initial_domain(problem))
        return dataclasses.replace(self._setups[key], steps=steps or self.data["simulation"]["steps"])

    def _initial_domain(self, problem):
        """``initial.domain``, checked: a domain of the cycle, for a walk that starts with a swing."""
        init = self.data["initial"]
        name = init.get("domain")
        if name is None:
            return None
        names = [d.name for d in problem.domains]
        if name not in names:
            raise ScenarioError(f"initial.domain: no domain {name!r}; the step's: {', '.join(names)}")
        if init["phase"] != "swing":
            raise ScenarioError("initial.domain: only for phase = \"swing\" (a pre-impact state enters the first "
                                "domain by the impact)")
        return name

    def check_start(self, problem, q0):
        """Refuse (``ScenarioError``) an initial configuration ``q0`` of ``problem`` whose swing
        foot starts the swing below the surface (for a pre-impact state: after the initial
        impact, but for a switching guard), or whose phase starts past the switching value.
        A switching guard (the paper's ``q1 = q1_ref``) impacts wherever the swing foot is, and
        its gaits do so at every step (the Fig. 2 gait with the swing foot a fraction of a
        millimetre above the surface, so that each swing starts as far below the line through
        the new stance foot): a pre-impact state on it is the guard's to accept, as the walk
        accepts every impact after it."""
        phase = self.data["initial"]["phase"]
        plant = problem.plant
        guard = problem.guard
        if not (phase == "pre-impact" and guard.kind == "switch"):
            start_q = plant.relabel @ q0 if phase == "pre-impact" else q0
            foot = plant.swing_foot_position(start_q)[1]
            if foot < -GROUND_TOLERANCE:
                where = "after the initial impact" if phase == "pre-impact" else "at the start of the swing"
                raise ScenarioError(f"initial.q_deg: the swing foot is {-foot * 1000:.2f} mm below the surface "
                                    f"{where} (initial.phase = {phase!r})")
        if phase == "swing" and guard.kind == "switch" and not guard.value_at(plant, q0) < 0:
            raise ScenarioError(f"initial.q_deg: the phase {math.degrees(guard.phase @ q0):g} deg is not below "
                                f"the switching angle gait.switch_deg = {self.data['gait']['switch_deg']:g}")


ENTRY = re.compile(r"^(?P<key>[^\[\]]+)(?P<index>(\[\d+\])*)$")


def split_key(key):
    """``"outputs.alpha_deg[1][2]"`` -> ``("outputs.alpha_deg", (1, 2))``; a plain key has no index."""
    m = ENTRY.match(key)
    if not m:
        raise ScenarioError(f"key {key!r}: expected section.key, or section.key[i][j] for an entry of a list")
    return m["key"], tuple(int(i) for i in re.findall(r"\d+", m["index"]))


def load_scenario(name_or_path):
    """A built-in scenario by name (see ``builtin_names``) or a TOML file by path."""
    data, source, _ = read_toml(name_or_path, resources.files(__package__), "scenario", ScenarioError)
    return Scenario(data, source)


def parse_override(text):
    """``"terrain.slope_deg=20"`` -> ``("terrain.slope_deg", 20.0)``; values are TOML literals."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set expects section.key=value, got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    return key.strip(), parsed
