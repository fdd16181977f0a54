"""Scenario in, walk out: the one-call entry points of the library."""

import dataclasses

from .scenarios import Scenario, ScenarioError, load_scenario
from .sim import walk, walk_batch, walk_compiled

PATHS = {"compiled": walk_compiled, "reference": walk}


def _scenario(s):
    return s if isinstance(s, Scenario) else load_scenario(s)


def simulate(scenario, steps=None, trajectory=True, path="compiled"):
    """Simulate a scenario (a ``Scenario``, a built-in name or a TOML path).

    ``steps`` overrides ``simulation.steps``; ``trajectory=False`` skips the sampled motion.
    ``path="compiled"`` (default) runs the numba walk, ``"reference"`` the plain Python one
    that the tests hold it against. Returns a ``WalkResult`` whose ``to_dict()`` is the command
    line's JSON.
    """
    if path not in PATHS:
        raise ValueError(f"path must be one of {tuple(PATHS)}, got {path!r}")
    scenario = _scenario(scenario)
    setup = scenario.build(steps)
    options = setup.options if trajectory else dataclasses.replace(setup.options, sample_dt=None)
    return PATHS[path](setup.plant, setup.controller, setup.switch_angle, setup.q0, setup.dq0, setup.steps,
                       phase=setup.phase, options=options, name=scenario.name)


def simulate_batch(scenarios, steps=None, records=False, workers=None):
    """Walk many scenarios at once on the compiled path, in parallel across the cores.

    The scenarios may differ in anything that changes the robot, the controller's parameters,
    the gait or the initial state; they share the controller kind's number of internal states, the simulation options (tolerances, limits) and the number
    of steps (``steps``, default the first scenario's). Returns a ``sim.BatchResult``: one
    summary per walker, each identical to walking that scenario alone; per-step records only
    with ``records=True``.
    """
    scenarios = [_scenario(s) for s in scenarios]
    if not scenarios:
        raise ValueError("simulate_batch needs at least one scenario")
    setups = [s.build(steps) for s in scenarios]
    options = dataclasses.replace(setups[0].options, sample_dt=None)
    for scenario, setup in zip(scenarios, setups):
        if dataclasses.replace(setup.options, sample_dt=None) != options or setup.steps != setups[0].steps:
            raise ScenarioError(f"{scenario.name}: a batch shares [simulation] and [impact] settings and the "
                                "number of steps; this scenario differs from the first")
    walkers = [(s.plant, s.controller, s.q0, s.dq0, s.phase) for s in setups]
    return walk_batch(walkers, [s.switch_angle for s in setups], setups[0].steps, options, records, workers)
