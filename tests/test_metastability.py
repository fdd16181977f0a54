"""Metastability on rough ground: the rimless wheel's closed-form return map as an independent
chain, Monte Carlo's censored estimate, the chain's one step against the compiled walk on the
random ground itself, and the command's refusals."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.linalg import eigs, spsolve
from scipy.stats import chi2, norm

from hybridgait.metastability.first_passage import FirstPassage
from hybridgait.metastability.markov import build_chain, terrain_values
from hybridgait.metastability.spec import MetastabilityError, load_metastability
from hybridgait.metastability.walkers import RoughWalker
from hybridgait.sim import walk

G, L, ALPHA = 9.81, 1.0, math.pi / 8        # rimless-wheel: 8 spokes of 1 m, g = 9.81
PLANE = math.radians(-8.0)


def _rise(angle):
    """rate^2 gained falling from the top (the spoke along gravity's up) to ``angle`` from the base
    plane's normal: the inverted pendulum's energy, 2 g / l (1 - cos(angle - slope))."""
    return 2 * G / L * (1 - np.cos(angle - PLANE))


def closed_form_mfpt(sd, cells=3000, values=2001):
    """The rimless wheel's chain from its closed-form return map, on random ground whose ray
    from each footfall rises at delta ~ N(0, sd^2) relative to the 8 deg downhill plane. State:
    E, the squared rate where the stance spoke is upright. A step on a ray at delta: the next
    spoke strikes at theta- = alpha - delta (its tip on the ray), omega-^2 = E + rise(theta-),
    omega+ = cos(2 alpha) omega-, the new spoke at theta+ = -alpha - delta, and E' = omega+^2 -
    rise(theta+): the wheel falls back (a fall) where E' < 0. E' is shared linearly between the
    two nearest cells. Returns (quasi-stationary MFPT, MFPT from the gait). A walker counts its
    steps from impact to impact: the step that lands where E' < 0 ends well, and the wheel falls
    back in the next, so from the gait it takes one step more than this chain's transitions (the
    quasi-stationary MFPT, a rate, is the same)."""
    c2 = math.cos(2 * ALPHA) ** 2
    E_gait = (c2 * _rise(ALPHA) - _rise(-ALPHA)) / (1 - c2)
    grid = np.linspace(0.0, 6 * E_gait, cells)
    h = grid[1] - grid[0]
    delta = np.linspace(-8 * sd, 8 * sd, values)
    weight = norm.pdf(delta, 0, sd)
    weight /= weight.sum()
    rows, cols, data = [], [], []
    for d, w in zip(delta, weight):
        E = c2 * (grid + _rise(ALPHA - d)) - _rise(-ALPHA - d)
        ok = E >= 0
        u = np.minimum(E[ok] / h, cells - 1 - 1e-12)
        i = np.floor(u).astype(int)
        f = u - i
        src = np.nonzero(ok)[0]
        rows += [src, src]
        cols += [i, i + 1]
        data += [w * (1 - f), w * f]
    Q = sparse.csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(cells, cells))
    lam = eigs(Q.T.tocsc(), k=1, which="LM", v0=np.ones(cells))[0][0].real
    m = spsolve((sparse.identity(cells) - Q).tocsc(), np.ones(cells))
    return 1 / (1 - lam), float(np.interp(E_gait, grid, m))


def _spec(tmp_path, **tables):
    text = 'scenario = "rimless-wheel"\n'
    for table, keys in tables.items():
        text += f"[{table}]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in keys.items())
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def wheel():
    return RoughWalker(load_metastability("rimless-wheel-rough"))


def test_the_closed_form_reference_converges():
    """The test's own chain is resolved far below the tolerances it is used with (0.3%)."""
    coarse, fine = closed_form_mfpt(math.radians(5), 1500, 1001), closed_form_mfpt(math.radians(5))
    assert abs(coarse[0] - fine[0]) < 1e-3 * fine[0]


@pytest.mark.parametrize("sd_deg", [4.0, 5.0])
def test_the_markov_chain_converges_to_the_closed_form_chain(wheel, sd_deg):
    """The package's chain (mesh grown by simulated steps, nearest-point transitions) against the
    closed form's. Its error is the nearest-point assignment's, first order in the mesh's radius
    and largest where falls are rarest: measured 0.1% (4 deg) and 0.3% (5 deg) at radius 0.125
    with 41 values (9% at 3 deg, not tested), 2-5% at radius 0.25; allowed 3% at 0.125, and the
    coarser chain's difference from it (the error the command reports) below 10%."""
    sd = math.radians(sd_deg)
    exact, _ = closed_form_mfpt(sd)
    fine, coarse = (build_chain(wheel, *terrain_values("normal", 0.0, sd, samples, 6.0), radius, 8000)
                    for radius, samples in ((0.125, 41), (0.25, 21)))
    assert abs(fine.mfpt - exact) < 0.03 * exact and not fine.full
    assert abs(fine.mfpt - coarse.mfpt) < 0.1 * exact


