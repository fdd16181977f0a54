"""hybridgait benchmarks: one command, one table of ratios, everything measured in this run.

    python benchmarks/run.py            # about 5 minutes on 2 cores
    python benchmarks/run.py --quick    # smaller SciPy and diffrax subsets

1. One walker, 30 steps of the paper's Fig. 4 set-up (``scenario.paper_fig4``): the compiled
   walk ``hybridgait.walk`` (the fastest of its methods, Dopri5, BDF or the exponential method,
   for each target) against
   SciPy ``solve_ivp`` (RK45, DOP853, LSODA) driving the same model in NumPy
   (``numpy_walker.py``), each at the loosest tolerance (of 1e-5, 1e-6, ...) that brings its
   error against a tight reference below the target (``accuracy.py``); the table gives the
   tolerance and error reached.
2. 2,000 walkers, initial states perturbed (angles +-0.5 deg, rates +-2 %), 30 steps each:
   walkers per second of ``walk_batch`` against a loop of the best SciPy method and against
   diffrax (JAX, Dopri5, vmap over walkers), the last two estimated on subsets.
3. Time to the first result in a fresh process, numba's cache empty and filled.
4. A basin's walkers: 2,000 of the built-in sweep ``basin-4d-paper-fig2`` (the 4-D basin of the
   Fig. 2 gait), walked up to 100 steps by the full run and with early exit at the orbit's
   contraction ball (``analysis.contraction``); walkers per second, the classification compared
   walker by walker, and what the 10^6-walker basin takes at that rate (the sweep itself:
   ``hybridgait sweep basin-4d-paper-fig2 --max-walkers 1048576``); the same by the exponential
   method.
5. numbalsoda's LSODA (``numbalsoda_phases.py``; it has no events) over the walk's 30 swing
   phases from the reference post-impact states for the reference step times, at matched
   phase error, against the faster compiled method on the same phases; and the cost of its
   right-hand side per call.
6. The cost of one closed-loop evaluation (``swing_kernels.kernel_ns``: the three-link walker's
   and RABBIT's, generated for the robot as walks run it, ``sim.fused``; beside it the generic
   one, ``swing.swing_rhs``, with its controller's torque apart), and for each target and compiled method the
   walk of row 1 counted in evaluations (``swing_kernels.walk_evaluations``) and its time per
   evaluation; against the floor ``100 ns x the fewest evaluations``.
7. The default ``method = "auto"`` (``SimulationOptions.integration``) against Dopri5 at the
   same tolerances: the walk's error and time.

Wall-clock times from ``time.perf_counter``; the best of several runs where a run is short.
"""

import argparse
import dataclasses
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from accuracy import TOLERANCES, loosest_meeting, timed, timed_alternately, walk_error  # noqa: E402
from scenario import STEPS, options, paper_fig4, pre_states  # noqa: E402
from scipy_walk import scipy_walk  # noqa: E402

from hybridgait import walk  # noqa: E402
from hybridgait.outcomes import Outcome  # noqa: E402
from hybridgait.sim.batch import walk_batch, walk_batch_rows  # noqa: E402

TARGETS = (1e-6, 1e-8)
SCIPY_METHODS = ("RK45", "DOP853", "LSODA")
COMPILED_METHODS = ("dopri5", "bdf", "exponential")
BATCH = 2000
BASIN_SAMPLE = 2000

FIRST_RESULT = """
import time; t0 = time.perf_counter()
import sys; sys.path.insert(0, {here!r})
from scenario import paper_fig4, STEPS
from hybridgait import kernel, walk
problem, q0, dq0 = paper_fig4()
kernel.compile_all(problem.kernels())      # as the command line does: its kernels on every core
r = walk(problem, q0, dq0, STEPS)
assert r.outcome == "completed"
print(time.perf_counter() - t0)
"""


def machine():
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy
    text = (f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python "
            f"{platform.python_version()}, numba {numba.__version__}, SciPy {scipy.__version__}")
    try:
        from importlib.metadata import version
        text += f", JAX {version('jax')} / diffrax {version('diffrax')}"
    except Exception:   # not installed
        pass
    return text


