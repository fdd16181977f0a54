"""Design files: a scenario (the first guess) plus a ``[design]`` section (what to achieve).

A design file is a scenario file (``scenarios.schema``) whose ``[outputs]`` are Bezier curves
(``kind = "bezier"``, ``alpha_deg``, ``theta_minus_deg``; ``alpha_0``, ``alpha_1`` and ``theta+``
are recomputed by impact invariance) and whose ``[initial]`` gives the phase rate at the
impact (``zero_dynamics_dtheta``): that gait is the first guess. A walker without actuators
(a passive gait, designed by collocation only) needs neither: its first guess is the first
step it walks from the scenario's initial state. ``[design]``::

    method = "collocation"    # the default (benchmarks/design.py), or "zero-dynamics"
    scheme = "radau"          # collocation: or "hermite-simpson"
    intervals = 20            # collocation: intervals of the step (even)
    guess = "file"            # collocation: or "standing" (at rest, no periodic motion)

    speed_mps = 0.75          # target average speed (and/or step_length_m; or neither)
    clearance_m = 0.1         # swing foot height at mid-step (and above the floor throughout)
    cost = "torque"           # or "transport"
    max_multiplier = 0.9      # bound on the hybrid zero dynamics' multiplier
    friction = 0.45           # the friction coefficient to design within (default: the floor's),
                              # less than the floor's to leave a margin for what the design ignores
    limits_margin = 0.05      # the share of the actuators' torque and joint-rate limits left free
    nodes = 41                # odd: phases sampled along the step (Chebyshev points)
    max_iterations = 300

The gait is designed for the controller's model (``[robot]`` on ``controller.slope_deg``, with
rotor inertia as the profile says), under the actuator limits and the floor of the scenario's
``[limits]`` profile (``[actuator]``, ``[contact]``); the step is at least the scenario's
``gait.min_step_m`` long. The designed scenario is the same file with
the designed outputs, switching angle and initial phase rate, and without ``[design]`` (a robot
file named relative to the design file is named by its absolute path). With ``[[domain]]``
tables (collocation only), each domain's outputs are designed, and written in its table.
"""

import copy
import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..model.robot_file import builtin_robots
from ..scenarios import Scenario, ScenarioError
from ..scenarios.schema import accepting, choice, integer, non_negative, open_unit_interval, positive
from ..toml_files import builtin_names as toml_names
from ..toml_files import read_toml
from .collocation import SCHEME_NAMES
from .problem import COSTS, GaitDesign, Targets

DEG = math.pi / 180.0


def _margin(key, value):
    v = non_negative(key, value)
    if not v < 1:
        raise ScenarioError(f"{key}: a share of the limits in [0, 1), got {v:g}")
    return v


margin = accepting("a number in [0, 1)", _margin)


def odd_integer(low, high):
    def check(key, value):
        v = integer(low, high)(key, value)
        if v % 2 == 0:
            raise ScenarioError(f"{key}: must be odd (mid-step is then a node), got {v}")
        return v
    return accepting(f"an odd integer in [{low}, {high}]", check)


def even_integer(low, high):
    def check(key, value):
        v = integer(low, high)(key, value)
        if v % 2:
            raise ScenarioError(f"{key}: must be even (the step's two halves meet at mid-step), got {v}")
        return v
    return accepting(f"an even integer in [{low}, {high}]", check)


METHODS = ("zero-dynamics", "collocation")
DESIGN_SCHEMA = {"speed_mps": positive, "step_length_m": positive, "clearance_m": non_negative,
                 "cost": choice(COSTS), "max_multiplier": open_unit_interval, "friction": positive,
                 "nodes": odd_integer(5, 401), "max_iterations": integer(1, 100_000), "method": choice(METHODS),
                 "scheme": choice(SCHEME_NAMES), "intervals": even_integer(2, 400), "limits_margin": margin,
                 "guess": choice(("file", "standing"))}
DESIGN_DEFAULTS = {"cost": "torque", "max_multiplier": 0.9, "nodes": 41, "max_iterations": 300,
                   "method": "collocation", "scheme": SCHEME_NAMES[0], "intervals": 20,
                   "guess": "file"}
