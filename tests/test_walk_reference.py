"""The compiled walk against an independent one (``reference_walk``: the book's printed model,
the controllers' laws written again, SciPy's DOP853 with its own event location), record for
record, for every controller kind and for walks that fall or hit a torque limit."""

import dataclasses
import math

import numpy as np
import pytest

import reference_walk as ref
from hybridgait.sim import Contact, walk
from walkers import KINDS, walker

VECTOR_FIELDS = (("pre", "pre"), ("post", "post"), ("impulse", "impulse"), ("output_error", "output_error"),
                 ("output_error_rate", "output_error_rate"))


def spec_of(kind, problem):
    c = problem.controller
    plant, nominal = problem.plant, c.nominal
    gains = {k: getattr(c, k) for k in ("kp", "kd", "ki", "metric", "alpha", "epsilon") if hasattr(c, k)}
    return {"plant": plant.parameters, "nominal": nominal.parameters, "g": plant.g, "slope": plant.slope,
            "nominal_slope": nominal.slope, "switch": problem.guard.value,
            "ref": c.outputs.coefficients[:, 0], "gains": gains,
            "kind": {"finite-time": "finite-time", "io-linearization": "io-pd"}.get(c.kind, "pid"),
            "reset": getattr(c, "integral_at_impact", "keep") == "reset",
            "fall_height": problem.options.fall_hip_height,
            "torque_limit": problem.limits.torque_limit, "saturate": problem.limits.saturate}


def pre(s):
    return np.concatenate((s.pre_q, s.pre_dq, s.pre_z))


def post(s):
    return np.concatenate((s.post_q, s.post_dq, s.post_z))


