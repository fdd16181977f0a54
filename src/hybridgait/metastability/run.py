"""A metastability study, roughness by roughness: Monte Carlo in batches of walkers, then the
Markov chain and its coarse twin, each result kept in ``OUT/metastability.json`` as soon as it
is done (Monte Carlo's tally after every batch), so that a run stopped at any point (Ctrl-C, a
kill) goes on where it stopped and loses at most the batch or the chain it was in. The file
holds the study's digest: a folder of another study is refused, not mixed in.
"""

import hashlib
import json
import math
import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..outcomes import Outcome
from .first_passage import FirstPassage
from .markov import build_chain, terrain_values
from .spec import MetastabilityError
from .walkers import MC_BATCH, RoughWalker

STATE = "metastability.json"


def digest(spec):
    """What a stored result must match to be used: the study but its name and description, and
    the scenario's content (not only its name)."""
    d = {k: v for k, v in asdict(spec).items() if k not in ("name", "description")}
    d["base"] = spec.base().data
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _load(path, key):
    if not path.exists():
        return {"digest": key, "rows": {}}
    try:
        state = json.loads(path.read_text())
    except (OSError, ValueError):
        raise MetastabilityError(f"{path}: not a metastability state file (delete it to start again)") from None
    if state.get("digest") != key:
        raise MetastabilityError(f"{path.parent} holds the results of another study (or of this one before an "
                                 "edit): use another --out folder, or delete it")
    return state


def _save(path, state):
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(state, indent=1))
    os.replace(tmp, path)


def _finite(v):
    return None if v is None or not math.isfinite(v) else float(v)


def _chain_row(chain):
    return {"mfpt": _finite(chain.mfpt), "mfpt_from_gait": _finite(chain.mfpt_from_gait), "eigenvalue": chain.lam,
            "points": len(chain.points), "reachable": len(chain.reachable), "full": chain.full,
            "walker_steps": chain.walker_steps, "seconds": chain.seconds, "ends": chain.quasi_stationary_ends}


def row_of(spec, roughness, entry):
    """The result row of one roughness (what ``--json`` prints)."""
    mc = FirstPassage(**entry["monte_carlo"])
    fine, coarse = entry["markov"], entry["markov_coarse"]
    if fine["mfpt"] is None or coarse["mfpt"] is None:
        error = None if fine["mfpt"] == coarse["mfpt"] else math.inf
    else:
        error = abs(fine["mfpt"] - coarse["mfpt"])
    interval = None if fine["mfpt"] is None or error is None else \
        [max(1.0, fine["mfpt"] - error), _finite(fine["mfpt"] + error)]
    low, high = mc.interval(spec.confidence)
    return {"roughness": spec.shown(roughness), "unit": spec.unit,
            "mfpt_monte_carlo": mc.mfpt, "mfpt_monte_carlo_interval": [low, high], "confidence": spec.confidence,
            "walkers": mc.walkers, "falls": mc.falls, "censored": mc.censored, "cap": spec.max_steps,
            "ends_monte_carlo": mc.ends,
            "mfpt_markov": fine["mfpt"], "mfpt_markov_interval": interval, "mfpt_markov_error": _finite(error),
            "mfpt_markov_coarse": coarse["mfpt"], "mfpt_markov_from_gait": fine["mfpt_from_gait"],
            "mesh_points": fine["points"], "mesh_points_coarse": coarse["points"], "mesh_full": fine["full"],
            "ends_markov": fine["ends"],
            "walker_steps_monte_carlo": mc.steps, "walker_steps_markov": fine["walker_steps"] + coarse["walker_steps"],
            "seconds_monte_carlo": entry["seconds_monte_carlo"],
            "seconds_markov": fine["seconds"] + coarse["seconds"]}


