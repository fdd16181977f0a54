"""Robustness tuning (``hybridgait.tuning``): on a small deterministic problem the search beats
its starting point, an interrupted search resumes into the run it would have been, bad files
are refused with one line."""

import json
import pickle

import numpy as np
import pytest

from hybridgait.cli import main
from hybridgait.tuning.spec import TuneError, load_tune
from hybridgait.tuning.tune import CHECKPOINT, judge, tune

SMALL = """
name = "small"
scenario = "grizzle2001"
steps = 6
[set]
"controller.kind" = "geometric-pid"
"controller.metric" = "identity"
"limits.profile" = "realistic"
[objective]
kind = "slope_range"
start = -2.0
stop = 2.0
step = 1.0
[[parameter]]
key = "controller.kp"
low = 20.0
high = 5000.0
scale = "log"
[[parameter]]
key = "controller.kd"
low = 2.0
high = 2000.0
scale = "log"
[cma]
population = 8
generations = 6
sigma = 0.35
seed = 3
"""


@pytest.fixture()
def small(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return load_tune(path)


def test_the_paper_gains_slip_and_lower_gains_hold(small):
    """The judge itself: the paper's gains on Grizzle's robot slip at once on a floor with
    friction 0.6; K_p = 300, K_d = 40 walk the level floor (measured, see the tuning file)."""
    assert judge(small, small.baseline()).interval is None
    j = judge(small, {"controller.kp": 300.0, "controller.kd": 40.0})
    assert j.interval is not None and j.interval[0] <= 0.0 <= j.interval[1] and j.width >= 1.0


def test_tuning_beats_its_start_and_resumes_after_an_interruption(small, tmp_path):
    whole = tune(small, tmp_path / "whole")
    assert whole.best.value > whole.baseline.value and whole.best.width >= 1.0

    def interrupt(done, total):
        if done == small.population + 2:          # inside the second generation
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tune(small, tmp_path / "resumed", progress=interrupt)
    kept = pickle.loads((tmp_path / "resumed" / CHECKPOINT).read_bytes())
    assert len(kept.history) == 1                  # the finished generation was kept
    resumed = tune(small, tmp_path / "resumed")
    assert [[j.params for j in g] for g in resumed.history] == [[j.params for j in g] for g in whole.history]
    assert resumed.best.params == whole.best.params


def test_the_command_prints_baseline_and_tuned_and_writes_a_scenario(small, tmp_path, capsys):
    path = tmp_path / "small.toml"
    out = tmp_path / "out"
    assert main(["tune", str(path), "--out", str(out), "--generations", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["generations"] == 2 and len(d["history"]) == 2 and d["baseline"]["interval_deg"] is None
    assert sum(d["baseline"]["outcomes"].values()) == 5 and "completed" not in d["baseline"]["outcomes"]
    assert main(["simulate", str(out / "small-tuned.toml"), "--steps", "2", "--json"]) == 0


@pytest.mark.parametrize("change, message", [
    (("seed = 3", "seed = 3\nlambda = 4"), "unknown key 'cma.lambda'"),
    (('key = "controller.kd"', 'key = "controller.kq"'), "controller.kq"),
    (("low = 2.0", "low = -2.0"), "a log scale needs low > 0"),
    (("low = 20.0", "low = 2000.0"), "lies outside"),
    (("stop = 2.0", "stop = -3.0"), "is below objective.start"),
])
def test_a_bad_tuning_file_is_refused_with_one_line(tmp_path, capsys, change, message):
    path = tmp_path / "bad.toml"
    path.write_text(SMALL.replace(*change))
    assert main(["tune", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_a_dask_cluster_judges_the_same_candidates(small, tmp_path):
    distributed = pytest.importorskip("distributed")
    two = small.with_generations(2)
    local = tune(two, tmp_path / "local")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = tune(two, tmp_path / "dask", client=client)
    assert [[j.value for j in g] for g in remote.history] == [[j.value for j in g] for g in local.history]


def test_a_checkpoint_of_another_search_is_refused_not_overwritten(small, tmp_path, capsys):
    path = tmp_path / "small.toml"
    out = tmp_path / "out"
    assert main(["tune", str(path), "--out", str(out), "--generations", "1", "--json"]) == 0
    before = (out / CHECKPOINT).read_bytes()
    path.write_text(SMALL.replace("seed = 3", "seed = 4"))
    assert main(["tune", str(path), "--out", str(out)]) == 2
    assert "holds the search of another tuning file" in capsys.readouterr().err
    assert (out / CHECKPOINT).read_bytes() == before
    (out / CHECKPOINT).write_bytes(b"not a pickle")
    assert main(["tune", str(path), "--out", str(out)]) == 2
    assert "not a tuning checkpoint" in capsys.readouterr().err


def test_a_list_entry_is_a_tuning_key(tmp_path):
    """``outputs.alpha_deg[1][2]``: one Bezier control point of the designed paper-robot gait."""
    text = SMALL.replace('scenario = "grizzle2001"', 'scenario = "paper-robot-walk"').replace(
        '[set]\n"controller.kind" = "geometric-pid"\n"controller.metric" = "identity"\n', '[set]\n')
    text = text.replace('key = "controller.kd"\nlow = 2.0\nhigh = 2000.0\nscale = "log"',
                        'key = "outputs.alpha_deg[1][2]"\nlow = 0.0\nhigh = 20.0')
    path = tmp_path / "entry.toml"
    path.write_text(text)
    spec = load_tune(path)
    base = spec.base()
    start = spec.baseline()["outputs.alpha_deg[1][2]"]
    assert start == pytest.approx(base["outputs.alpha_deg"][1][2])
    moved = spec.apply(base, {"outputs.alpha_deg[1][2]": start + 1.0})
    assert moved["outputs.alpha_deg"][1][2] == pytest.approx(start + 1.0)
    assert moved["outputs.alpha_deg"][0] == base["outputs.alpha_deg"][0]
    path.write_text(text.replace("alpha_deg[1][2]", "alpha_deg[1][9]"))
    with pytest.raises(ValueError, match=r"has no entry \[1\]\[9\]"):
        load_tune(path)


@pytest.mark.slow
def test_a_killed_run_resumes_into_the_run_it_would_have_been(tmp_path):
    """SIGKILL the command once its first generation is saved; the rerun finishes the search and
    its candidates are those of a run never killed."""
    import os
    import signal
    import subprocess
    import sys
    import time

    path = tmp_path / "long.toml"
    path.write_text(SMALL.replace("generations = 6", "generations = 30"))
    long = load_tune(path)
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "hybridgait", "tune", str(path), "--out", str(out), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300          # a first run may compile the batch first
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if len(pickle.loads((out / CHECKPOINT).read_bytes()).history) >= 1:
                break
        except (OSError, EOFError, pickle.UnpicklingError):
            pass
        time.sleep(0.05)
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    kept = pickle.loads((out / CHECKPOINT).read_bytes())
    assert 1 <= len(kept.history) < long.generations, "the run was not killed in the middle"
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    resumed = json.loads(done.stdout)
    whole = tune(long, tmp_path / "whole")
    assert [[j["params"] for j in g] for g in resumed["history"]] == [[j.params for j in g] for g in whole.history]


def test_one_search_at_a_time_per_folder(small, tmp_path, capsys):
    """Another process holds the folder's tune lock: the command is refused at once, one line."""
    from locks import hold_lock

    out = tmp_path / "busy"
    out.mkdir()
    holder = hold_lock(out, "tune")
    try:
        assert main(["tune", str(tmp_path / "small.toml"), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert "in use by another tune" in err and f"pid {holder.pid}" in err
    finally:
        holder.kill()
        holder.wait()


def test_the_range_held_reads_as_slopes_of_the_grid():
    from types import SimpleNamespace

    from hybridgait.tuning.tune import interval_text

    slopes = np.arange(-2.0, 2.5, 0.5)
    assert interval_text(SimpleNamespace(interval=(0.0, 0.0)), slopes) == "0 deg only (one slope of the grid)"
    assert interval_text(SimpleNamespace(interval=(-1.0, 0.5)), slopes) == "-1 .. 0.5 deg (4 slopes of the grid, 0.5 deg apart)"
    assert interval_text(SimpleNamespace(interval=(-2.0, 2.0)), slopes).startswith("<= -2 .. >= 2 deg (9 slopes")
    assert interval_text(SimpleNamespace(interval=None), slopes).startswith("none")


def test_a_key_that_impact_invariance_overwrites_is_refused(tmp_path):
    """``outputs.alpha_deg[0][0]`` of impact-invariant outputs is set from the last two control points:
    "tuning" it would change nothing; one line says so."""
    path = tmp_path / "inert.toml"
    path.write_text('name = "inert"\nscenario = "paper-robot-walk"\nsteps = 2\n[objective]\nkind = "slope_range"\n'
                    'start = -1.0\nstop = 1.0\nstep = 1.0\n[[parameter]]\nkey = "outputs.alpha_deg[0][0]"\n'
                    'low = 0.0\nhigh = 10.0\n')
    with pytest.raises(TuneError, match=r"alpha_deg\[0\]\[0\]: the walk is the same .*impact invariance"):
        load_tune(path)


ROUGH = """
name = "rough"
scenario = "paper-fig3"
[objective]
kind = "mfpt"
roughness_deg = 6.0
frame = "ground"
walkers = 12
max_steps = 8
[[parameter]]
key = "outputs.torso_ref_deg"
low = 100.0
high = 120.0
[cma]
population = 2
generations = 1
"""


def test_the_mfpt_objective_is_steps_per_fall_on_the_same_grounds(tmp_path, capsys):
    """Objective mfpt: the value is the steps walked per fall with one fall added (finite where no
    walker falls), and a candidate judged twice walks the same grounds to the same value."""
    path = tmp_path / "rough.toml"
    path.write_text(ROUGH)
    spec = load_tune(path)
    j = judge(spec, spec.baseline())
    assert j.value == j.walker_steps / (j.falls + 1) and 0 < j.falls <= 12
    assert j.mfpt == j.walker_steps / j.falls and j.mfpt_interval[0] < j.mfpt < j.mfpt_interval[1]
    assert sum(j.outcomes.values()) == 12 and judge(spec, spec.baseline()).value == j.value
    assert main(["tune", str(path), "--out", str(tmp_path / "out"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["baseline"]["falls"] == j.falls and d["best"]["value"] >= d["baseline"]["value"]


@pytest.mark.parametrize("change, message", [
    (('frame = "ground"', 'frame = "base"'), 'terrain.frame = "ground"'),
    (("walkers = 12", "walkers = 12\nstart = 0.0"), "objective.start does not apply to kind = mfpt"),
    (("roughness_deg = 6.0\n", ""), "objective.roughness_deg: required"),
])
def test_a_bad_mfpt_objective_is_refused(tmp_path, change, message):
    path = tmp_path / "rough.toml"
    path.write_text(ROUGH.replace(*change))
    with pytest.raises(TuneError, match=message):
        load_tune(path)


# The rimless wheel (8 spokes, L = 1 m, 8 deg downhill): between impacts an inverted pendulum on
# its stance spoke, omega+ = cos(2 alpha) omega- at an impact. Post-impact at theta = -alpha
# (from the plane's normal) it vaults its stance spoke iff omega+^2 >= rise(-alpha), the squared
# rate gained falling from the top, 2 g / L (1 - cos(theta - slope)); once over the top its
# squared rate at the top contracts by cos^2(2 alpha) a step onto the gait's, so a walker that
# vaults once converges. The closed form below is written here, not taken from the package.
G, ALPHA, PLANE = 9.81, np.pi / 8, np.radians(-8.0)


def _rise(theta, length=1.0):
    return 2 * G / length * (1 - np.cos(theta - PLANE))


WHEEL = """
scenario = "rimless-wheel"
steps = 30
[set]
"simulation.fall_hip_height" = 0.05     # below every hub here: a walker that falls falls back
[objective]
kind = "{kind}"
{walkers}
[[parameter]]
key = "terrain.slope_deg"
low = -10.0
high = -6.0
[cma]
population = 2
generations = 1
"""
WHEEL_BASIN = """[[objective.axis]]
key = "initial.offset.dq1"
start = -1.5
stop = 1.0
step = 0.05
"""
WHEEL_ERRORS = """[objective.random]
samples = 40
seed = 2
[[objective.random.axis]]
key = "plant.scale.L"
low = 0.15
high = 0.6
"""


def _wheel(tmp_path, kind, walkers):
    path = tmp_path / f"{kind}.toml"
    path.write_text(WHEEL.format(kind=kind, walkers=walkers))
    return load_tune(path)


def test_the_basin_objective_counts_the_offsets_that_converge(tmp_path):
    """Objective basin on the rimless wheel: offsets of the pre-impact rate around its settled
    gait converge exactly where the closed form says the wheel vaults after the impact
    (omega- + d >= sqrt(rise(-alpha)) / cos(2 alpha); no grid offset lies within 0.02 rad/s of
    that edge, and the 30 steps' contraction, 0.5^30 in the squared rate, is far inside the
    sweep's convergence test)."""
    spec = _wheel(tmp_path, "basin", WHEEL_BASIN)
    c2 = np.cos(2 * ALPHA) ** 2
    top = (c2 * _rise(ALPHA) - _rise(-ALPHA)) / (1 - c2)         # the gait's squared rate at the top
    pre = np.sqrt(top + _rise(ALPHA)) + np.round(np.arange(-1.5, 1.0 + 1e-9, 0.05), 10)
    edge = np.sqrt(_rise(-ALPHA)) / np.cos(2 * ALPHA)
    assert np.min(np.abs(pre - edge)) > 0.02
    j = judge(spec, spec.baseline())
    assert j.walkers == len(pre) == 51
    assert j.converged == j.held == int(np.sum(pre >= edge))
    assert j.outcomes.get("completed") == j.converged and sum(j.outcomes.values()) == 51
    assert j.converged / 51 < j.value < (j.converged + 1) / 51


def test_the_parameter_errors_objective_counts_the_robots_that_walk(tmp_path):
    """Objective parameter_errors on the rimless wheel: of 40 spoke lengths drawn in [0.15, 0.6] m
    (the plant's, from the seed), started at the scenario's post-impact state (1.5 rad/s at
    theta = -alpha), exactly those that vault their first spoke walk every step,
    1.5^2 >= rise(-alpha) at their length (no draw within 0.02 rad^2/s^2 of that edge, orders
    above the walk's error); the same draws for every candidate."""
    spec = _wheel(tmp_path, "parameter_errors", WHEEL_ERRORS)
    lengths = np.random.default_rng(2).uniform(0.15, 0.6, 40)    # the sweep's draws (sweeps.spec)
    margin = 1.5 ** 2 - _rise(-ALPHA, lengths)
    assert np.min(np.abs(margin)) > 0.02
    j = judge(spec, spec.baseline())
    assert j.walkers == 40 and j.held == int(np.sum(margin >= 0)) and 0 < j.held < 40
    again = judge(spec, {"terrain.slope_deg": -8.0})
    assert again.value == j.value and again.held == j.held


def test_the_sweep_objectives_print_and_refuse(tmp_path, capsys):
    spec = _wheel(tmp_path, "basin", WHEEL_BASIN)
    assert main(["tune", str(tmp_path / "basin.toml"), "--out", str(tmp_path / "out"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["baseline"]["walkers"] == len(spec.sweep) and d["best"]["value"] >= d["baseline"]["value"]
    for kind, walkers, message in [
            ("basin", WHEEL_ERRORS, "a basin's axes are initial-state offsets"),
            ("parameter_errors", WHEEL_BASIN, "parameter errors are errors of the true robot"),
            ("parameter_errors", "", "it has none"),
            ("basin", WHEEL_BASIN + "[objective.basin]\nsettle = 3\n", "unknown"),
            ("parameter_errors", WHEEL_ERRORS + "[objective.convergence]\nwindow = 3\n",
             "objective.convergence does not apply to kind = parameter_errors"),
            ("slope_range", "start = 0.0\nstop = 1.0\nstep = 1.0\n" + WHEEL_BASIN,
             "objective.axis does not apply to kind = slope_range")]:
        path = tmp_path / f"{kind}.toml"
        path.write_text(WHEEL.format(kind=kind, walkers=walkers))
        assert main(["tune", str(path), "--out", str(tmp_path / "bad")]) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_every_built_in_tuning_loads():
    from hybridgait.tuning.spec import OBJECTIVES, builtin_names

    specs = [load_tune(name) for name in builtin_names()]
    assert {s.objective for s in specs} == set(OBJECTIVES)


def test_a_dask_cluster_judges_a_basin_as_here(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = _wheel(tmp_path, "basin", WHEEL_BASIN)
    local = tune(spec, tmp_path / "local")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = tune(spec, tmp_path / "dask", client=client)
    assert [[j.value for j in g] for g in remote.history] == [[j.value for j in g] for g in local.history]
    assert remote.baseline.converged == local.baseline.converged > 0