@pytest.mark.parametrize("kind", KINDS)
def test_the_walk_agrees_with_an_independent_computation(kind):
    problem, q0, dq0 = walker(kind)
    steps = 3
    ours = walk(problem, q0, dq0, steps)
    outcome, records, samples = ref.walk(spec_of(kind, problem), q0, dq0, steps)
    assert ours.outcome == outcome
    assert ours.steps_completed == len(records)
    for s, r in zip(ours.steps, records):
        assert s.step_time == pytest.approx(r["step_time"], abs=1e-9)
        assert s.t_impact == pytest.approx(r["t_impact"], abs=1e-9)
        assert s.step_length == pytest.approx(r["step_length"], abs=1e-9)
        np.testing.assert_allclose(pre(s), r["pre"], rtol=0, atol=1e-8, err_msg="pre")
        np.testing.assert_allclose(post(s), r["post"], rtol=0, atol=1e-8, err_msg="post")
        np.testing.assert_allclose(s.impulse, r["impulse"], rtol=0, atol=1e-8, err_msg="impulse")
        np.testing.assert_allclose(s.output_error, r["output_error"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(s.output_error_rate, r["output_error_rate"], rtol=0, atol=1e-8)


@pytest.mark.parametrize("kind", ["pid-paper", "finite-time", "saturated"])
def test_the_swing_statistics_bound_the_true_extrema(kind):
    """Peak torques and the swing foot's lowest height are taken at the integrator's accepted
    points (and, for the foot, the steps' midpoints): never beyond the true extrema along the
    swing, and close to them (the true ones from 2,001 samples of SciPy's dense output)."""
    problem, q0, dq0 = walker(kind)
    ours = walk(problem, q0, dq0, 2)
    spec = spec_of(kind, problem)
    _, records, samples = ref.walk(spec, q0, dq0, 2)
    r = problem.plant.parameters["r"]
    for s, (ts, X) in zip(ours.steps, samples):
        U = np.array([ref.torque(spec, x[:3], x[3:6], x[6:])[0] for x in X])
        true_peak = np.max(np.abs(U), axis=0)
        assert np.all(s.peak_torque <= true_peak * (1 + 1e-7) + 1e-9)
        assert np.all(s.peak_torque >= 0.99 * true_peak)
        foot = r * np.cos(X[:, 0]) - r * np.cos(X[:, 1])
        assert s.min_swing_foot_height >= foot.min() - 1e-9
        assert s.min_swing_foot_height <= foot.min() + 1e-3 * (1 + abs(foot.min()))


def test_each_case_exercises_what_it_names():
    results = {kind: walk(*walker(kind), 3) for kind in KINDS}
    assert results["falls"].outcome == "fell"
    assert results["torque-limit"].outcome == "torque_limit_exceeded"
    assert results["pid-paper"].outcome == results["finite-time"].outcome == "completed"
    assert results["saturated"].steps and all(np.all(s.peak_torque <= 15.0) for s in results["saturated"].steps)
    assert results["pid-paper"].steps[0].post_z.size == 2 and results["pd"].steps[0].post_z.size == 0
    assert np.all(results["pid-reset"].steps[0].post_z == 0.0) and np.any(results["pid-paper"].steps[0].post_z != 0)


def test_a_long_walk_in_chunks_equals_one_call():
    """``walk`` runs the compiled loop in chunks of steps (for progress and Ctrl-C): the records,
    the times and the stance positions carry over from chunk to chunk."""
    problem, q0, dq0 = walker("pid-paper")
    sampled = problem.replace(options=dataclasses.replace(problem.options, sample_dt=0.01))
    whole = walk(sampled, q0, dq0, 7, chunk_steps=100)
    seen = []
    parts = walk(sampled, q0, dq0, 7, chunk_steps=3, progress=seen.append)
    assert seen == [3, 6]
    assert [s.index for s in parts.steps] == list(range(7))
    for a, b in zip(whole.steps, parts.steps):
        assert a.t_impact == b.t_impact and np.array_equal(pre(a), pre(b))
    np.testing.assert_array_equal(whole.trajectory.t, parts.trajectory.t)
    np.testing.assert_array_equal(whole.trajectory.stance_x, parts.trajectory.stance_x)
    np.testing.assert_array_equal(whole.trajectory.step, parts.trajectory.step)


def test_bdf_agrees_with_the_independent_walk_to_its_tolerance():
    from hybridgait import SimulationOptions

    for kind in ("pid-paper", "finite-time", "falls", "torque-limit"):
        problem, q0, dq0 = walker(kind, SimulationOptions(rtol=1e-10, atol=1e-11, method="bdf"))
        ours = walk(problem, q0, dq0, 3)
        outcome, records, _ = ref.walk(spec_of(kind, problem), q0, dq0, 3)
        assert ours.outcome == outcome and ours.steps_completed == len(records)
        for s, r in zip(ours.steps, records):     # measured worst: 7.4e-10 s and 3.4e-9; asked about 14x
            assert s.step_time == pytest.approx(r["step_time"], abs=1e-8)
            np.testing.assert_allclose(pre(s), r["pre"], atol=5e-8)


def test_auto_walks_with_dopri5_below_rtol_1e_6_and_100x_tighter_from_1e_6_up():
    """From ``rtol = 1e-6`` up, ``auto`` takes the exponential method where the closed loop has
    fast output modes (the geometric PID at the paper's gains), BDF where not (the finite-time
    law), both at tolerances 100 times tighter; below, Dopri5."""
    from hybridgait import SimulationOptions

    def steps(kind, **options):
        problem, q0, dq0 = walker(kind)
        r = walk(problem.replace(options=SimulationOptions(**options)), q0, dq0, 3)
        return [(s.step_time, *pre(s)) for s in r.steps]

    assert steps("pid-paper") == steps("pid-paper", method="dopri5")
    assert steps("pid-paper", rtol=1e-7, atol=1e-8) == steps("pid-paper", rtol=1e-7, atol=1e-8, method="dopri5")
    for kind, method in (("pid-paper", "exponential"), ("finite-time", "bdf")):
        loose = steps(kind, rtol=1e-6, atol=1e-7)
        assert loose == steps(kind, rtol=1e-6 * 0.01, atol=1e-7 * 0.01, method=method)
        assert loose != steps(kind, rtol=1e-6, atol=1e-7, method=method)


def test_an_unknown_method_is_refused():
    from hybridgait import SimulationOptions

    with pytest.raises(ValueError, match="method"):
        SimulationOptions(method="euler")


def test_impact_checks_and_the_step_time_limit_end_a_walk():
    problem, q0, dq0 = walker("pid-paper")
    pre_impact = np.array([math.radians(15.0), q0[1], q0[2]])
    strict = problem.replace(contact=Contact(friction=0.01))
    assert walk(strict, pre_impact, dq0, 2, phase="pre-impact").outcome == "foot_slips"
    short = problem.replace(options=dataclasses.replace(problem.options, max_step_time=0.2))
    assert walk(short, q0, dq0, 3).outcome == "no_impact"
    r = walk(problem, pre_impact, dq0, 2, phase="pre-impact", z0=[0.01, -0.02])
    assert r.steps[0].pre_z.size == 2