def compiled_run(walker, method):
    problem, q0, dq0 = walker
    problems = {}

    def run(rtol):
        if rtol not in problems:
            problems[rtol] = problem.replace(options=options(rtol, method))
        r = walk(problems[rtol], q0, dq0, STEPS)
        return r.step_times(), pre_states(r)
    return run


def compiled_by_method(walker, reference):
    """For each compiled method, ``{target: (rtol, error, seconds)}`` at its loosest tolerance
    meeting each target; for each target the methods' walks timed in turn (best of 7)."""
    found = {method: loosest_meeting(compiled_run(walker, method), reference, TARGETS)
             for method in COMPILED_METHODS}
    for target in TARGETS:
        methods = [m for m in COMPILED_METHODS if target in found[m]]
        runs = [lambda run=compiled_run(walker, m), rtol=found[m][target][0]: run(rtol) for m in methods]
        for m, (seconds, _) in zip(methods, timed_alternately(runs, 7)):
            found[m][target] = found[m][target][:2] + (seconds,)
    return found


def fastest_compiled(by_method):
    """For each target, ``(method, rtol, error, seconds)`` of the faster compiled method."""
    best = {}
    for method, found in by_method.items():
        for target, (rtol, err, seconds) in found.items():
            if target not in best or seconds < best[target][3]:
                best[target] = (method, rtol, err, seconds)
    return best


def cost_rows(walker, by_method):
    """Row 6: one evaluation of the closed loop (the three-link walker's and RABBIT's), and for
    each target and compiled method the walk's evaluations and its time per evaluation, against
    100 ns times the fewest evaluations."""
    from scenario import rabbit
    from swing_kernels import GENERIC, RHS, TORQUE, kernel_ns, walk_evaluations

    rows = []
    for label, (p, q, dq) in (("the three-link walker (geometric PID, the paper's metric)", walker),
                              ("RABBIT (5 links, 4 actuators, input-output PD)", rabbit())):
        x = p.initial_state(q, dq)
        rhs_ns, generic_ns, torque_ns = (kernel_ns(p, k, x) for k in (RHS, GENERIC, TORQUE))
        rows.append((f"6. one closed-loop evaluation, {label}", f"{rhs_ns:.0f} ns (generated for the robot)",
                     f"generic: {generic_ns:.0f} ns (controller {torque_ns:.0f} ns, plant {generic_ns - torque_ns:.0f} ns)",
                     generic_ns / rhs_ns))
    problem, q0, dq0 = walker
    for target in TARGETS:
        evaluations = {}
        for method, found in by_method.items():
            if target not in found:
                continue
            rtol, _, seconds = found[target]
            p = problem.replace(options=options(rtol, method))
            evaluations[method] = walk_evaluations(p, q0, dq0, walk(p, q0, dq0, STEPS))
            rows.append((f"   one walker, 30 steps, error <= {target:.0e}, {method}",
                         f"{seconds * 1e3:.1f} ms (rtol {rtol:.0e}): {evaluations[method]:,} evaluations, "
                         f"{seconds / evaluations[method] * 1e9:.0f} ns of walk per evaluation", "", None))
        fewest = min(evaluations, key=evaluations.get)
        floor = 100e-9 * evaluations[fewest]
        fastest = min(by_method[m][target][2] for m in evaluations)
        rows.append((f"   100 ns x the fewest evaluations ({fewest}), error <= {target:.0e}", f"{floor * 1e3:.2f} ms",
                     f"the faster walk: {fastest * 1e3:.1f} ms, {fastest / floor:.0f}x that", None))
    return rows


def scipy_run(walker, method):
    problem, q0, dq0 = walker
    x0 = problem.initial_state(q0, dq0)

    def run(rtol):
        times, states, _ = scipy_walk(problem, x0, STEPS, method, rtol, rtol / 10)
        return times, states
    return run


