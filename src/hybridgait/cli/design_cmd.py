"""``hybridgait design``: a periodic gait on the hybrid zero dynamics, written as a scenario."""

import json
import sys
from pathlib import Path

from ..sim.vector_field import KERNELS as VECTOR_FIELD_KERNELS
from .common import add_command, compile_first, fail, first_error, unusable_folder

ANIMATED_STEPS = 6


def register(sub):
    p = add_command(sub, "design", "design a periodic gait (Bezier virtual constraints) within the limits",
                    "Find impact-invariant Bezier virtual constraints whose hybrid zero dynamics walk periodically "
                    "at a target speed or step length, within the torque, joint-speed and friction limits of the "
                    "scenario's profile, with a swing-foot clearance at mid-step, minimizing the integral of "
                    "squared torque (or, on the zero dynamics, the cost of transport) per metre, from the first "
                    "guess the file gives; "
                    "or, for a walker without actuators, its passive gait. Two methods: SLSQP on the hybrid zero "
                    "dynamics, or direct collocation of the full dynamics with IPOPT and exact derivatives. "
                    "Writes the designed scenario, its orbit and multipliers, figures and an animation. "
                    "Exit 1 when no feasible gait is found, naming the constraint that binds.",
                    ["hybridgait design rabbit-walk --out rabbit",
                     "hybridgait design rabbit-walk --method collocation",
                     "hybridgait design compass-gait-passive --json",
                     "hybridgait design my-robot-design.toml --out out --json"])
    p.add_argument("spec", help="a built-in design (rabbit-walk, paper-robot-walk, compass-gait-passive) or a "
                                "design file: a scenario with "
                                "a [design] section")
    p.add_argument("--out", type=Path, help="write the scenario, figures, animation and data into this folder")
    p.add_argument("--method", metavar="{zero-dynamics,collocation}",
                   help="collocation: Legendre-Gauss-Radau collocation of the full dynamics with IPOPT and exact "
                        "derivatives; zero-dynamics: SLSQP over the Bezier outputs, the step integrated on the hybrid "
                        "zero dynamics (default: the file's design.method, else collocation: on RABBIT, from the "
                        "file's guess and 20 perturbed ones, it reached its best gait from all 21 in a median 16 "
                        "iterations, SLSQP from 14 in a median 55; benchmarks/design.py)")
    p.add_argument("--verbose", action="store_true", help="print the solver's own log (IPOPT's, for collocation)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    p.set_defaults(run=run)


def summary(result, spec, orbit=None, walk=None):
    method = spec.settings["method"]
    d = {"design": spec.name, "method": method, "converged": result.converged, "message": result.message,
         "iterations": result.iterations, "evaluations": result.evaluations, "seconds": result.seconds,
         "binding": {"constraint": result.binding[0], "violation": result.binding[1]}}
    g = result.gait if result.gait is not None else result.collocation   # on Z, or the passive gait
    if g is None:
        return d
    foot = g.force + getattr(g, "held_force", 0.0)      # the whole stance foot's (its toe's and a held heel's)
    d.update(cost_kind=spec.settings["cost"], cost=result.cost, speed=g.speed, step_length=g.step_length,
             step_time=g.step_time, peak_torque=float(abs(g.u).max(initial=0.0)),
             peak_joint_rate=float(abs(g.joint_rate).max(initial=0.0)),
             max_friction_ratio=float(max(abs(foot[:, 0]) / foot[:, 1])),
             min_normal_force=float(foot[:, 1].min()), mid_step_clearance=float(g.foot[g.mid_step, 1]))
    if result.gait is not None:
        d.update(hzd_multiplier=g.multiplier, pre_impact_dtheta=g.dtheta_minus, theta_plus=float(g.theta[0]),
                 theta_minus=float(g.theta[-1]))
    if result.collocation is not None:
        c = result.collocation
        d["collocation"] = {"scheme": spec.settings["scheme"], "intervals": spec.settings["intervals"],
                            "points": len(c.t), "step_time": c.step_time,
                            "pre_impact": {"q": c.x[-1, :c.n].tolist(), "dq": c.x[-1, c.n:].tolist()}}
    if orbit is not None:
        d["orbit"] = orbit.to_dict()
    if walk is not None:      # the designed scenario walked (a fall is shown as such)
        d["walk"] = {"outcome": walk.outcome, "steps": len(walk.steps), "limits": walk.limits,
                     "headline": walk.headline()}
    return d


def text(d):
    lines = [f"{d['design']}: {d['message']} ({d['seconds']:.1f} s, {d['evaluations']} evaluations)"]
    if "speed" in d:
        lines += [f"speed          {d['speed']:.4f} m/s, step length {d['step_length']:.4f} m, "
                  f"step time {d['step_time']:.4f} s",
                  f"peak torque    {d['peak_torque']:.2f} N m, peak joint rate {d['peak_joint_rate']:.2f} rad/s",
                  f"stance foot    largest |F_t|/F_n {d['max_friction_ratio']:.3f}, smallest F_n "
                  f"{d['min_normal_force']:.1f} N",
                  f"clearance      {d['mid_step_clearance'] * 1000:.1f} mm at mid-step",
                  f"cost           {d['cost']:.4g} ({d['cost_kind']})"]
    if "hzd_multiplier" in d:
        lines.append(f"HZD multiplier {d['hzd_multiplier']:.5f}")
    if "walk" in d:
        lines.append(f"walk           {d['walk']['headline']} (limits: {d['walk']['limits']})")
    if "orbit" in d:
        o = d["orbit"]
        mu = ", ".join(f"{m['abs']:.4f}" for m in o["multipliers"][:4])
        more = f" (+{len(o['multipliers']) - 4} smaller)" if len(o["multipliers"]) > 4 else ""
        lines.append(f"orbit          {o['message']}" + (f"; |multipliers| {mu}{more}" if mu else ""))
    return "\n".join(lines)


def run(args):
    from contextlib import nullcontext

    from ..sweeps.lock import folder_lock

    problem = first_error(unusable_folder(args.out))
    if problem:
        return fail(problem)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    with folder_lock(args.out, "design") if args.out is not None else nullcontext():   # one design a folder
        return _design(args)


def _design(args):
    from ..design.collocation.design import collocate
    from ..design.solve import DesignError, solve
    from ..design.spec import load_design
    from ..scenarios import ScenarioError

    spec = load_design(args.spec, method=args.method)

    def progress(k, cost, binding):
        if not args.json and not args.verbose:
            print(f"iteration {k}: cost {cost:.6g}, most violated: {binding[0]} ({binding[1]:.2e})",
                  file=sys.stderr, flush=True)

    try:
        if spec.settings["method"] == "collocation":
            result = collocate(spec, progress=progress, verbose=args.verbose)
        else:
            design, x0 = spec.problem()
            result = solve(design, x0, spec.settings["max_iterations"], progress=progress)
    except DesignError as exc:
        raise ScenarioError(f"design: {exc}") from None
    orbit = walk = None
    if result.converged and args.out is not None:
        orbit, walk = write_design(spec, result, args.out, quiet=args.json)
    d = summary(result, spec, orbit, walk)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "design.json").write_text(json.dumps(d, indent=1))
    print(json.dumps(d) if args.json else text(d))
    if not result.converged:
        print(f"hybridgait: {spec.name}: {result.message}", file=sys.stderr)
        return 1
    return 0


