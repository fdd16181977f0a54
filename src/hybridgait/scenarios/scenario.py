"""Scenarios: a validated description of one walk, and how it becomes models and a controller.

The controller's model (the nominal robot of ``[robot]`` on the slope it assumes,
``controller.slope_deg``) and the plant (the same robot with ``[plant.scale]`` multipliers on
its parameters, on the true slope ``plant.slope_deg``) are two instances of one model type.
"""

import copy
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..control import FiniteTimePFL, GeometricPID, paper_outputs
from ..model import ImpactChecks, InvalidParameter, ThreeLinkBiped
from ..sim import SimulationOptions
from .schema import SCHEMA, ScenarioError, validate

DEG = math.pi / 180.0
GROUND_TOLERANCE = 1e-9  # m: a foot this far below the surface counts as on it


def builtin_names():
    return sorted(p.name[:-5] for p in resources.files(__package__).iterdir() if p.name.endswith(".toml"))


@dataclass(frozen=True)
class Setup:
    """Everything ``sim.walk`` needs, built from a scenario (radians, SI)."""

    plant: ThreeLinkBiped
    controller: object
    switch_angle: float
    q0: np.ndarray
    dq0: np.ndarray
    phase: str
    steps: int
    options: SimulationOptions


class Scenario:
    def __init__(self, data, source="<memory>"):
        self.data = validate(data)
        self.source = source

    @property
    def name(self):
        return self.data[""]["name"]

    def __getitem__(self, dotted):
        section, _, key = dotted.rpartition(".")
        return self.data[section][key]

    def with_overrides(self, overrides):
        """A new scenario with ``{"section.key": value}`` replaced (``plant.scale.M_T`` too)."""
        raw = copy.deepcopy(self.data)
        for dotted, value in overrides.items():
            section, _, key = dotted.rpartition(".")
            if section not in SCHEMA or key not in SCHEMA[section]:
                raise ScenarioError(f"unknown key {dotted!r}; keys are section.key, e.g. plant.slope_deg")
            raw[section][key] = value
        nested = {}
        for section, values in raw.items():
            target = nested
            for part in filter(None, section.split(".")):
                target = target.setdefault(part, {})
            target.update({k: v for k, v in values.items() if v is not None})
        return Scenario(nested, self.source)

    # -- building ------------------------------------------------------------------------
    def nominal_model(self):
        return self._robot(self.data["controller"]["slope_deg"] * DEG, {})

    def plant_model(self):
        return self._robot(self.data["plant"]["slope_deg"] * DEG, self.data["plant.scale"])

    def _robot(self, slope, scale):
        robot = dict(self.data["robot"])
        for key, factor in scale.items():
            robot[key] *= factor
        try:
            return ThreeLinkBiped(slope=slope, **robot)
        except InvalidParameter as exc:
            raise ScenarioError(str(exc)) from None

    def controller(self):
        c = self.data["controller"]
        nominal = self.nominal_model()
        outputs = paper_outputs(c["torso_ref_deg"] * DEG)
        limits = dict(torque_limit=c["torque_limit"], saturate=c["saturate"])
        if c["kind"] == "finite-time":
            if not 0 < c["alpha"] < 1:
                raise ScenarioError(f"controller.alpha: must lie in (0, 1), got {c['alpha']:g}")
            return FiniteTimePFL(nominal, outputs, alpha=c["alpha"], epsilon=c["epsilon"], **limits)
        ki = c["ki"] if c["kind"] == "geometric-pid" else 0.0
        return GeometricPID(nominal, outputs, kp=c["kp"], kd=c["kd"], ki=ki, metric=c["metric"],
                            integral_at_impact=c["integral_at_impact"], **limits)

    def options(self):
        s, i = self.data["simulation"], self.data["impact"]
        checks = ImpactChecks(positive_normal_impulse=i["check_normal_impulse"], friction=i["friction"],
                              stance_foot_lifts=i["check_stance_foot_lifts"])
        return SimulationOptions(rtol=s["rtol"], atol=s["atol"], event_tol=s["event_tol"],
                                 max_step_time=s["max_step_time"], fall_hip_height=s["fall_hip_height"],
                                 sample_dt=s["sample_dt"], max_rk_steps=s["max_rk_steps"],
                                 impact_checks=checks)

    def build(self, steps=None):
        """The plant, controller, gait and initial state, checked for consistency."""
        plant = self.plant_model()
        init = self.data["initial"]
        q0 = np.array(init["q_deg"]) * DEG
        dq0 = np.array(init["dq"], dtype=float)
        switch = self.data["gait"]["switch_deg"] * DEG
        if not 0 < switch:
            raise ScenarioError(f"gait.switch_deg: must be positive, got {self.data['gait']['switch_deg']:g}")
        phase = init["phase"]
        start_q = plant.relabel @ q0 if phase == "pre-impact" else q0
        foot = plant.swing_foot_position(start_q)[1]
        if foot < -GROUND_TOLERANCE:
            where = "after the initial impact" if phase == "pre-impact" else "at the start of the swing"
            raise ScenarioError(f"initial.q_deg: the swing foot is {-foot * 1000:.2f} mm below the surface "
                                f"{where} (initial.phase = {phase!r})")
        if phase == "swing" and not q0[0] < switch:
            raise ScenarioError(f"initial.q_deg: q1 = {init['q_deg'][0]:g} deg is not below the switching "
                                f"angle gait.switch_deg = {self.data['gait']['switch_deg']:g}")
        return Setup(plant=plant, controller=self.controller(), switch_angle=switch, q0=q0, dq0=dq0,
                     phase=phase, steps=steps or self.data["simulation"]["steps"], options=self.options())


def load_scenario(name_or_path):
    """A built-in scenario by name (see ``builtin_names``) or a TOML file by path."""
    name_or_path = str(name_or_path)
    if name_or_path in builtin_names():
        text = resources.files(__package__).joinpath(name_or_path + ".toml").read_text()
        source = f"built-in:{name_or_path}"
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise ScenarioError(f"no built-in scenario or file named {name_or_path!r}; "
                                f"built-in: {', '.join(builtin_names())}")
        text, source = path.read_text(), str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML ({exc})") from None
    return Scenario(data, source)


def parse_override(text):
    """``"plant.slope_deg=20"`` -> ``("plant.slope_deg", 20.0)``; values are TOML literals."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set expects section.key=value, got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    return key.strip(), parsed