def perturbed_walkers(count, problem=None, seed=1):
    """``(problem, q0, dq0)`` of the Fig. 4 walker first, then ``count - 1`` with perturbed
    initial states, all sharing one ``problem`` (the Fig. 4 problem unless given)."""
    fig4, q0, dq0 = paper_fig4()
    problem = fig4 if problem is None else problem
    rng = np.random.default_rng(seed)
    walkers = [(problem, q0, dq0)]
    for _ in range(count - 1):
        walkers.append((problem, q0 + np.radians(rng.uniform(-0.5, 0.5, 3)), dq0 * (1 + rng.uniform(-0.02, 0.02, 3))))
    return walkers


def basin_walkers(count, seed=2):
    """``(problem, x0, ball, total)``: ``count`` walkers drawn from the built-in sweep
    ``basin-4d-paper-fig2`` (its problem, the initial states its runner gives them and the
    orbit's contraction ball) and the sweep's size."""
    from hybridgait.analysis.contraction import ContractionBall
    from hybridgait.scenarios import Scenario
    from hybridgait.sweeps import load_sweep
    from hybridgait.sweeps.evaluate import offset_start, start_lists
    from hybridgait.sweeps.runner import base_data, orbit_ball, settle_gait

    spec = load_sweep("basin-4d-paper-fig2", max_walkers=None)
    scenario = Scenario(base_data(spec, settle_gait(spec)))
    problem = scenario.build().problem
    problem = problem.replace(options=dataclasses.replace(problem.options, sample_dt=None))
    lists = start_lists(scenario)
    idx = np.sort(np.random.default_rng(seed).choice(len(spec), count, replace=False))
    x0 = np.array([problem.initial_state(*scenario.start_state(problem, *offset_start(lists, v)))
                   for v in spec.sample_values(idx)])
    return problem, x0, ContractionBall.from_dict(orbit_ball(spec)), len(spec)


def basin_rows(count=BASIN_SAMPLE, steps=100):
    """``count`` walkers of the built-in 4-D basin of the Fig. 2 gait (``basin_walkers``),
    walked ``steps`` steps by the full run and with early exit: walkers/s, and whether both
    classify every walker alike; and with early exit by the exponential method at the sweep's
    tolerance (its walk errs about as much as BDF's there), classified against the full run."""
    problem, x0, ball, total = basin_walkers(count)
    full_s, full = timed(lambda: walk_batch_rows(problem, x0, steps, pre_impact=True), 1)
    early_s, early = timed(lambda: walk_batch_rows(problem, x0, steps, pre_impact=True, ball=ball), 1)
    exponential = problem.replace(options=dataclasses.replace(problem.options, method="exponential"))
    walk_batch_rows(exponential, x0[:2], 2, pre_impact=True)       # compiles or loads the method
    expo_s, expo = timed(lambda: walk_batch_rows(exponential, x0, steps, pre_impact=True, ball=ball), 1)

    def same(run):
        reached = run.outcome == Outcome.REACHED_ORBIT
        return int(np.sum(np.where(reached, Outcome.COMPLETED, run.outcome) == full.outcome)), int(reached.sum())

    (same_early, reached_early), (same_expo, reached_expo) = same(early), same(expo)
    rtol = problem.options.rtol
    return [(f"4. basin of the Fig. 2 gait ({count} of basin-4d-paper-fig2's {total:,} walkers, <= {steps} steps, "
             f"bdf {rtol:.0e}): walkers/s",
             f"{count / early_s:.0f}/s with early exit ({reached_early} reached the ball, "
             f"{early.steps_completed.mean():.1f} steps each; {same_early} of {count} classified as the full run)",
             f"full run: {count / full_s:.0f}/s ({full.steps_completed.mean():.1f} steps each)", full_s / early_s),
            ("   the 10^6-walker basin at this rate (batches alone, no table)",
             f"{total / (count / early_s) / 60:.0f} min", "", None),
            (f"   the same by the exponential method, rtol {rtol:.0e}, early exit",
             f"{count / expo_s:.0f}/s ({reached_expo} reached the ball; {same_expo} of {count} classified as "
             f"BDF's full run; the 10^6 walkers: {total / (count / expo_s) / 60:.0f} min)",
             f"bdf: {count / early_s:.0f}/s", early_s / expo_s)]


