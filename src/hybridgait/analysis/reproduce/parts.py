"""The measurements behind each claim of the paper, one function per part.

Each part takes a ``Context`` (a ``map`` over walk tasks that may use worker processes, a
progress callback and the sizes of the studies) and returns a JSON-able dict, which
``reproduce`` caches in the output folder. Sizes are parameters, not constants: the report
prints the ones that were used.
"""

import math

import numpy as np

from ...scenarios import load_scenario
from .. import statics
from ..hzd import HybridZeroDynamics
from ..orbit import find_orbit

PARAMS = ("m", "M_H", "M_T", "l", "r")
KINDS = ("geometric-pid", "geometric-pd", "finite-time")


def part_statics(ctx):
    sc = load_scenario("paper-fig4")
    robot = sc.nominal_model()
    refs = statics.torso_refs_for_slope(robot, 25 * math.pi / 180)
    return {"lambda_max_deg": math.degrees(statics.lambda_max(robot)),
            "k": statics.balance_ratio_bound(robot),
            "torso_refs_25_deg": [math.degrees(v) for v in refs]}


def _orbit_dict(scenario, warmup, max_iter=12):
    r = find_orbit(scenario, warmup_steps=warmup, max_iter=max_iter)
    d = r.to_dict()
    d["spectral_radius"] = r.spectral_radius
    return d


def part_fig2(ctx, metric):
    overrides = {"controller.metric": metric}
    sc = load_scenario("paper-fig2").with_overrides(overrides)
    ctx.progress(f"fig2 ({metric} metric): walking {ctx.fig2_steps} steps")
    walk, = ctx.map([{"scenario": "paper-fig2", "overrides": overrides, "steps": ctx.fig2_steps,
                      "sample_dt": 0.005}])
    ctx.progress(f"fig2 ({metric} metric): walking {ctx.long_steps} steps")
    long, = ctx.map([{"scenario": "paper-fig2", "overrides": overrides, "steps": ctx.long_steps}])
    ctx.progress(f"fig2 ({metric} metric): orbit")
    orbit = _orbit_dict(sc, ctx.orbit_warmup, ctx.newton_iter)
    setup = sc.build()
    hzd = {}
    for projection in ("momentum", "velocity"):
        h = HybridZeroDynamics.of(setup.problem, projection)
        fp = h.fixed_point()
        hzd[projection] = None if fp is None else {**fp.to_dict(), "delta": fp.delta, "v_zero": fp.v_zero}
    return {"metric": metric, "walk": walk, "long_walk": _brief(long), "orbit": orbit, "hzd": hzd}


def part_grizzle(ctx):
    ctx.progress("grizzle2001: orbit")
    return {"orbit": _orbit_dict(load_scenario("grizzle2001"), 20)}


def part_fig3_fig4(ctx):
    ctx.progress("figs 3-4: nominal and M_T x1.5, and the other reading of x^-(0)")
    tasks = [{"scenario": "paper-fig3", "steps": ctx.steps, "sample_dt": 0.005},
             {"scenario": "paper-fig4", "steps": ctx.steps, "sample_dt": 0.005},
             {"scenario": "paper-fig3", "steps": ctx.steps, "phase": "pre-impact"},
             {"scenario": "paper-fig4", "steps": ctx.steps, "phase": "pre-impact"},
             {"scenario": "paper-fig6", "steps": ctx.steps, "phase": "swing"},
             {"scenario": "paper-fig4", "steps": ctx.steps, "overrides": {"controller.integral_at_impact": "reset"}},
             {"scenario": "paper-fig4", "steps": ctx.steps, "overrides": {"controller.metric": "paper"}},
             {"scenario": "paper-fig3", "steps": ctx.steps, "overrides": {"controller.metric": "paper"}}]
    keys = ["fig3", "fig4", "fig3_pre_impact", "fig4_pre_impact", "fig6_swing", "fig4_reset", "fig4_paper",
            "fig3_paper"]
    return dict(zip(keys, ctx.map(tasks)))


