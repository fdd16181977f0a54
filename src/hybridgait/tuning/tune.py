"""CMA-ES over a tuning file's keys, resumable, each candidate judged on a batch of walkers.

The objective of a candidate (``slope_range``): its walkers, one per true slope of the grid
(the controller assuming the base scenario's slope), walk ``steps`` steps
(``simulate_batch``); a walker *holds* when it completes them all. The value is the width in
degrees of the run of consecutive grid slopes that hold around the assumed one (the grid point
nearest to it; zero when that one fails), plus a tie-break smaller than one grid step:
``step (h + s + w) / 4`` with ``h`` the fraction of the grid that holds, ``s`` the mean fraction
of the steps walked and ``w`` the mean time walked as a fraction of ``steps`` x
``simulation.max_step_time``. CMA-ES ranks candidates, so only the order matters: the tie-break
orders candidates that all fail (at once, or a little later) and so gives the search a slope
where the range alone is flat.

The objective ``mfpt``: the candidate's walkers (``objective.walkers``, walker ``i`` on the
random ground of seed ``seed + i``, the same grounds for every candidate) start on its gait and
walk until they fall or reach the cap (``metastability.walkers``); the value is the steps walked
per fall with one fall added, ``S / (F + 1)``: Monte Carlo's MFPT estimate made finite where no
walker falls (a candidate with no gait on its plane is worth 0).

The objectives ``basin`` and ``parameter_errors``: the candidate's walkers are a sweep
(``TuneSpec.walkers``: the sweep tables under [objective], the candidate's scenario as its
base, the same offsets or draws for every candidate), walked in memory
(``sweeps.runner.sweep_rows``); a walker *counts* when it converges to a gait (``basin``: the
sweep's status ``converged``, its offsets taken around the candidate's own settled gait) or
walks every step (``parameter_errors``: status ``converged`` or ``walked``). The value is the
fraction of the ``N`` walkers that count plus a tie-break below one walker's worth,
``(c + (h / N + s) / 3) / N`` with ``c`` the walkers that count, ``h`` those that walked every
step and ``s`` the mean fraction of the steps walked (a candidate whose base does not settle on
a gait, for a basin, is worth 0).

CMA-ES (Hansen's ``cma`` package) searches the keys scaled to ``[0, 1]`` (log or linear),
starting at the base scenario's values with step ``sigma``; it maximizes the value (minimizes its
negative). After each generation the search state (the strategy, NumPy's global random state
that pycma draws from, the history) is written to ``OUT/tune.pkl``; a run finds it there and
goes on from the last finished generation, so an interrupted run loses only the generation in
flight and a resumed run is the run it would have been (a checkpoint of another tuning file is
refused, never overwritten; ``--generations`` may grow between runs). The generations' candidates run one
after another on the local cores (each a threaded batch), or all at once on a Dask cluster.
"""

import os
import pickle
from collections import Counter
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..outcomes import Outcome
from ..simulate import simulate_batch
from .spec import TuneError

CHECKPOINT = "tune.pkl"


@dataclass
class Judgement:
    """A candidate's value and what it is made of."""

    params: dict
    value: float
    interval: tuple | None      # (low, high) deg of the run that holds around the assumed slope
    width: float                # deg: that run's grid points times the grid step
    held: int                   # grid slopes held
    steps_fraction: float       # mean fraction of the steps walked
    outcomes: dict              # how the walkers ended: {outcome label: count} over the grid
    mfpt: float | None = None   # objective mfpt: Monte Carlo's estimate (None: no fall)
    mfpt_interval: tuple | None = None      # its 95% interval (steps; high None: unbounded)
    falls: int = 0
    walker_steps: int = 0
    converged: int = 0          # objectives basin, parameter_errors: walkers converged to a gait
    walkers: int = 0            # ... of these


def judge(spec, params):
    """The ``Judgement`` of the candidate ``params`` ({key: value})."""
    if spec.objective == "mfpt":
        return _judge_mfpt(spec, params)
    if spec.sweep is not None:
        return _judge_sweep(spec, params)
    base = spec.apply(spec.base(), params)
    scenarios = [base.with_overrides({"terrain.slope_deg": s}) for s in spec.slopes]
    result = simulate_batch(scenarios, steps=spec.steps)
    held = result.outcome == Outcome.COMPLETED
    slopes = np.array(spec.slopes)
    step = slopes[1] - slopes[0] if len(slopes) > 1 else 1.0
    centre = int(np.argmin(np.abs(slopes - base["controller.slope_deg"])))
    interval, width = None, 0.0
    if held[centre]:
        lo = hi = centre
        while lo > 0 and held[lo - 1]:
            lo -= 1
        while hi < len(held) - 1 and held[hi + 1]:
            hi += 1
        interval, width = (float(slopes[lo]), float(slopes[hi])), float((hi - lo + 1) * step)
    fraction = float(np.mean(result.steps_completed / spec.steps))
    walked = np.minimum(1.0, result.end_time / (spec.steps * base["simulation.max_step_time"]))
    value = width + step * (float(np.mean(held)) + fraction + float(np.mean(walked))) / 4.0
    return Judgement(params=params, value=value, interval=interval, width=width, held=int(held.sum()),
                     steps_fraction=fraction, outcomes=dict(Counter(result.outcome_names)))