def monte_carlo_batch(spec, roughness, first, walker=None):
    """The tally (``FirstPassage``) of Monte Carlo's walkers ``first`` to ``first + MC_BATCH - 1``
    (fewer at the end) of ``spec`` at ``roughness``: a task that runs anywhere (a Dask worker
    settles the gait itself)."""
    walks = (walker or RoughWalker(spec)).monte_carlo(roughness, first, min(MC_BATCH, spec.walkers - first),
                                                      spec.max_steps)
    labels, counts = np.unique(walks.outcome[walks.fell], return_counts=True)
    return FirstPassage(len(walks.steps), int(walks.fell.sum()), int(walks.steps.sum()),
                        {Outcome(int(o)).label: int(c) for o, c in zip(labels, counts)})


def _monte_carlo(spec, roughness, missing, walker, client):
    """``(first, tally)`` of each missing batch as it is done: here in order, or on ``client``'s
    Dask cluster (a few batches ahead per worker, so that memory stays bounded)."""
    if client is None:
        for first in missing:
            yield first, monte_carlo_batch(spec, roughness, first, walker)
        return
    from distributed import as_completed

    ahead = 2 * max(1, len(client.scheduler_info().get("workers", {})))
    todo = iter(missing)
    futures = {client.submit(monte_carlo_batch, spec, roughness, f, pure=False): f for f in
               [f for _, f in zip(range(ahead), todo)]}
    pending = as_completed(list(futures))
    try:
        for future in pending:
            yield futures.pop(future), future.result()
            nxt = next(todo, None)
            if nxt is not None:
                new = client.submit(monte_carlo_batch, spec, roughness, nxt, pure=False)
                futures[new] = nxt
                pending.add(new)
    finally:
        for future in futures:
            future.cancel()


def run_metastability(spec, out, progress=None, client=None):
    """Run (or go on with) ``spec`` in the folder ``out`` (which must exist), Monte Carlo's batches
    on ``client`` (a ``distributed.Client``) where given. ``progress(roughness index, what, done,
    total)`` as it goes. Returns one row per roughness (``row_of``); the fine
    chain's reachable mesh points and quasi-stationary distribution of roughness ``k`` go to
    ``OUT/chain-k.npz`` (``points``, ``phi``)."""
    path = Path(out) / STATE
    key = digest(spec)
    state = _load(path, key)
    walker = None
    for k, roughness in enumerate(spec.roughness):
        name = repr(spec.shown(roughness))
        entry = state["rows"].setdefault(name, {"monte_carlo": asdict(FirstPassage(0, 0, 0, {})), "batches": [],
                                                "seconds_monte_carlo": 0.0})
        missing = [first for first in range(0, spec.walkers, MC_BATCH) if first not in set(entry["batches"])]
        if missing or "markov" not in entry or "markov_coarse" not in entry:
            walker = walker or RoughWalker(spec)
        start = time.perf_counter()
        for first, tally in _monte_carlo(spec, roughness, missing, walker, client):
            if progress:
                progress(k, "monte carlo", entry["monte_carlo"]["walkers"], spec.walkers)
            entry["monte_carlo"] = asdict(FirstPassage(**entry["monte_carlo"]).plus(tally))
            entry["batches"].append(first)
            entry["seconds_monte_carlo"] += time.perf_counter() - start
            start = time.perf_counter()
            _save(path, state)
        for label, radius, samples in (("markov", spec.radius, spec.samples),
                                       ("markov_coarse", 2 * spec.radius, spec.samples // 2 | 1)):
            if label in entry:
                continue
            values, weights = terrain_values(spec.distribution, spec.relative_mean(walker.plane), roughness, samples,
                                             spec.span)
            chain = build_chain(walker, values, weights, radius, spec.max_points, spec.variance, spec.seed,
                                (lambda done, total, label=label: progress(k, label.replace("_", " "), done, total))
                                if progress else None)
            entry[label] = _chain_row(chain)
            if label == "markov":
                np.savez(Path(out) / f"chain-{k}.npz", points=chain.points[chain.reachable], phi=chain.phi)
            _save(path, state)
    return [row_of(spec, r, state["rows"][repr(spec.shown(r))]) for r in spec.roughness]