#: what each [design] key means (the design file's reference page is generated from this)
DESIGN_HELP = {"speed_mps": "the target average speed, m/s (with step_length_m too, the step time is their ratio)",
               "step_length_m": "the target step length, m (with speed_mps, or alone)",
               "clearance_m": "the swing foot's height at mid-step, m (and above the floor throughout the step; "
                              "collocation through a domain that ends by a force: 4 s (1 - s) of it at the step's "
                              "phase s)",
               "cost": '"torque": the integral of squared torque per metre; "transport": the cost of transport',
               "max_multiplier": "the bound on the hybrid zero dynamics' multiplier (its stability margin)",
               "friction": "the friction coefficient to design within (default: the floor's); less than the "
                           "floor's leaves a margin for what the design ignores",
               "limits_margin": "the share of the actuators' torque and joint-rate limits that the design leaves "
                                "free (default 0): 0.05 designs within 95% of each, a margin for the walk's "
                                "transients (a gait designed at a limit crosses it when walked)",
               "nodes": "zero-dynamics: phases sampled along the step (Chebyshev-Lobatto points; odd, so mid-step "
                        "is one)",
               "max_iterations": "the solver's iterations at most (SLSQP's or IPOPT's)",
               "method": '"collocation" (the default): the full dynamics by direct collocation with IPOPT (also for '
                         'passive walkers); "zero-dynamics": the Bezier outputs by SLSQP on the hybrid zero dynamics',
               "scheme": 'collocation: "radau" (Legendre-Gauss-Radau, 4 points an interval) or "hermite-simpson"',
               "intervals": "collocation: the step's intervals (even: its halves meet at mid-step; with [[domain]], shared "
                            "equally by the pieces the exits and mid-step cut it into, rounded; mid-step cuts none where a domain ends "
                            "by a force)",
               "guess": 'collocation: "file" (the outputs above, their curve walked at a steady pace) or "standing" '
                        "(their configuration at mid-step at rest, no periodic motion: solved with free torques "
                        "first)"}


def builtin_names():
    return toml_names(resources.files(__package__))


@dataclass
class DesignSpec:
    raw: dict                  # the file's scenario part, as parsed
    scenario: Scenario         # the first guess
    settings: dict             # [design], defaults filled

    @property
    def name(self):
        return self.scenario.name

    def targets(self):
        s, sc = self.settings, self.scenario
        return Targets(speed=s.get("speed_mps"), step_length=s.get("step_length_m"), clearance=s.get("clearance_m"),
                       max_multiplier=s["max_multiplier"], min_step=sc.data["gait"]["min_step_m"], cost=s["cost"])

    def contact(self):
        """The scenario's floor, with ``design.friction`` when given (checked against the floor's)."""
        s, contact = self.settings, self.scenario.contact()
        if "friction" in s:
            floor = contact.friction if contact.friction is not None else math.inf
            if s["friction"] > floor:
                raise ScenarioError(f"design.friction = {s['friction']:g} exceeds the floor's {floor:g}: "
                                    "a gait designed for it would slip")
            contact = dataclasses.replace(contact, friction=s["friction"])
        return contact

    def limits(self):
        """The scenario's actuator limits, less ``design.limits_margin`` of each."""
        limits, keep = self.scenario.limits(), 1.0 - self.settings.get("limits_margin", 0.0)
        return dataclasses.replace(
            limits, torque_limit=None if limits.torque_limit is None else keep * limits.torque_limit,
            speed_limit=None if limits.speed_limit is None else keep * limits.speed_limit)

    def problem(self):
        """``(GaitDesign, x0)``: the zero-dynamics program and its first guess."""
        s, sc = self.settings, self.scenario
        model = sc.nominal_model()
        outputs = sc.controller(model).outputs
        design = GaitDesign(model, outputs.H0, outputs.phase, outputs.coefficients.shape[1] - 1, self.targets(),
                            self.limits(), self.contact(), s["nodes"])
        return design, design.pack(outputs.coefficients, outputs.theta_minus,
                                   sc.data["initial"]["zero_dynamics_dtheta"])

    def passive(self):
        """Whether the walker has no actuators (its gait is an initial state, not outputs)."""
        return self.scenario.nominal_model().m == 0

    def designed(self, result):
        """The scenario file's data for the designed gait of ``result`` (``solve.DesignResult``)."""
        data = copy.deepcopy(self.raw)
        robot = data.get("robot", {}).get("name")
        if robot and robot not in builtin_robots() and Path(self.scenario.source).is_file():
            beside = Path(self.scenario.source).parent / robot       # a robot file named relative to the spec
            if beside.is_file():
                data["robot"]["name"] = str(beside.resolve())
        if result.outputs is None:               # a passive gait: its pre-impact state
            c = result.collocation
            n = self.scenario.nominal_model().n
            data["initial"] = {"phase": "pre-impact", "q_deg": [math.degrees(v) for v in c.x[-1, :n]],
                               "dq": [float(v) for v in c.x[-1, n:]]}
            data["reading"] = (f"Written by `hybridgait design {self.name}` ({result.message}): a passive gait "
                               f"found by collocation, {c.speed:.4f} m/s, step length {c.step_length:.4f} m, "
                               f"step time {c.step_time:.6f} s. The walk starts at its impact.")
            return data
        if result.domain_outputs is not None:
            return self._designed_domains(data, result)
        o = result.outputs
        data.setdefault("outputs", {}).update(
            alpha_deg=[[math.degrees(v) for v in row] for row in o.coefficients], impact_invariant=True,
            theta_plus_deg=math.degrees(o.theta_plus), theta_minus_deg=math.degrees(o.theta_minus))
        data.setdefault("gait", {}).update(guard="switch", switch_deg=math.degrees(o.theta_minus))
        init = data.setdefault("initial", {})
        init.update(phase="pre-impact", zero_dynamics_dtheta=float(result.gait.dtheta_minus))
        g = result.gait
        data["reading"] = (f"Written by `hybridgait design {self.name}` from the first guess of that design file "
                           f"({result.message}): on the zero dynamics {g.speed:.4f} m/s, step length "
                           f"{g.step_length:.4f} m, step time {g.step_time:.4f} s, peak torque "
                           f"{np.abs(g.u).max():.2f} N m, hybrid zero dynamics' multiplier {g.multiplier:.4f}. "
                           "The [outputs], [gait] and [initial] values are the design's; the walk starts on "
                           "the gait, at the impact.")
        return data


    def _designed_domains(self, data, result):
        """``designed`` for a step of several domains: each domain's outputs (the first's in
        ``[outputs]``, joined at the impact and at each exit: ``collocation.design``), the walk
        starting at the collocation's pre-impact state."""
        def curve(o):
            return dict(alpha_deg=[[math.degrees(v) for v in row] for row in o.coefficients],
                        theta_plus_deg=math.degrees(o.theta_plus), theta_minus_deg=math.degrees(o.theta_minus))

        def torques(table, points):        # a domain's designed torque curves (the file's motors, in order)
            if points is None:
                return {}
            return {"torque_curves": [{"motor": t["motor"], "bezier_nm": [float(v) for v in row]}
                                      for t, row in zip(table["torque_curves"], points)]}

        first, *rest = result.domain_outputs
        data.setdefault("outputs", {}).update(curve(first), impact_invariant=False)
        designed = result.collocation.curves or (None,) * len(data["domain"])
        data["domain"] = [dict(table, **({"outputs": curve(o)} if o is not None else {}), **torques(table, points))
                          for table, o, points in zip(data["domain"], [None, *rest], designed)]
        theta_minus = result.domain_outputs[-1].theta_minus
        data.setdefault("gait", {}).update(guard="switch", switch_deg=math.degrees(theta_minus))
        c, n = result.collocation, self.scenario.nominal_model().n
        data["initial"] = {"phase": "pre-impact", "q_deg": [math.degrees(v) for v in c.x[-1, :n]],
                           "dq": [float(v) for v in c.x[-1, n:]]}
        data["reading"] = (f"Written by `hybridgait design {self.name}` from the first guess of that design file "
                           f"({result.message}): {len(result.domain_outputs)} domains, each with its own outputs, "
                           f"{c.speed:.4f} m/s, step length {c.step_length:.4f} m, step time {c.step_time:.4f} s, "
                           f"peak torque {np.abs(c.u).max():.2f} N m. The [outputs], [[domain]] outputs and torque "
                           "curves, [gait] and [initial] values are the design's; the walk starts at the collocation's "
                           "impact.")
        return data