def part_robust_single(ctx):
    ctx.progress("robustness: each parameter x0.5 and x1.5 (paper-fig3 otherwise)")
    cases = [(p, f) for p in PARAMS for f in (0.5, 1.5)]
    tasks = [{"scenario": "paper-fig3", "steps": ctx.steps, "overrides": {f"plant.scale.{p}": f}} for p, f in cases]
    return {"cases": [{"param": p, "factor": f, **_brief(w)} for (p, f), w in zip(cases, ctx.map(tasks))]}


def part_robust_random(ctx):
    rng = np.random.default_rng(ctx.seed)
    n = ctx.monte_carlo
    ctx.progress(f"robustness: {n} random robots, all of {', '.join(PARAMS)} scaled by U(0.5, 1.5), seed {ctx.seed}")
    factors = rng.uniform(0.5, 1.5, size=(n, len(PARAMS)))
    tasks = [{"scenario": "paper-fig3", "steps": ctx.steps,
              "overrides": {f"plant.scale.{p}": float(v) for p, v in zip(PARAMS, row)}} for row in factors]
    walks = ctx.map(tasks)
    return {"seed": ctx.seed, "n": n, "factors": factors.tolist(), "walks": [_brief(w) for w in walks]}


def _brief(w):
    return {"outcome": w["outcome"], "steps_completed": w["steps_completed"],
            "last_step_time": w["step_times"][-1] if w["step_times"] else None,
            "last_q_e_max": w["q_e_max"][-1] if w["q_e_max"] else None,
            "last_z_delta": w["z_delta"][-1] if w["z_delta"] else None,
            "step_times": w["step_times"], "q_e_max": w["q_e_max"]}


def scan_task(kind, slope, steps=30, base="paper-fig5"):
    return {"scenario": base, "steps": steps,
            "overrides": {"controller.kind": kind, "plant.slope_deg": float(slope)}}


def part_slopes(ctx, kind, base="paper-fig5"):
    """True slopes (1 deg grid) walked for 30 steps by ``kind`` assuming 25 deg (``base``
    paper-fig5: true M_T x1.5; paper-fig3: the nominal robot), scanned outwards from 25 deg
    until the first failure on each side (a range with holes would be under-reported)."""
    ctx.progress(f"slope range: {kind} ({base})")
    results = {}

    def scan(direction):
        s = 25
        while ctx.slope_min <= s <= ctx.slope_max:
            batch = [s + direction * i for i in range(ctx.jobs) if ctx.slope_min <= s + direction * i <= ctx.slope_max]
            for slope, w in zip(batch, ctx.map([scan_task(kind, b, ctx.steps, base) for b in batch])):
                results[slope] = _brief(w)
            failed = [b for b in batch if results[b]["outcome"] != "completed"]
            if failed:
                return
            s = batch[-1] + direction

    scan(+1)
    scan(-1)
    ok = sorted(s for s, w in results.items() if w["outcome"] == "completed")
    return {"kind": kind, "base": base, "grid_deg": 1, "grid": [ctx.slope_min, ctx.slope_max], "walks": {str(k): v for k, v in sorted(results.items())},
            "range_deg": [ok[0], ok[-1]] if ok else None}


def part_downhill(ctx):
    ctx.progress("downhill: paper-fig6 on true slopes -5 ... -25 deg")
    slopes = [-5, -10, -15, -20, -25]
    tasks = [{"scenario": "paper-fig6", "steps": ctx.steps, "overrides": {"plant.slope_deg": float(s)}} for s in slopes]
    tasks.append({"scenario": "paper-fig6", "steps": ctx.steps, "sample_dt": 0.005})
    walks = ctx.map(tasks)
    return {"family": {str(s): _brief(w) for s, w in zip(slopes, walks)}, "fig6": walks[-1]}
