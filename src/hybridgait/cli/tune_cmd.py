"""``hybridgait tune``: controller gains (any scenario keys) tuned by CMA-ES for robustness."""

import json
import math
import sys
from pathlib import Path

from ..sim.batch import batch_kernel
from .common import Progress, add_command, compile_first, fail, first_error, out_of_range, ready_folder


def register(sub):
    p = add_command(sub, "tune", "tune a controller (any scenario keys) for robustness",
                    "Search the keys of a tuning file (gains, torso reference, switching angle, ...) by CMA-ES "
                    "for the file's objective (the widest range of unknown true slopes held, the most steps before "
                    "a fall on rough ground, the largest basin of attraction, or the largest fraction of random "
                    "errors of the robot's parameters walked), each candidate judged on a batch of walkers, and "
                    "print the result beside the base scenario's own values. The search state is "
                    "kept in OUT/tune.pkl after every generation: an interrupted run (Ctrl-C, a kill) goes on "
                    "where it stopped; one search at a time per folder. Writes OUT/tune.json and the tuned scenario "
                    "OUT/<name>-tuned.toml.",
                    ["hybridgait tune grizzle-pid-realistic --out out/tune",
                     "hybridgait tune my-tuning.toml --generations 30 --dask tcp://host:8786"])
    p.add_argument("spec", help="a built-in tuning file (grizzle-pid-realistic, paper-pid-mfpt, paper-pid-basin, ...; a "
                                "name it does not know lists them) or a tuning TOML file")
    p.add_argument("--out", type=Path, help="folder for the search state and results (default: out/<name>)")
    p.add_argument("--generations", type=int, help="generations in all (default: the file's cma.generations)")
    p.add_argument("--dask", metavar="ADDRESS", help="judge each generation's candidates on this dask scheduler")
    p.add_argument("--dask-timeout", type=float, default=20.0, metavar="S",
                   help="seconds to reach the scheduler, and again for its first worker (default 20)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=run)


def as_dict(spec, state):
    def judgement(j):
        if spec.objective == "mfpt":
            return {"params": j.params, "value": j.value, "mfpt": j.mfpt, "mfpt_interval": j.mfpt_interval,
                    "walkers": spec.rough["walkers"], "falls": j.falls, "censored": j.held,
                    "walker_steps": j.walker_steps, "steps_fraction": j.steps_fraction, "outcomes": j.outcomes}
        if spec.sweep is not None:
            return {"params": j.params, "value": j.value, "walkers": j.walkers, "converged": j.converged,
                    "walked_every_step": j.held, "steps_fraction": j.steps_fraction, "outcomes": j.outcomes}
        return {"params": j.params, "value": j.value, "interval_deg": j.interval, "width_deg": j.width,
                "held": j.held, "slopes": len(spec.slopes), "steps_fraction": j.steps_fraction,
                "outcomes": j.outcomes}

    return {"name": spec.name, "generations": len(state.history), "population": spec.population,
            "seconds": state.seconds, "baseline": judgement(state.baseline), "best": judgement(state.best),
            "history": [[judgement(j) for j in g] for g in state.history]}


def text(spec, state):
    from ..tuning.tune import interval_text, outcomes_text

    base, best = state.baseline, state.best
    rough, sweep = spec.rough, spec.sweep
    if rough is not None:
        each = (f"{rough['walkers']} walkers on rough ground (sd {math.degrees(rough['roughness']):g} deg) until they "
                f"fall or reach {rough['max_steps']} steps")
    elif sweep is not None:
        each = f"{len(sweep)} walkers x {spec.steps} steps each over {', '.join(sweep.keys)}"
    else:
        each = f"{len(spec.slopes)} slopes x {spec.steps} steps each"
    lines = [f"{spec.name}: {len(state.history)} generations x {spec.population} candidates, {each} "
             f"({state.seconds:.1f} s)", f"{'':24s} {'baseline':>14s} {'tuned':>14s}"]
    for p in spec.parameters:
        lines.append(f"{p.key:24s} {base.params[p.key]:14.6g} {best.params[p.key]:14.6g}")
    if sweep is not None:
        lines.append(f"{'converged':24s} {base.converged:14d} {best.converged:14d}   (of {len(sweep)} walkers)")
        lines.append(f"{'walked every step':24s} {base.held:14d} {best.held:14d}")
    elif rough is None:
        lines.append(f"{'slopes held':24s} {base.held:14d} {best.held:14d}   (of {len(spec.slopes)})")
        lines.append(f"baseline holds {interval_text(base, spec.slopes)}")
        lines.append(f"tuned holds    {interval_text(best, spec.slopes)}")
    else:
        lines.append(f"{'falls':24s} {base.falls:14d} {best.falls:14d}   (of {rough['walkers']} walkers)")
        lines.append(f"baseline MFPT {mfpt_text(base)}")
        lines.append(f"tuned MFPT    {mfpt_text(best)}")
    lines.append(f"baseline walks ended: {outcomes_text(base)}")
    lines.append(f"tuned walks ended:    {outcomes_text(best)}")
    return "\n".join(lines)


def mfpt_text(j):
    """``"76.0 steps [62.1, 94.3] (95%)"``, or what bounds it where no walker fell."""
    if j.mfpt is None:
        low = j.mfpt_interval[0] if j.mfpt_interval else None
        return "no walker fell" + (f" (> {low:.4g} steps at 95%)" if low else "")
    low, high = j.mfpt_interval
    return f"{j.mfpt:.4g} steps [{low:.4g}, {'inf' if high is None else format(high, '.4g')}] (95%)"


def run(args):
    from ..sweeps.lock import folder_lock
    from ..sweeps.runner import connect
    from ..tuning.spec import load_tune
    from ..tuning.tune import tune

    problem = first_error(out_of_range("--generations", args.generations, 1, 10_000),
                          out_of_range("--dask-timeout", args.dask_timeout, 0.001, 3600))
    if problem:
        return fail(problem)
    spec = load_tune(args.spec)
    if args.generations:
        spec = spec.with_generations(args.generations)
    out = args.out or Path("out") / spec.name
    problem = ready_folder(out)
    if problem:
        return fail(problem)
    client = connect(args.dask, args.dask_timeout) if args.dask else None
    if client is None:
        compile_first(spec.base().build(check_start=False, trajectory=False).problem, batch_kernel)
    try:
        with folder_lock(out, "tune"), Progress(spec.name, spec.generations * spec.population, unit="candidate") as bar:
            state = tune(spec, out, client=client, progress=lambda done, total: bar(done))
    finally:
        if client is not None:
            client.close()
    d = as_dict(spec, state)
    (out / "tune.json").write_text(json.dumps(d, indent=1))
    write_tuned(spec, state, out / f"{spec.name}-tuned.toml")
    print(json.dumps(d) if args.json else text(spec, state))
    if not args.json:
        print(f"wrote {out / 'tune.json'}, {out / (spec.name + '-tuned.toml')}", file=sys.stderr)
    return 0


def write_tuned(spec, state, path):
    """The base scenario with the tuned values, as a scenario file."""
    import tomli_w

    scenario = spec.apply(spec.base(), state.best.params)
    data = {}
    for section, values in scenario.data.items():
        target = data
        for part in filter(None, section.split(".")):
            target = target.setdefault(part, {})
        target.update({k: v for k, v in values.items() if v is not None})
    data["name"] = f"{spec.name}-tuned"
    data["description"] = f"{scenario.name} with the values tuned by `hybridgait tune {spec.name}`."
    path.write_text(tomli_w.dumps(data))
