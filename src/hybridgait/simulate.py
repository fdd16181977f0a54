"""Scenario in, walk out: the one-call entry point of the library."""

import dataclasses

from .scenarios import Scenario, load_scenario
from .sim import walk


def simulate(scenario, steps=None, trajectory=True):
    """Simulate a scenario (a ``Scenario``, a built-in name or a TOML path).

    ``steps`` overrides ``simulation.steps``; ``trajectory=False`` skips the sampled motion.
    Returns a ``WalkResult`` whose ``to_dict()`` is the command line's JSON.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    setup = scenario.build(steps)
    options = setup.options if trajectory else dataclasses.replace(setup.options, sample_dt=None)
    return walk(setup.plant, setup.controller, setup.switch_angle, setup.q0, setup.dq0, setup.steps,
                phase=setup.phase, options=options, name=scenario.name)