def _judge_mfpt(spec, params):
    from ..metastability.first_passage import FirstPassage
    from ..metastability.spec import MetastabilityError
    from ..metastability.walkers import RoughWalker

    rough = spec.rough
    try:
        walker = RoughWalker(spec.rough_ground(params))
    except MetastabilityError:
        return Judgement(params=params, value=0.0, interval=None, width=0.0, held=0, steps_fraction=0.0,
                         outcomes={"no_gait": rough["walkers"]})
    walks = walker.monte_carlo(rough["roughness"], 0, rough["walkers"], rough["max_steps"])
    tally = FirstPassage(rough["walkers"], int(walks.fell.sum()), int(walks.steps.sum()), {})
    return Judgement(params=params, value=tally.steps / (tally.falls + 1), interval=None, width=0.0,
                     held=tally.censored, steps_fraction=float(np.mean(walks.steps / rough["max_steps"])),
                     outcomes=dict(Counter(Outcome(int(o)).label for o in walks.outcome)), mfpt=tally.mfpt,
                     mfpt_interval=tally.interval(0.95), falls=tally.falls, walker_steps=tally.steps)


def _judge_sweep(spec, params):
    from ..sweeps.runner import sweep_rows
    from ..sweeps.spec import SweepError

    n = spec.candidate_walkers
    try:
        rows = sweep_rows(spec.walkers(params))
    except SweepError:          # a basin's centre: the candidate does not settle on a gait
        return Judgement(params=params, value=0.0, interval=None, width=0.0, held=0, steps_fraction=0.0,
                         outcomes={"no_gait": n}, walkers=n)
    converged = sum(r["status"] == "converged" for r in rows)
    held = sum(r["status"] in ("converged", "walked") for r in rows)
    fraction = float(np.mean([r["steps_completed"] / spec.steps for r in rows]))
    count = converged if spec.objective == "basin" else held
    return Judgement(params=params, value=(count + (held / n + fraction) / 3) / n, interval=None, width=0.0,
                     held=held, steps_fraction=fraction, outcomes=dict(Counter(r["outcome"] for r in rows)),
                     converged=converged, walkers=n)


@dataclass
class TuneState:
    digest: str
    es: object
    random_state: tuple
    baseline: Judgement
    history: list = field(default_factory=list)      # per generation: a list of Judgements
    seconds: float = 0.0

    @property
    def best(self):
        return max((j for g in self.history for j in g), key=lambda j: j.value, default=self.baseline)


def _candidate(spec, u):
    return {p.key: p.value(min(max(float(v), 0.0), 1.0)) for p, v in zip(spec.parameters, u)}


def _save(state, out):
    tmp = out / (CHECKPOINT + ".tmp")
    tmp.write_bytes(pickle.dumps(state))
    os.replace(tmp, out / CHECKPOINT)


def _start(spec, out):
    import cma

    path = out / CHECKPOINT
    if path.is_file():
        try:
            state = pickle.loads(path.read_bytes())
            digest = state.digest
        except Exception:      # noqa: BLE001 - whatever the bytes are, they are not ours
            raise TuneError(f"{path}: not a tuning checkpoint (delete it to start afresh)") from None
        if digest != spec.digest():
            raise TuneError(f"{path} holds the search of another tuning file (or of this one before it changed): "
                            "give another --out, or delete it to start afresh")
        np.random.set_state(state.random_state)
        return state
    baseline = spec.baseline()
    u0 = [p.unit(baseline[p.key]) for p in spec.parameters]
    es = cma.CMAEvolutionStrategy(u0, spec.sigma, {"bounds": [0.0, 1.0], "popsize": spec.population,
                                                   "seed": spec.seed, "verbose": -9})
    state = TuneState(digest=spec.digest(), es=es, random_state=np.random.get_state(),
                      baseline=judge(spec, baseline))
    _save(state, out)
    return state


def tune(spec, out, client=None, progress=None):
    """Run (or go on with) the search of ``spec`` in the folder ``out``; returns the ``TuneState``.

    ``client``: a ``distributed.Client`` to judge each generation's candidates on; ``progress(done,
    total)`` after each candidate judged (``done`` counts candidates over all generations)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    state = _start(spec, out)
    total = spec.generations * spec.population
    while len(state.history) < spec.generations:
        began = time.perf_counter()
        U = state.es.ask()
        candidates = [_candidate(spec, u) for u in U]
        done = len(state.history) * spec.population
        if client is not None:
            judged = client.gather(client.map(judge, [spec] * len(candidates), candidates, pure=False))
        else:
            judged = []
            for c in candidates:
                judged.append(judge(spec, c))
                if progress is not None:
                    progress(done + len(judged), total)
        state.es.tell(U, [-j.value for j in judged])
        state.history.append(judged)
        state.random_state = np.random.get_state()
        state.seconds += time.perf_counter() - began
        _save(state, out)
        if client is not None and progress is not None:
            progress(done + len(judged), total)
    return state


def outcomes_text(j):
    """``"completed x13, stance_foot_slips x18"``: how the walkers of a judgement ended."""
    return ", ".join(f"{label} x{count}" for label, count in sorted(j.outcomes.items(), key=lambda kv: -kv[1]))


def interval_text(j, slopes):
    """The range held, as text; an end at the grid's edge as ``<= -10`` (the range may go on).

    For example ``"-10 .. 0 deg (11 slopes of the grid, 1 deg apart)"``, ``"0 deg only (one slope
    of the grid)"``."""
    if j.interval is None:
        return "none (the assumed slope does not hold)"
    lo, hi = j.interval
    count = int(np.searchsorted(slopes, hi + 1e-9) - np.searchsorted(slopes, lo - 1e-9))
    if count == 1:
        return f"{lo:g} deg only (one slope of the grid)"
    low = f"<= {lo:g}" if lo == slopes[0] else f"{lo:g}"
    high = f">= {hi:g}" if hi == slopes[-1] else f"{hi:g}"
    return f"{low} .. {high} deg ({count} slopes of the grid, {(hi - lo) / (count - 1):g} deg apart)"
