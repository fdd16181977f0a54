"""``hybridgait metastability``: how many steps a walker survives on rough ground."""

import json
import sys
from pathlib import Path

from .common import Progress, add_command, compile_first, fail, out_of_range, ready_folder


def register(sub):
    p = add_command(sub, "metastability", "mean first-passage time on rough ground: steps before a fall",
                    "Walk a scenario's walker on random ground (from each footfall a ray whose slope, or level, "
                    "is drawn i.i.d.) at each roughness of a metastability file, and measure the mean "
                    "first-passage time (MFPT, steps before a fall, the fatal one included) twice: by Monte "
                    "Carlo (walkers until they fall or reach the cap; the censored ones used, a confidence "
                    "interval) and by the Markov chain over a mesh of the post-impact states (Byl and Tedrake "
                    "2009; its resolution error from a mesh twice as coarse). An infinite MFPT (no fall "
                    "reachable, or none seen) is said as such. Results are kept in OUT/metastability.json as "
                    "they come: an interrupted run goes on where it stopped. Writes OUT/mfpt.json, "
                    "OUT/mfpt.png and OUT/quasi-stationary.png.",
                    ["hybridgait metastability rimless-wheel-rough --out out/rough",
                     "hybridgait metastability paper-pid-rough --set controller.kind=geometric-pd --out out/pd-rough",
                     "hybridgait metastability my-study.toml --json --dask tcp://host:8786"])
    p.add_argument("spec", help="a built-in metastability file (rimless-wheel-rough, paper-pid-rough, ...) or a "
                                "metastability TOML file")
    p.add_argument("--out", type=Path, help="folder for the results (default: out/<name>)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="set a key of the walker's scenario, e.g. --set controller.kind=geometric-pd (repeatable; "
                        "over the file's [set])")
    p.add_argument("--dask", metavar="ADDRESS", help="walk Monte Carlo's batches of walkers on this dask scheduler "
                                                     "(the Markov chain runs here)")
    p.add_argument("--dask-timeout", type=float, default=20.0, metavar="S",
                   help="seconds to reach the scheduler, and again for its first worker (default 20)")
    p.add_argument("--json", action="store_true", help="print the rows as one JSON list instead of the table")
    p.set_defaults(run=run)


def _steps(v, interval=None):
    if v is None:
        return "infinite"
    text = f"{v:.4g}"
    if interval and interval[0] is not None:
        text += f" [{interval[0]:.4g}, {'inf' if interval[1] is None else format(interval[1], '.4g')}]"
    return text


def text(spec, rows):
    unit = spec.unit
    lines = [f"{spec.name}: {spec.base().name}, random {spec.vary} ({spec.distribution}, mean "
             f"{spec.shown(spec.mean):g} {unit}), measured from the {spec.frame} frame",
             f"{'roughness':>10s}  {'MFPT, Monte Carlo':>28s}  {'MFPT, Markov chain':>28s}  {'from gait':>9s}  "
             f"{'mesh':>6s}  ends"]
    for r in rows:
        mesh = f"{r['mesh_points']}{'+' if r['mesh_full'] else ''}"
        ends = ", ".join(f"{k} {v}" for k, v in sorted(r["ends_monte_carlo"].items(), key=lambda kv: -kv[1]))
        lines.append(f"{r['roughness']:8g} {unit:3s} {_steps(r['mfpt_monte_carlo'], r['mfpt_monte_carlo_interval']):>28s}"
                     f"  {_steps(r['mfpt_markov'], r['mfpt_markov_interval']):>28s}  "
                     f"{_steps(r['mfpt_markov_from_gait']):>9s}  {mesh:>6s}  {ends or '-'}")
    lines.append(f"Monte Carlo: {rows[0]['walkers']} walkers, capped at {spec.max_steps} steps, "
                 f"{spec.confidence:.0%} intervals, from the gait; Markov: quasi-stationary, +- the difference from a "
                 "mesh twice as coarse, and from the gait"
                 + ("; mesh+: the mesh reached markov.max_points" if any(r["mesh_full"] for r in rows) else ""))
    return "\n".join(lines)


def run(args):
    import numpy as np

    from ..scenarios import parse_override
    from ..metastability.run import run_metastability
    from ..metastability.spec import load_metastability
    from ..sim.batch import batch_kernel
    from ..viz.metastability_figures import mfpt_figure, quasi_stationary_figure

    refused = out_of_range("--dask-timeout", args.dask_timeout, 0.001, 3600)
    if refused:
        return fail(refused)
    spec = load_metastability(args.spec, dict(parse_override(s) for s in args.overrides))
    out = args.out or Path("out") / spec.name
    refused = ready_folder(out)
    if refused:
        return fail(refused)
    from ..sweeps.lock import folder_lock
    from ..sweeps.runner import connect

    problem = spec.base().build(check_start=False, trajectory=False).problem
    compile_first(problem, batch_kernel)
    client = connect(args.dask, args.dask_timeout) if args.dask else None
    with folder_lock(out, "metastability"):
        bar = {}        # the bar of the stage under way: (label, Progress)

        def progress(k, what, done, total):
            label = f"{spec.shown(spec.roughness[k]):g} {spec.unit}: {what}"
            if bar.get("label") != label:
                if bar:
                    bar["bar"].__exit__()
                bar.update(label=label, bar=Progress(label, total, unit="point" if "markov" in what else "walker"))
            bar["bar"].bar.total = total
            bar["bar"](done)

        try:
            rows = run_metastability(spec, out, progress, client)
        finally:
            if bar:
                bar["bar"].__exit__()
            if client is not None:
                client.close()
    (out / "mfpt.json").write_text(json.dumps(rows, indent=1))
    mfpt_figure(rows, out / "mfpt.png", f"{spec.name}: steps before a fall")
    panels = []
    for k, r in enumerate(rows):
        saved = np.load(out / f"chain-{k}.npz")
        panels.append((f"{r['roughness']:g} {r['unit']}", saved["points"], saved["phi"]))
    quasi_stationary_figure(panels, problem.n, out / "quasi-stationary.png")
    print(json.dumps(rows) if args.json else text(spec, rows))
    if not args.json:
        print(f"wrote {out / 'mfpt.json'}, {out / 'mfpt.png'}, {out / 'quasi-stationary.png'}", file=sys.stderr)
    return 0
