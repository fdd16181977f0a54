"""A million-walker basin of attraction of the Fig. 2 gait, with early exit at its contraction ball.

    python benchmarks/basin.py [--per-axis 32] [--out basin-out] [--steps 100] [--figure PNG]

The walkers start on the switching surface ``q1 = 15 deg`` at the gait's pre-impact state
``x*`` (``find_orbit("paper-fig2")``: geometric PID, identity metric, 25 deg uphill) offset on a
4-D grid of ``per_axis^4`` points (32: 1,048,576 walkers): the torso ``q3`` by +-30 deg and the
rates ``q1'``, ``q2'``, ``q3'`` by +-1, +-1, +-2 rad/s; ``q2`` and the integral states stay
the gait's. Each walks by BDF at ``rtol = 1e-6`` (``atol = 1e-7``) until it falls (or fails
otherwise), enters the gait's contraction ball (``analysis.contraction``: outcome
``reached_orbit``) or has walked ``--steps`` steps. ``walk_batch_rows`` walks them in chunks of
``--chunk`` walkers on all cores; after each chunk the outcomes and step counts go to
``OUT/basin.npz`` (so a second run resumes where an interrupted one stopped; Ctrl-C stops
after the chunk in flight, about a second). The figure: for each pair of axes, the fraction of
walkers that reached the gait over the other two.
"""

import argparse
import dataclasses
import resource
import signal
import sys
import time
from pathlib import Path

import numpy as np

from hybridgait.analysis.contraction import contraction_ball
from hybridgait.analysis.orbit import find_orbit
from hybridgait.outcomes import Outcome
from hybridgait.scenarios import load_scenario
from hybridgait.sim.batch import walk_batch_rows

#: the grid's axes: (name, state index, half width, unit, to state units)
AXES = (("q3 offset", 2, 30.0, "deg", np.pi / 180), ("q1' offset", 3, 1.0, "rad/s", 1.0),
        ("q2' offset", 4, 1.0, "rad/s", 1.0), ("q3' offset", 5, 2.0, "rad/s", 1.0))


def gait():
    """``(problem, x*, ball)``: the Fig. 2 gait's problem walked by BDF at 1e-6, its pre-impact
    state and its contraction ball."""
    scenario = load_scenario("paper-fig2")
    orbit = find_orbit(scenario)
    problem = scenario.build().problem
    problem = problem.replace(options=dataclasses.replace(problem.options, rtol=1e-6, atol=1e-7, method="bdf",
                                                          sample_dt=None))
    center = np.concatenate((orbit.pre_q, orbit.pre_dq, orbit.pre_z))
    return problem, center, contraction_ball(problem, center)


def grid_states(center, per_axis, indices):
    """The initial states of the walkers ``indices`` of the grid (row-major, first axis slowest)."""
    values = [np.linspace(-w, w, per_axis) * scale for _, _, w, _, scale in AXES]
    coords = np.unravel_index(indices, (per_axis,) * len(AXES))
    x0 = np.tile(center, (len(indices), 1))
    for (_, j, _, _, _), v, c in zip(AXES, values, coords):
        x0[:, j] += v[c]
    return x0


def figure(outcome, per_axis, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    reached = (outcome == Outcome.REACHED_ORBIT).reshape((per_axis,) * len(AXES))
    pairs = [(a, b) for a in range(len(AXES)) for b in range(a + 1, len(AXES))]
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.5), constrained_layout=True)
    for ax, (a, b) in zip(axes.ravel(), pairs):
        other = tuple(k for k in range(len(AXES)) if k not in (a, b))
        frac = reached.mean(axis=other)
        wa, wb = AXES[a][2], AXES[b][2]
        im = ax.imshow(frac.T, origin="lower", extent=(-wa, wa, -wb, wb), aspect="auto", vmin=0, vmax=1,
                       cmap="viridis")
        ax.plot(0, 0, "r+", ms=10)
        ax.set_xlabel(f"{AXES[a][0]} ({AXES[a][3]})")
        ax.set_ylabel(f"{AXES[b][0]} ({AXES[b][3]})")
    fig.colorbar(im, ax=axes, shrink=0.8, label="fraction of walkers that reach the gait")
    fig.suptitle(f"Basin of the Fig. 2 gait: {outcome.size:,} walkers on the switching surface "
                 f"({reached.mean():.1%} reach it; + the gait)")
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-axis", type=int, default=32)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--chunk", type=int, default=2048)
    ap.add_argument("--out", type=Path, default=Path("basin-out"))
    ap.add_argument("--figure", type=Path, default=None)
    args = ap.parse_args()
    N = args.per_axis ** len(AXES)
    args.out.mkdir(parents=True, exist_ok=True)
    table = args.out / "basin.npz"

    began = time.perf_counter()
    problem, center, ball = gait()
    print(f"gait and its contraction ball ({time.perf_counter() - began:.1f} s): radius {ball.radius:g} (|.|_L), "
          f"the linearization's factor {ball.rate:.4f}, the worst sampled {ball.worst:.4f} <= {ball.bound:.4f} "
          f"({ball.samples} samples)", flush=True)

    if table.is_file():
        saved = np.load(table)
        if saved["outcome"].size != N:
            sys.exit(f"{table}: holds {saved['outcome'].size} walkers, this grid has {N}: choose another --out")
        outcome, steps, done = saved["outcome"].copy(), saved["steps"].copy(), saved["done"].copy()
    else:
        outcome, steps, done = np.zeros(N, np.int8), np.zeros(N, np.int16), np.zeros(N, bool)
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    todo = np.flatnonzero(~done)
    print(f"{N:,} walkers, {todo.size:,} to walk, up to {args.steps} steps each", flush=True)
    began, walked = time.perf_counter(), 0
    for start in range(0, todo.size, args.chunk):
        part = todo[start:start + args.chunk]
        batch = walk_batch_rows(problem, grid_states(center, args.per_axis, part), args.steps, pre_impact=True,
                                ball=ball)
        outcome[part], steps[part], done[part] = batch.outcome, batch.steps_completed, True
        walked += part.size
        np.savez(table, outcome=outcome, steps=steps, done=done)
        rate = walked / (time.perf_counter() - began)
        print(f"\r{done.sum():,} / {N:,} walkers, {rate:.0f} walkers/s, about "
              f"{(N - done.sum()) / rate / 60:.1f} min left", end="", file=sys.stderr, flush=True)
        if stop:
            print(f"\ninterrupted: {done.sum():,} walkers stored in {table}; run again to resume", file=sys.stderr)
            return 130
    seconds = time.perf_counter() - began
    print(file=sys.stderr)
    counts = {Outcome(k).label: int(c) for k, c in enumerate(np.bincount(outcome, minlength=len(Outcome))) if c}
    print(f"walked {walked:,} walkers in {seconds:.1f} s: {walked / max(seconds, 1e-9):.0f} walkers/s; "
          f"steps per walker {steps.mean():.2f}; peak resident memory "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    print("outcomes:", counts)
    if args.figure is not None:
        figure(outcome, args.per_axis, args.figure)
        print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