def write_design(spec, result, out, quiet=False):
    """Write the designed scenario, its walk's figures and data, the design figure and an
    animation into ``out``; returns its orbit and its walk."""
    import tomli_w

    from ..analysis import find_orbit
    from ..scenarios import Scenario
    from ..simulate import simulate
    from ..viz.animation import write_animation
    from ..viz.design_figures import designed_gait_figure
    from ..viz.export import write_walk

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{spec.name}.toml"
    data = spec.designed(result)
    path.write_text(tomli_w.dumps(data))
    scenario = Scenario(data, str(path))
    compile_first(scenario.build().problem, *VECTOR_FIELD_KERNELS)
    orbit = find_orbit(scenario)
    walk = simulate(scenario, trajectory=True)
    paths = [path, *write_walk(walk, scenario, out)]
    gait = result.gait if result.gait is not None else result.collocation
    fig = designed_gait_figure(gait, scenario.limits(), result.domain_outputs or result.outputs)
    fig.savefig(out / "designed_gait.png", dpi=130)
    paths.append(out / "designed_gait.png")
    short = simulate(scenario, steps=ANIMATED_STEPS, trajectory=True)
    paths += write_animation(short, scenario.plant_model(), out / "walk.gif", fps=20.0, mp4=False, title=spec.name)
    if not quiet:
        for p in paths:
            print(f"wrote {p}", file=sys.stderr)
    return orbit, walk