def auto_rows(walker, reference, tolerances=(1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)):
    """Row 7: the default ``method = "auto"`` against Dopri5 at the same ``rtol`` (``atol = rtol / 10``):
    the walk's error and time, best of 7 runs taken in turn."""
    from hybridgait import SimulationOptions

    problem, q0, dq0 = walker
    rows = []
    for rtol in tolerances:
        auto, dopri5 = (problem.replace(options=SimulationOptions(rtol=rtol, atol=rtol / 10, method=method))
                        for method in ("auto", "dopri5"))
        (s0, r0), (s1, r1) = timed_alternately([lambda p=p: walk(p, q0, dq0, STEPS) for p in (auto, dopri5)], 7)
        e0, e1 = (walk_error(r.step_times(), pre_states(r), reference) for r in (r0, r1))
        m0, rtol0, _ = auto.options.integration(auto.fast_modes)
        rows.append((f"7. method auto, rtol {rtol:.0e}" if rtol == tolerances[0] else f"   rtol {rtol:.0e}",
                     f"{s0 * 1e3:.1f} ms, err {e0:.1e} ({m0} at rtol {rtol0:.0e})",
                     f"dopri5: {s1 * 1e3:.1f} ms, err {e1:.1e}", s1 / s0))
    return rows


def fresh_process(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", FIRST_RESULT.format(here=str(HERE))], env=env, check=True,
                         capture_output=True, text=True)
    return time.perf_counter() - t, float(out.stdout.split()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller SciPy and diffrax subsets")
    args = parser.parse_args()
    scipy_subset, diffrax_subset = (4, 16) if args.quick else (10, 64)
    rows = []
    walker = paper_fig4()
    print(f"machine: {machine()}", flush=True)

    # 0. reference and warm-up (compiles or loads the cache)
    problem, q0, dq0 = walker
    tight = walk(problem.replace(options=options(1e-13)), q0, dq0, STEPS)
    reference = (tight.step_times(), np.array(pre_states(tight)))
    check = walk(problem.replace(options=options(1e-12)), q0, dq0, STEPS)
    print(f"reference: compiled Dopri5 at rtol 1e-13; it moves by "
          f"{walk_error(check.step_times(), pre_states(check), reference):.1e} at rtol 1e-12", flush=True)

    # 1. one walker
    by_method = compiled_by_method(walker, reference)
    ours = fastest_compiled(by_method)
    best_scipy, best_scipy_by_method = {}, {}
    for method in SCIPY_METHODS:
        theirs = loosest_meeting(scipy_run(walker, method), reference, TARGETS)
        best_scipy_by_method[method] = {target: seconds for target, (_, _, seconds) in theirs.items()}
        for target in TARGETS:
            if target not in theirs:
                rows.append((f"1. one walker, 30 steps, error <= {target:.0e}", "",
                             f"SciPy {method}: not reached by rtol {TOLERANCES[-1]:.0e}", None))
                continue
            (m0, r0, e0, s0), (r1, e1, s1) = ours[target], theirs[target]
            rows.append((f"1. one walker, 30 steps, error <= {target:.0e}",
                         f"{s0 * 1e3:.1f} ms ({m0}, rtol {r0:.0e}, err {e0:.1e})",
                         f"SciPy {method}: {s1:.2f} s (rtol {r1:.0e}, err {e1:.1e})", s1 / s0))
            if target not in best_scipy or s1 < best_scipy[target][1]:
                best_scipy[target] = (method, s1, r1)
        print(f"  SciPy {method} done", flush=True)

    # 2. batch, at the looser target
    target = TARGETS[0]
    method, rtol = ours[target][:2]
    walkers = perturbed_walkers(BATCH, problem.replace(options=options(rtol, method)))
    walk_batch(walkers[:4], STEPS)   # warm-up
    seconds, batch = timed(lambda: walk_batch(walkers, STEPS), 2)
    one_core, _ = timed(lambda: walk_batch(walkers[:200], STEPS, workers=1), 1)
    walked = int(np.sum(batch.steps_completed == STEPS))
    ours_rate = BATCH / seconds
    rows.append((f"2. {BATCH} walkers x 30 steps, error <= {target:.0e}: walkers/s",
                 f"{ours_rate:.0f}/s ({method}; {walked} walked 30 steps; 1 thread: {200 / one_core:.0f}/s)",
                 "", None))
    scipy_method, _, scipy_rtol = best_scipy[target]
    scipy_seconds, _ = timed(lambda: [scipy_walk(p, p.initial_state(q, dq), STEPS, scipy_method, scipy_rtol,
                                                 scipy_rtol / 10)
                                      for p, q, dq in walkers[:scipy_subset]], 1)
    scipy_rate = scipy_subset / scipy_seconds
    rows.append(("   vs a SciPy loop", f"{ours_rate:.0f}/s",
                 f"SciPy {scipy_method} loop (rtol {scipy_rtol:.0e}), {scipy_subset} walkers: {scipy_rate:.2f}/s",
                 ours_rate / scipy_rate))
    if target in best_scipy_by_method["RK45"]:
        rk45_rate = 1.0 / best_scipy_by_method["RK45"][target]
        rows.append(("   vs a loop of solve_ivp's default, RK45", f"{ours_rate:.0f}/s",
                     f"one walker's time in row 1: {rk45_rate:.2f}/s", ours_rate / rk45_rate))
    print("  SciPy loop done", flush=True)
    try:
        from diffrax_walk import diffrax_walk_batch, make_walk
        dx_rtol = loosest_meeting(compiled_run(walker, "dopri5"), reference, (target,))[target][0]
        step = make_walk(problem, dx_rtol, dx_rtol / 10)
        x0 = np.array([p.initial_state(q, dq) for p, q, dq in walkers[:diffrax_subset]])
        diffrax_walk_batch(step, x0, STEPS)   # compiles for this batch shape
        dx_seconds, (times, states) = timed(lambda: diffrax_walk_batch(step, x0, STEPS), 1)
        dx_err = walk_error(times[0], states[0], reference)
        dx_rate = diffrax_subset / dx_seconds
        rows.append(("   vs diffrax (JAX CPU, Dopri5, vmap)", f"{ours_rate:.0f}/s",
                     f"diffrax, rtol {dx_rtol:.0e} (err {dx_err:.1e}), {diffrax_subset} walkers: {dx_rate:.1f}/s",
                     ours_rate / dx_rate))
    except ImportError as exc:
        rows.append(("   vs diffrax", "", f"not installed ({exc.name}): pip install -r benchmarks/requirements.txt",
                     None))
    print("  diffrax done", flush=True)

    # 3. fresh processes
    with tempfile.TemporaryDirectory() as cache:
        cold, cold_inside = fresh_process(cache)
        warm, warm_inside = fresh_process(cache)
    rows.append(("3. first result in a fresh process, cache empty", f"{cold:.1f} s", "", None))
    rows.append(("   first result in a fresh process, cache filled", f"{warm:.2f} s",
                 f"({warm_inside:.2f} s of it after the interpreter started)", None))

    # 4. a basin's walkers: early exit at the gait's contraction ball against the full run
    rows.extend(basin_rows())

    # 5. numbalsoda (compiled LSODA, no events) on the reference phases
    try:
        from numbalsoda_phases import phase_rows
        rows.extend(phase_rows(problem, tight, problem.initial_state(q0, dq0), TARGETS, TOLERANCES))
    except ImportError as exc:
        rows.append(("5. numbalsoda", "", f"not installed ({exc.name}): apt-get install gfortran, then "
                     "pip install -r benchmarks/requirements.txt", None))

    # 6. the cost of an evaluation, and the evaluations of a walk
    rows.extend(cost_rows(walker, by_method))

    # 7. the default method per tolerance
    rows.extend(auto_rows(walker, reference))

    print()
    print("| measurement | hybridgait | baseline | ratio |")
    print("|---|---|---|---|")
    for what, mine, base, ratio in rows:
        print(f"| {what} | {mine} | {base} | {'' if ratio is None else f'{ratio:.0f}x'} |")


if __name__ == "__main__":
    main()
