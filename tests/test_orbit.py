"""The orbit of the Grizzle 2001 baseline (and of the passive compass gait): the fixed point of
the return map is the gait a long simulation settles on, and the command line reports it."""

import json
import subprocess
import sys

import numpy as np
import pytest

from hybridgait import simulate
from hybridgait.analysis import find_orbit


@pytest.fixture(scope="module")
def orbit():
    return find_orbit("grizzle2001")


def test_orbit_step_time_matches_a_long_simulation(orbit):
    walk = simulate("grizzle2001", steps=40, trajectory=False)
    assert orbit.converged, orbit.message
    assert orbit.step_time == pytest.approx(walk.step_times()[-1], rel=1e-7)
    np.testing.assert_allclose(orbit.pre_dq, walk.steps[-1].pre_dq, atol=1e-6)


def test_orbit_is_stable_with_one_slow_multiplier(orbit):
    mu = np.sort(np.abs(orbit.multipliers))[::-1]
    assert orbit.stable and 0.3 < mu[0] < 0.9
    # finite-time control kills the output directions within one step
    assert np.all(mu[1:] < 1e-4)
    # the slow multiplier is close to that of the hybrid zero dynamics
    assert abs(mu[0] - orbit.hzd.multiplier) < 0.02
    assert orbit.multiplier_accuracy < 1e-5


def test_orbit_json_shape():
    p = subprocess.run([sys.executable, "-m", "hybridgait", "orbit", "grizzle2001", "--json", "--warmup", "30"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["scenario"] == "grizzle2001" and d["stable"] is True
    assert set(d) >= {"step_time", "pre_impact", "multipliers", "stable", "hzd", "statics"}
    assert len(d["pre_impact"]["q"]) == 3 and len(d["multipliers"]) == 5
    assert set(d["multipliers"][0]) == {"re", "im", "abs"}
    assert set(d["hzd"]) == {"pre_impact_dtheta", "step_time", "multiplier"}
    assert d["statics"]["lambda_max_deg"] > 0
    # the zero dynamics' own gait is near the full one's
    assert d["hzd"]["step_time"] == pytest.approx(d["step_time"], rel=0.05)


def test_compass_gait_orbit_is_the_passive_gait():
    """A robot with no outputs and a foot-contact guard: the fixed point is the gait a long
    passive walk settles on, both legs on the surface at the impact; no hybrid zero dynamics
    (nothing is controlled) and no static-balance bound (that is the three-link walker's)."""
    r = find_orbit("compass-gait")
    assert r.converged, r.message
    walk = simulate("compass-gait", steps=60, trajectory=False)
    assert walk.walked
    assert r.step_time == pytest.approx(walk.step_times()[-1], rel=1e-7)
    np.testing.assert_allclose(r.pre_dq, walk.steps[-1].pre_dq, atol=1e-6)
    np.testing.assert_allclose(r.pre_q, walk.steps[-1].pre_q, atol=1e-7)
    assert r.pre_q[0] == pytest.approx(-r.pre_q[1], abs=1e-9)    # legs symmetric about the normal
    assert len(r.multipliers) == 3 and r.stable                  # 2 x 2 states less the section
    assert r.multiplier_accuracy < 1e-5
    assert r.hzd is None and r.lambda_max is None
    d = r.to_dict()
    assert d["hzd"] is None and d["statics"] is None and d["output_error"]["q_e"] == []


def test_compass_gait_orbit_json():
    p = subprocess.run([sys.executable, "-m", "hybridgait", "orbit", "compass-gait", "--json"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["scenario"] == "compass-gait" and d["stable"] is True
    assert len(d["pre_impact"]["q"]) == 2 and len(d["multipliers"]) == 3
    assert d["hzd"] is None and d["statics"] is None


def test_falling_walker_is_a_clean_failure():
    from hybridgait import load_scenario
    r = find_orbit(load_scenario("paper-fig3").with_overrides({"terrain.slope_deg": 45.0}), warmup_steps=3)
    assert not r.converged and r.message
    assert r.to_dict()["step_time"] is None


def test_paper_fig2_orbit_is_the_papers_gait():
    """With the identity metric (the scenario's reading) the orbit has the paper's step time of
    about 0.56 s and its pre-impact dq1 is near the caption's 1.168 rad/s."""
    r = find_orbit("paper-fig2", warmup_steps=20)
    assert r.converged, r.message
    assert r.stable and len(r.multipliers) == 7      # 5 mechanical + 2 integral states
    assert abs(r.step_time - 0.56) < 0.02
    assert abs(r.pre_dq[0] - 1.168) < 0.02
    assert abs(r.pre_q[0] - np.deg2rad(15.0)) < 1e-12
