"""The measurements behind each claim of the paper, one function per part.

Each part takes a ``Context`` (a ``map`` over walk tasks that may use worker processes, a
progress callback and the sizes of the studies) and returns a JSON-able dict, which
``reproduce`` caches in the output folder. Sizes are parameters, not constants: the report
prints the ones that were used.
"""

import math

import numpy as np

from ...scenarios import load_scenario
from ...scenarios.profiles import CLEARANCE, FRICTION
from .. import statics
from ..hzd import HybridZeroDynamics
from ..orbit import find_orbit

PARAMS = ("m", "M_H", "M_T", "l", "r")
KINDS = ("geometric-pid", "geometric-pd", "finite-time")
PROFILES = ("ideal", "realistic")
#: each limit of the realistic profile alone (the others ideal), to tell which binds first
LIMITS_ALONE = {
    "friction": {"contact.friction": FRICTION},
    "scuffing": {"contact.scuffing": "fail", "contact.clearance_m": CLEARANCE},
    "actuators": {"limits.profile": "realistic", "contact.friction": "none", "contact.scuffing": "ignore"},
}
#: the walks whose limits are examined one by one: ``(label, scenario, overrides)``
LIMIT_CASES = (("Fig. 3, nominal robot", "paper-fig3", {}), ("Fig. 4, true M_T x1.5", "paper-fig4", {}),
               ("Fig. 5 PID, true 20 deg", "paper-fig5", {}),
               ("Fig. 5 PD, true 20 deg", "paper-fig5", {"controller.kind": "geometric-pd"}),
               ("Fig. 5 finite-time, true 20 deg", "paper-fig5", {"controller.kind": "finite-time"}),
               ("Fig. 6, downhill", "paper-fig6", {}), ("Grizzle et al. 2001", "grizzle2001", {}))


def profile_overrides(profile):
    """The scenario keys of a limits profile (``ideal``: the scenarios' own, the paper's model)."""
    return {} if profile == "ideal" else {"limits.profile": profile}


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


def part_robust_single(ctx, profile="ideal"):
    ctx.progress(f"robustness ({profile}): each parameter x0.5 and x1.5 (paper-fig3 otherwise)")
    cases = [(p, f) for p in PARAMS for f in (0.5, 1.5)]
    tasks = [{"scenario": "paper-fig3", "steps": ctx.steps,
              "overrides": {f"plant.scale.{p}": f, **profile_overrides(profile)}} for p, f in cases]
    return {"profile": profile,
            "cases": [{"param": p, "factor": f, **_brief(w)} for (p, f), w in zip(cases, ctx.map(tasks))]}


def part_robust_random(ctx, profile="ideal"):
    rng = np.random.default_rng(ctx.seed)
    n = ctx.monte_carlo
    ctx.progress(f"robustness ({profile}): {n} random robots, all of {', '.join(PARAMS)} scaled by U(0.5, 1.5), "
                 f"seed {ctx.seed}")
    factors = rng.uniform(0.5, 1.5, size=(n, len(PARAMS)))
    tasks = [{"scenario": "paper-fig3", "steps": ctx.steps,
              "overrides": {**{f"plant.scale.{p}": float(v) for p, v in zip(PARAMS, row)}, **profile_overrides(profile)}}
             for row in factors]
    walks = ctx.map(tasks)
    return {"profile": profile, "seed": ctx.seed, "n": n, "factors": factors.tolist(), "walks": [_brief(w) for w in walks]}


def part_limits_alone(ctx):
    """Each walk of ``LIMIT_CASES`` under each limit of the realistic profile alone, and under
    all of them: which limit ends it, where."""
    ctx.progress("limits: each limit of the realistic profile alone")
    labels = ["ideal", *LIMITS_ALONE, "realistic"]
    settings = [{}, *LIMITS_ALONE.values(), profile_overrides("realistic")]
    tasks = [{"scenario": scenario, "steps": ctx.steps, "overrides": {**overrides, **extra}}
             for _, scenario, overrides in LIMIT_CASES for extra in settings]
    walks = iter(ctx.map(tasks))
    return {"cases": [{"case": label, "limits": {name: _brief(next(walks)) for name in labels}}
                      for label, _, _ in LIMIT_CASES]}


def _brief(w):
    def last(key):
        return w[key][-1] if w.get(key) else None

    def extreme(key, fn):
        values = [v for v in w.get(key, []) if v is not None]
        return fn(values) if values else None

    return {"outcome": w["outcome"], "steps_completed": w["steps_completed"], "end_time": w.get("end_time"),
            "last_step_time": last("step_times"), "last_q_e_max": last("q_e_max"), "last_z_delta": last("z_delta"),
            "step_times": w["step_times"], "q_e_max": w["q_e_max"],
            "max_friction_ratio": extreme("max_friction_ratio", max), "min_normal_force": extreme("min_normal_force", min),
            "peak_torque": extreme("peak_torque", max), "min_foot_height": extreme("min_foot_height", min)}


def scan_task(kind, slope, steps=30, base="paper-fig5", profile="ideal"):
    return {"scenario": base, "steps": steps,
            "overrides": {"controller.kind": kind, "terrain.slope_deg": float(slope), **profile_overrides(profile)}}


def part_slopes(ctx, kind, base="paper-fig5", profile="ideal"):
    """Every true slope of the grid (1 deg) walked for 30 steps by ``kind`` assuming 25 deg
    (``base`` paper-fig5: true M_T x1.5; paper-fig3: the nominal robot) under ``profile``; the
    report reads every interval walked off the whole grid."""
    ctx.progress(f"slope range: {kind} ({base}, {profile})")
    slopes = list(range(ctx.slope_min, ctx.slope_max + 1))
    walks = ctx.map([scan_task(kind, s, ctx.steps, base, profile) for s in slopes])
    return {"kind": kind, "base": base, "profile": profile, "grid_deg": 1, "grid": [ctx.slope_min, ctx.slope_max],
            "walks": {str(s): _brief(w) for s, w in zip(slopes, walks)}}


def part_downhill(ctx):
    ctx.progress("downhill: paper-fig6 on true slopes -5 ... -25 deg")
    slopes = [-5, -10, -15, -20, -25]
    tasks = [{"scenario": "paper-fig6", "steps": ctx.steps, "overrides": {"terrain.slope_deg": float(s)}} for s in slopes]
    tasks.append({"scenario": "paper-fig6", "steps": ctx.steps, "sample_dt": 0.005})
    walks = ctx.map(tasks)
    return {"family": {str(s): _brief(w) for s, w in zip(slopes, walks)}, "fig6": walks[-1]}