def load_design(name_or_path, method=None):
    """A built-in design (``builtin_names``) or a design file by path, checked; ``method``
    (``METHODS``) for the file's ``design.method``."""
    data, source, _ = read_toml(name_or_path, resources.files(__package__), "design", ScenarioError)
    raw = {k: v for k, v in data.items() if k != "design"}
    given = data.get("design", {})
    if not isinstance(given, dict):
        raise ScenarioError("design: expected a [design] section")
    settings = dict(DESIGN_DEFAULTS)
    for key, value in given.items():
        if key not in DESIGN_SCHEMA:
            raise ScenarioError(f"unknown key 'design.{key}'; known keys: {', '.join(DESIGN_SCHEMA)}")
        settings[key] = DESIGN_SCHEMA[key](f"design.{key}", value)
    if method is not None:
        settings["method"] = DESIGN_SCHEMA["method"]("--method", method)
    if raw.get("domain") and settings["method"] != "collocation":
        raise ScenarioError("design: the zero-dynamics method designs one domain; a step of several ([[domain]]) "
                            "needs method = \"collocation\"")
    scenario = Scenario(raw, source)
    spec = DesignSpec(raw=raw, scenario=scenario, settings=settings)
    if spec.passive():
        if settings["method"] != "collocation":
            raise ScenarioError("design: a walker without actuators has a passive gait only: method = "
                                "\"collocation\" finds it (the zero dynamics need outputs to hold)")
        return spec
    o, init = scenario.data["outputs"], scenario.data["initial"]
    if o["kind"] != "bezier" or "alpha_deg" not in o or "theta_minus_deg" not in o:
        raise ScenarioError("design: the first guess needs [outputs] kind = \"bezier\" with alpha_deg and "
                            "theta_minus_deg")
    if "zero_dynamics_dtheta" not in init:
        raise ScenarioError("design: the first guess needs initial.zero_dynamics_dtheta (the phase rate at the impact)")
    if np.asarray(o["alpha_deg"]).shape[1] < 4:
        raise ScenarioError("design: outputs.alpha_deg needs at least 4 control points per output (degree 3; two "
                            "are fixed by impact invariance)")
    return spec