def test_monte_carlo_agrees_with_the_closed_form_from_the_gait(wheel):
    """Monte Carlo's censored estimate (1000 walkers capped at 30 steps, so that at 5 deg's MFPT of
    about 17 a sixth are censored) covers the closed form's expected steps from the gait at 99.9%
    (one more than its chain's transitions: the fall comes in the step after the last landing)."""
    sd = math.radians(5)
    _, from_gait = closed_form_mfpt(sd)
    walks = wheel.monte_carlo(sd, 0, 1000, 30)
    tally = FirstPassage(1000, int(walks.fell.sum()), int(walks.steps.sum()), {})
    assert 0.1 < tally.censored / tally.walkers < 0.4
    low, high = tally.interval(0.999)
    assert low < from_gait + 1 < high


def test_zero_roughness_never_falls(wheel):
    chain = build_chain(wheel, *terrain_values("normal", 0.0, 0.0, 41, 6.0), 0.25, 100)
    assert chain.mfpt is None and chain.mfpt_from_gait is None and len(chain.points) == 1
    walks = wheel.monte_carlo(0.0, 0, 8, 50)
    tally = FirstPassage(8, int(walks.fell.sum()), int(walks.steps.sum()), {})
    assert tally.mfpt is None and tally.interval(0.95)[1] is None
    assert tally.interval(0.95)[0] == pytest.approx(400 / (chi2.ppf(0.975, 2) / 2))


def test_one_step_is_the_random_grounds_step(wheel):
    """The chain's step (a three-point profile, the start's inclination) from each post-impact
    state of a walk on the compiled random ground reproduces that walk's next post-impact state:
    the same kernels on the same ground, to rounding (the profile's height ahead is ``(L tan d) x /
    L``, the ray's ``x tan d``, its inclination ``atan(tan d)``: they differ in the last bit, and so
    may the located impact; 4e-16 seen, 1e-13 allowed, a step's own change is 0.1)."""
    spec = wheel.spec
    terrain = spec.terrain(wheel.plane, math.radians(3), 7)
    problem = wheel.problem.replace(terrain=terrain)
    n = problem.n
    result = walk(problem, wheel.gait[:n], wheel.gait[n:], 12)
    table = result.steps
    posts = np.concatenate((table.post_q, table.post_dq, table.post_z), axis=1)
    inclines = table.ground[:, 0]
    states = np.vstack((wheel.gait, posts[:-1]))
    behind = np.concatenate(([0.0], inclines[:-1]))
    outcome, reached, incline = wheel.one_step(states, behind, terrain.draws(len(table)))
    assert np.all(outcome == 0)
    assert len(table) == 12
    assert np.allclose(reached, posts, rtol=0, atol=1e-13) and np.allclose(incline, inclines, rtol=0, atol=1e-15)


def test_the_ground_frame_is_the_same_motion_for_a_passive_walker(wheel, tmp_path):
    """The rimless wheel has no controller: measured from the ground it walks on, one step is the
    base frame's step turned by the ray's inclination (angles) to within the integrator's
    tolerance (rtol 1e-9: the two integrate other coordinates, so agree to its order)."""
    ground = RoughWalker(load_metastability(_spec(tmp_path, terrain={"frame": "ground", "roughness_deg": [4.0]})))
    rng = np.random.default_rng(3)
    behind, ahead = rng.normal(0, 0.07, 20), rng.normal(0, 0.07, 20)
    states = np.repeat(wheel.gait[None, :], 20, axis=0) * (1 + 0.05 * rng.standard_normal((20, 1)))
    states[:, 0] = -ALPHA - behind                  # the base frame's post-impact spoke on the ray behind
    o_b, x_b, d_b = wheel.one_step(states, behind, ahead)
    frame_states = states.copy()
    frame_states[:, 0] += behind                    # the same state measured from the ray it stands on
    o_g, x_g, d_g = ground.one_step(frame_states, behind, ahead)
    assert np.array_equal(o_b, o_g) and np.all(o_b == 0)
    assert np.allclose(x_g[:, 0] - ahead, x_b[:, 0], atol=1e-7) and np.allclose(x_g[:, 1], x_b[:, 1], atol=1e-7)
    assert np.allclose(d_g, d_b, atol=1e-12)


def test_the_censored_estimate_of_a_geometric_law():
    """With no censoring the estimate is the sample mean; Garwood's interval brackets it."""
    steps = np.random.default_rng(0).geometric(0.02, 5000)
    tally = FirstPassage(5000, 5000, int(steps.sum()), {})
    assert tally.mfpt == pytest.approx(steps.mean())
    low, high = tally.interval(0.95)
    assert low < 50 < high and high - low < 0.06 * 50


@pytest.mark.parametrize("tables, message", [
    ({"terrain": {"roughness_deg": [-1.0]}}, "must not be negative"),
    ({"terrain": {"roughness_deg": [1.0], "colour": 1}}, "unknown key 'terrain.colour'"),
    ({"terrain": {"roughness_m": [0.01]}}, "does not apply to vary = slope"),
    ({"terrain": {"roughness_deg": [1.0]}, "markov": {"samples": 40}}, "must be odd"),
    ({"terrain": {"roughness_deg": [1.0]}, "monte_carlo": {"walkers": 10 ** 7, "max_steps": 10 ** 6}},
     "walker-steps per roughness"),
])
def test_a_bad_file_is_refused_by_name(tmp_path, tables, message):
    with pytest.raises(MetastabilityError, match=message):
        load_metastability(_spec(tmp_path, **tables))


