"""The numbers hybridgait published before its core was rewritten stay as they are: every
built-in scenario of version 0.1 walks the same steps (step times and pre-impact states to 1e-9)
and its orbits keep their step times and multipliers. ``tests/data/published.json`` holds what
version 0.1 (commit d502d21) printed; nothing here is computed from the current code's output."""

import json
from pathlib import Path

import numpy as np
import pytest

import hybridgait as hg

PUBLISHED = json.loads((Path(__file__).parent / "data" / "published.json").read_text())


@pytest.mark.parametrize("name", sorted(PUBLISHED["walks"]))
def test_every_scenario_walks_as_published(name):
    before = PUBLISHED["walks"][name]
    now = hg.simulate(name, trajectory=False)
    assert now.outcome == before["outcome"]
    np.testing.assert_allclose(now.step_times(), before["step_times"], rtol=0, atol=1e-9)
    np.testing.assert_allclose([np.concatenate((s.pre_q, s.pre_dq)) for s in now.steps], before["pre_impact"],
                               rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", sorted(PUBLISHED["orbits"]))
def test_every_published_orbit_is_unchanged(name):
    before = PUBLISHED["orbits"][name]
    orbit = hg.analysis.find_orbit(name)
    assert orbit.step_time == pytest.approx(before["step_time"], abs=1e-9)
    # multipliers from central differences are accurate to about 1e-7 (``multiplier_accuracy``)
    np.testing.assert_allclose(sorted(abs(orbit.multipliers), reverse=True), before["multipliers"], rtol=0, atol=1e-6)
