"""The Markov chain of a walker on rough ground (Byl and Tedrake, Metastable walking machines,
IJRR 28(8), 2009): a mesh over the post-impact states around the gait, one step from each mesh
point on each of a set of terrain values, an absorbing "fallen" state, and the mean
first-passage time from the chain's largest eigenvalue.

* **Terrain values.** A normal ``N(mu, sigma^2)`` is cut into ``S`` cells of equal width over
  ``mu +- span sigma`` (the outer two reaching to infinity), each value the cell's centre with
  the cell's probability; a uniform on ``[mu - r, mu + r]`` into ``S`` equal cells. Zero
  roughness is the one value ``mu``.
* **Distances** between states (the post-impact state and the inclination under the stance
  foot, ``walkers``) are measured in each coordinate's spread over a pilot walk (``PILOT_WALKERS``
  walkers, ``PILOT_STEPS`` steps from the gait on draws of the terrain values), along the
  principal directions of that cloud that hold the fraction ``variance`` of its spread. A
  controlled walker's post-impact states fill few directions (the output errors an impact leaves
  are a function of the state before it): the paper's walker's nine coordinates spread along 3
  directions for 99.7% of their variance, 4 for 99.9%; the rimless wheel's along 2, exactly.
* **The mesh** grows from the gait (Saglam and Byl's meshing, 2013): every new point is stepped
  on every terrain value; a state a step reaches that lies farther than ``radius`` from every
  point becomes a new point, until no state is new or the mesh has ``max_points``. Every state a
  step reaches then goes to its nearest point. So the mesh covers what the walker reaches, in
  the dimensions it spreads in, and no more; a mesh that reached ``max_points`` (``full``) has
  sent the states beyond it to its edge, which can trap the chain there: it is not to be
  trusted.
* **The chain.** ``Q[i, j]`` is the probability that a step from point ``i`` lands nearest
  point ``j``; the rest of row ``i``, ``f_i``, is the probability that it falls. The walker's
  states form the class reachable from the gait. Its largest eigenvalue ``lambda`` (Perron) and
  left eigenvector ``phi`` (the quasi-stationary distribution) give the MFPT ``1 / (1 -
  lambda)`` steps, computed as ``sum(phi) / (phi . f)`` (``phi Q = lambda phi`` and ``Q 1 = 1 -
  f``), which keeps its digits when ``lambda`` is within ``1e-16`` of one. Where no reachable
  point can fall the MFPT is infinite (``None``). ``(I - Q) m = 1`` gives the expected steps
  from the gait itself, which Monte Carlo estimates.
* **Resolution.** The same chain on a mesh twice as coarse with half the terrain values
  (``coarse``): the difference of the two is the resolution error's estimate, at first order.
"""

import time
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import breadth_first_order
from scipy.sparse.linalg import eigs, spsolve
from scipy.spatial import cKDTree
from scipy.stats import norm

from ..outcomes import Outcome

#: walker-steps one batch of the mesh's steps takes at most (progress and Ctrl-C between batches)
BATCH = 512
#: a coordinate whose spread over the pilot walk is below this fraction of the largest (or of its
#: own size) is not told apart
FLAT = 1e-9
#: the pilot walk that sets the distances: walkers, and steps each
PILOT_WALKERS, PILOT_STEPS = 64, 12
#: mesh size up to which the eigenvalue is taken from the dense matrix
DENSE = 800


def terrain_values(distribution, mean, roughness, samples, span):
    """``(values, probabilities)`` of the terrain's draws (rad or m, relative to the base plane)."""
    if roughness == 0.0 or samples == 1:
        return np.array([mean]), np.array([1.0])
    if distribution == "normal":
        u = np.linspace(-span, span, samples)
        edges = np.concatenate(([-np.inf], (u[1:] + u[:-1]) / 2, [np.inf]))
        return mean + roughness * u, np.diff(norm.cdf(edges))
    u = (np.arange(samples) + 0.5) / samples * 2.0 - 1.0
    return mean + roughness * u, np.full(samples, 1.0 / samples)