def test_a_switching_guard_must_measure_from_the_ground(tmp_path):
    path = tmp_path / "paper.toml"
    path.write_text('scenario = "paper-fig3"\n[terrain]\nroughness_deg = [1.0]\n')
    with pytest.raises(MetastabilityError, match='terrain.frame = "ground"'):
        load_metastability(path)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "hybridgait", "metastability", *map(str, args)],
                          capture_output=True, text=True)


def test_the_command_writes_its_rows_and_goes_on_where_it_stopped(tmp_path):
    spec = _spec(tmp_path, terrain={"mean_deg": -8.0, "roughness_deg": [0.0, 5.0]},
                 monte_carlo={"walkers": 80, "max_steps": 200}, markov={"samples": 11, "radius": 1.0})
    out = tmp_path / "out"
    first = _cli(spec, "--out", out, "--json")
    assert first.returncode == 0, first.stderr
    rows = json.loads(first.stdout)
    assert [r["roughness"] for r in rows] == [0.0, 5.0]
    assert rows[0]["mfpt_monte_carlo"] is None and rows[0]["mfpt_markov"] is None
    assert rows[1]["falls"] > 0 and rows[1]["mfpt_markov"] > 1
    for name in ("mfpt.json", "mfpt.png", "quasi-stationary.png"):
        assert (out / name).is_file()
    again = _cli(spec, "--out", out, "--json")
    assert json.loads(again.stdout) == rows          # nothing recomputed: the same seconds too
    text = _cli(spec, "--out", out)
    assert "infinite" in text.stdout and "fell" in text.stdout


def test_the_command_refuses_a_file_for_a_folder_and_another_studys_folder(tmp_path):
    spec = _spec(tmp_path, terrain={"roughness_deg": [0.0]}, monte_carlo={"walkers": 2, "max_steps": 3},
                 markov={"samples": 1})
    (tmp_path / "file").write_text("")
    r = _cli(spec, "--out", tmp_path / "file")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "not a folder" in r.stderr
    out = tmp_path / "out"
    assert _cli(spec, "--out", out).returncode == 0
    other = _spec(tmp_path, terrain={"roughness_deg": [1.0]}, monte_carlo={"walkers": 2, "max_steps": 3},
                  markov={"samples": 1})
    r = _cli(other, "--out", out)
    assert r.returncode == 2 and "another study" in r.stderr and "Traceback" not in r.stderr


def test_a_dask_cluster_walks_the_same_tally(tmp_path):
    """Monte Carlo's batches on a Dask cluster: the same walkers on the same grounds, so the same
    tally as walked here (the Markov chain runs here in both)."""
    distributed = pytest.importorskip("distributed")
    from hybridgait.metastability import run_metastability

    spec = load_metastability(_spec(tmp_path, terrain={"roughness_deg": [5.0]},
                                    monte_carlo={"walkers": 150, "max_steps": 100}, markov={"samples": 1}))
    (tmp_path / "here").mkdir()
    (tmp_path / "there").mkdir()
    here = run_metastability(spec, tmp_path / "here")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            there = run_metastability(spec, tmp_path / "there", client=client)
    keys = ("walkers", "falls", "walker_steps_monte_carlo", "ends_monte_carlo", "mfpt_monte_carlo", "mfpt_markov")
    assert [{k: r[k] for k in keys} for r in here] == [{k: r[k] for k in keys} for r in there]


def test_every_built_in_study_loads():
    from hybridgait.metastability import builtin_names

    names = builtin_names()
    assert {"rimless-wheel-rough", "paper-pid-rough"} <= set(names)
    for name in names:
        assert load_metastability(name).roughness


def test_one_step_is_the_random_grounds_step_where_heights_are_drawn(tmp_path):
    """vary = "height": each footfall's ray level at a drawn offset (a riser of 1e-9 m in the
    profile, vertical on the random ground): the chain's step reproduces the compiled walk's."""
    walker = RoughWalker(load_metastability(_spec(tmp_path, terrain={"vary": "height", "roughness_m": [0.02]})))
    terrain = walker.spec.terrain(walker.plane, 0.02, 5)
    problem = walker.problem.replace(terrain=terrain)
    n = problem.n
    table = walk(problem, walker.gait[:n], walker.gait[n:], 8).steps
    posts = np.concatenate((table.post_q, table.post_dq, table.post_z), axis=1)
    states = np.vstack((walker.gait, posts[:-1]))
    outcome, reached, incline = walker.one_step(states, np.zeros(len(table)), terrain.draws(len(table)))
    assert len(table) == 8 and np.all(outcome == 0) and np.all(incline == 0.0)
    assert np.allclose(reached, posts, rtol=0, atol=1e-13)
