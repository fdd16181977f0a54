"""``hybridgait orbit``: the period-one gait of a scenario, its multipliers and its HZD."""

import dataclasses
import json
import sys
from pathlib import Path

from ..sim import walk
from ..sim.vector_field import KERNELS as VECTOR_FIELD_KERNELS
from .common import (CHUNK_SECONDS, Progress, add_command, add_scenario_arguments, compile_first, fail,
                     first_error, out_of_range, scenario_from, unusable_folder)

MAX_WARMUP = 100_000


def register(sub):
    p = add_command(sub, "orbit", "fixed point of the return map, step time, Floquet multipliers, HZD",
                    "Find the period-one gait: walk --warmup steps for a first guess, then Newton's method on the "
                    "return map; print the step time, the pre-impact state, the Floquet multipliers with a "
                    "stability verdict, the hybrid zero dynamics and the static-balance bound. Exit 1, with the "
                    "reason on stderr, when no fixed point is found.",
                    ["hybridgait orbit paper-fig2", "hybridgait orbit grizzle2001 --json",
                     "hybridgait orbit compass-gait --out out"])
    add_scenario_arguments(p)
    p.add_argument("--warmup", type=int, default=20,
                   help=f"steps walked for the first guess, 1 to {MAX_WARMUP} (default 20)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", type=Path, help="write the orbit's phase portrait and the restricted map here")
    p.set_defaults(run=run)


def _signed(v):
    """``v`` to 5 decimals with its sign, with no ``-0.00000``."""
    return f"{v if round(v, 5) else 0.0:+.5f}"


def multiplier_text(m, tiny=1e-9):
    """A multiplier of the JSON (``re``, ``im``, ``abs``): a real one as a real number, a complex
    one with its modulus; an imaginary part below ``tiny`` (relative) is rounding, dropped."""
    if abs(m["im"]) <= tiny * max(1.0, m["abs"]):
        return _signed(m["re"])
    return f"{_signed(m['re'])}{_signed(m['im'])}j (|{m['abs']:.5f}|)"


def text(result):
    d = result.to_dict()
    lines = [f"{d['scenario']}: {d['message']}"]
    if result.converged:
        lines.append(f"step time      {d['step_time']:.6f} s")
        lines.append("pre-impact q   " + " ".join(f"{v:+.6f}" for v in d["pre_impact"]["q"]) + " rad")
        lines.append("pre-impact dq  " + " ".join(f"{v:+.6f}" for v in d["pre_impact"]["dq"]) + " rad/s")
        if d["pre_impact"]["z"]:
            lines.append("integral z     " + " ".join(f"{v:+.3e}" for v in d["pre_impact"]["z"]))
        lines.append("multipliers    " + ", ".join(multiplier_text(m) for m in d["multipliers"]))
        accuracy = f"{d['multiplier_accuracy']:.1e}" if d["multiplier_accuracy"] is not None else "unknown"
        lines.append(f"accuracy       {accuracy} (DP by {d['jacobian']})")
        oe = d["output_error"]
        lines.append(f"distance to Z  {oe['z_delta']:.3e} (theorem's metric), {oe['euclidean']:.3e} (Euclidean)")
    h = d["hzd"]
    lines.append(f"HZD            theta'- {h['pre_impact_dtheta']:.5f} rad/s, step time {h['step_time']:.5f} s, "
                 f"multiplier {h['multiplier']:.5f}" if h else "HZD            none (no restricted map, or no fixed point of it)")
    if d["statics"]:
        lines.append(f"statics        lambda_max {d['statics']['lambda_max_deg']:.2f} deg")
    return "\n".join(l for l in lines if l)


def write_figures(result, scenario, out):
    from ..viz.orbit_figures import orbit_portrait_figure, restricted_map_figure

    out.mkdir(parents=True, exist_ok=True)
    problem = scenario.build().problem
    paths = []
    if result.converged:
        sampled = problem.replace(options=dataclasses.replace(problem.options, sample_dt=0.002))
        w = walk(sampled, result.pre_q, result.pre_dq, 1, phase="pre-impact",
                 z0=result.pre_z if problem.n_states else None)
        if w.trajectory is not None:
            fig = orbit_portrait_figure(w.trajectory, f"{scenario.name}: periodic orbit, step {result.step_time:.4f} s")
            paths.append(out / f"{scenario.name}-orbit.png")
            fig.savefig(paths[-1], dpi=130)
    from ..analysis import HybridZeroDynamics

    hzd = HybridZeroDynamics.of(problem)
    if hzd is not None:
        fig = restricted_map_figure(hzd, hzd.fixed_point(), title=f"{scenario.name}: HZD restricted map")
        paths.append(out / f"{scenario.name}-restricted-map.png")
        fig.savefig(paths[-1], dpi=130)
    return paths


def run(args):
    from ..analysis import find_orbit

    problem = first_error(out_of_range("--warmup", args.warmup, 1, MAX_WARMUP), unusable_folder(args.out))
    if problem:
        return fail(problem)
    scenario = scenario_from(args)
    compile_first(scenario.build().problem, *VECTOR_FIELD_KERNELS)
    with Progress(f"{scenario.name} warm-up", args.warmup) as bar:
        result = find_orbit(scenario, warmup_steps=args.warmup, progress=bar, chunk_seconds=CHUNK_SECONDS)
    print(json.dumps(result.to_dict()) if args.json else text(result))
    if args.out is not None:
        for path in write_figures(result, scenario, args.out):
            if not args.json:
                print(f"wrote {path}")
    if not result.converged:
        print(f"hybridgait: no periodic gait found: {result.message}", file=sys.stderr)
        return 1
    return 0