@dataclass(frozen=True)
class Metric:
    """Where a state lies for the mesh: ``((z - mean) / scale) @ axes`` (an infinite scale: a
    coordinate not told apart)."""

    mean: np.ndarray
    scale: np.ndarray
    axes: np.ndarray

    def __call__(self, z):
        return ((z - self.mean) / self.scale) @ self.axes


@dataclass
class Chain:
    """The chain's mesh (``points``: rows of the post-impact state and the inclination under the
    stance foot, point 0 the gait) and its ``metric``, ``Q`` (sparse), ``fall`` (each point's chance to fall),
    ``ends`` (per point, each outcome's chance), the eigenvalue, the quasi-stationary
    distribution ``phi`` over the reachable points (``reachable``), the MFPT from it and from
    the gait (``None``: infinite), and what it cost."""

    points: np.ndarray
    metric: Metric
    Q: object
    fall: np.ndarray
    ends: dict
    reachable: np.ndarray
    lam: float
    phi: np.ndarray
    mfpt: float | None
    mfpt_from_gait: float | None
    full: bool                   # the mesh reached max_points (states beyond it went to the nearest)
    walker_steps: int
    seconds: float

    @property
    def quasi_stationary_ends(self):
        """{outcome label: share of the falls} in the quasi-stationary regime."""
        if self.mfpt is None:
            return {}
        weights = self.phi / self.phi.sum()
        total = float(weights @ self.fall[self.reachable])
        return {k: float(weights @ v[self.reachable]) / total for k, v in self.ends.items()
                if float(weights @ v[self.reachable]) > 0}


def _net(candidates, radius):
    """Indices of a greedy ``radius``-net of ``candidates`` (in order): every candidate lies within
    ``radius`` of a chosen one, and no two chosen ones lie within ``radius`` of each other."""
    tree = cKDTree(candidates)
    covered = np.zeros(len(candidates), bool)
    chosen = []
    for i, near in enumerate(tree.query_ball_point(candidates, radius)):
        if not covered[i]:
            chosen.append(i)
            covered[near] = True
    return np.array(chosen, dtype=int)


def pilot_metric(walker, values, weights, variance, seed):
    """The ``Metric`` of the pilot walk's post-impact states (``PILOT_WALKERS`` walkers from the
    gait, ``PILOT_STEPS`` steps each, the terrain values drawn by their weights, seeded
    ``seed``); and the walker-steps it took."""
    rng = np.random.default_rng(seed)
    state, behind = np.repeat(walker.gait[None, :], PILOT_WALKERS, axis=0), np.zeros(PILOT_WALKERS)
    cloud, steps = [], 0
    for _ in range(PILOT_STEPS):
        if not len(state):
            break
        outcome, reached, incline = walker.one_step(state, behind, rng.choice(values, len(state), p=weights))
        steps += len(state)
        ok = outcome == Outcome.COMPLETED
        state, behind = reached[ok], incline[ok]
        cloud.append(np.column_stack((state, behind)))
    Z = np.vstack(cloud) if cloud else np.empty((0, walker.gait.size + 1))
    d = walker.gait.size + 1
    mean = Z.mean(axis=0) if len(Z) else np.zeros(d)
    sd = Z.std(axis=0) if len(Z) > 1 else np.zeros(d)
    sd[sd <= FLAT * (1.0 + np.abs(mean))] = 0.0      # rounding's spread, not the ground's
    if sd.max() == 0.0:                 # nothing spreads (no roughness): plain distances
        return Metric(np.zeros(d), np.ones(d), np.identity(d)), steps
    scale = np.where(sd > FLAT * sd.max(), sd, np.inf)
    spread, axes = np.linalg.eigh(np.cov(((Z - mean) / scale).T))
    spread, axes = spread[::-1], axes[:, ::-1]
    k = int(np.searchsorted(np.cumsum(spread) / spread.sum(), variance - 1e-12)) + 1
    return Metric(mean, scale, axes[:, :k]), steps


def build_chain(walker, values, weights, radius, max_points, variance=0.995, seed=1, progress=None):
    """The chain of ``walker`` (``walkers.RoughWalker``) on the terrain ``values`` with
    ``weights``: distances from the pilot walk (``pilot_metric``, ``variance``, ``seed``), the
    mesh grown to ``radius``, at most ``max_points``. ``progress(points stepped, points)`` after
    each batch of steps."""
    start = time.perf_counter()
    S = len(values)
    metric, pilot = pilot_metric(walker, values, weights, variance, seed)
    gait = np.append(walker.gait, 0.0)
    points = [gait]
    outcome_rows, reached_rows = [], []
    full, stepped = False, 0
    frontier = np.array([0])
    while frontier.size:
        rows = np.repeat(np.array([points[i] for i in frontier]), S, axis=0)
        ahead = np.tile(values, frontier.size)
        out, nxt, inc = [], [], []
        for a in range(0, len(rows), BATCH):
            o, x, d = walker.one_step(rows[a:a + BATCH, :-1], rows[a:a + BATCH, -1], ahead[a:a + BATCH])
            out.append(o), nxt.append(x), inc.append(d)
            if progress:
                progress(stepped + (a + len(o)) // S, len(points))
        stepped += frontier.size
        outcome = np.concatenate(out).reshape(frontier.size, S)
        reached = np.concatenate((np.concatenate(nxt), np.concatenate(inc)[:, None]), axis=1).reshape(frontier.size,
                                                                                                        S, -1)
        outcome_rows.append(outcome), reached_rows.append(reached)
        alive = outcome == Outcome.COMPLETED
        candidates = reached[alive]
        tree = cKDTree(metric(np.array(points)))
        far = candidates[tree.query(metric(candidates))[0] > radius] if len(candidates) else candidates
        new = far[_net(metric(far), radius)] if len(far) else far
        room = max_points - len(points)
        if len(new) > room:
            new, full = new[:room], True
        first = len(points)
        points.extend(new)
        frontier = np.arange(first, len(points))
    return _solve(np.array(points), metric, np.concatenate(outcome_rows), np.concatenate(reached_rows), weights, full,
                  stepped * S + pilot, time.perf_counter() - start)


def _solve(points, metric, outcome, reached, weights, full, walker_steps, seconds):
    """The chain of the stepped mesh: every reached state to its nearest point, then the
    eigenvalue, the quasi-stationary distribution and the MFPTs."""
    N, S = outcome.shape
    alive = outcome == Outcome.COMPLETED
    rows, cols = np.nonzero(alive)
    nearest = cKDTree(metric(points)).query(metric(reached[alive]))[1] if rows.size else np.empty(0, int)
    Q = sparse.csr_matrix((weights[cols], (rows, nearest)), shape=(N, N))
    w = np.broadcast_to(weights, (N, S))
    fall = np.where(alive, 0.0, w).sum(axis=1)
    ends = {Outcome(int(k)).label: np.where(outcome == k, w, 0.0).sum(axis=1) for k in np.unique(outcome[~alive])}
    reachable = np.sort(breadth_first_order(Q, 0, directed=True, return_predecessors=False))
    QR, fR = Q[reachable][:, reachable], fall[reachable]
    if len(reachable) <= DENSE:
        lams, vectors = np.linalg.eig(QR.T.toarray())
        k = int(np.argmax(lams.real))
        lam, phi = float(lams[k].real), np.abs(vectors[:, k].real)
    else:
        lams, vectors = eigs(QR.T.tocsc(), k=1, which="LM", v0=np.ones(len(reachable)))
        lam, phi = float(lams[0].real), np.abs(vectors[:, 0].real)
    phi = phi / phi.sum()
    if fR.sum() == 0.0:
        mfpt = from_gait = None
    else:
        mfpt = 1.0 / float(phi @ fR)
        from_gait = float(spsolve((sparse.identity(len(reachable)) - QR).tocsc(), np.ones(len(reachable)))[0])
    return Chain(points=points, metric=metric, Q=Q, fall=fall, ends=ends, reachable=reachable, lam=lam, phi=phi,
                 mfpt=mfpt, mfpt_from_gait=from_gait, full=full, walker_steps=walker_steps, seconds=seconds)
