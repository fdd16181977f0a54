"""``hybridgait sweep``: run (or finish) a sweep, with a progress bar on stderr; write its
table and maps; print the headline."""

import argparse
import json
import os
import sys
from pathlib import Path

from ..scenarios.profiles import PROFILES
from ..sim.batch import batch_kernel
from ..sweeps import builtin_sweeps, load_sweep, run_sweep
from ..sweeps.budget import MAX_WALKERS, estimate
from ..sweeps.lock import folder_lock
from ..sweeps.report import summarize, write_figures
from ..sweeps.store import stored_rows
from ..sweeps.runner import DASK_TIMEOUT, check_options, connect, dask_workers
from .common import add_command, compile_first, fail, unusable_folder


def register(sub):
    p = add_command(sub, "sweep", "run a sweep (grid or seeded random samples of scenarios) into a table and maps",
                    "Walk every sample of a sweep file (axes over scenario keys, seeded random draws) into "
                    "OUT/sweep.sqlite, then draw its maps and print the headline. The size and an estimate of "
                    "time and memory are printed first; a sweep above --max-walkers is refused. An interrupted "
                    "sweep (Ctrl-C, a kill) resumes where it stopped; one sweep at a time per folder.",
                    ["hybridgait sweep --list",
                     "hybridgait sweep tiny --out out/tiny",
                     "hybridgait sweep uphill-torso-mass --limits realistic --workers 2",
                     "hybridgait sweep my-sweep.toml --dask tcp://scheduler:8786"])
    p.add_argument("spec", nargs="?", help=f"a sweep TOML file or a built-in sweep ({', '.join(builtin_sweeps())})")
    p.add_argument("--out", type=Path, help="folder for sweep.sqlite and the maps (default: out/<sweep name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores; 1: in this process)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the chunks on this dask.distributed scheduler instead")
    p.add_argument("--dask-timeout", type=float, default=DASK_TIMEOUT, metavar="S",
                   help=f"seconds to reach the scheduler, and again for its first worker (default {DASK_TIMEOUT:g})")
    p.add_argument("--max-walkers", type=int, default=MAX_WALKERS, metavar="N",
                   help=f"refuse a sweep of more than N walkers (default {MAX_WALKERS:,}); a sweep that would "
                        "not fit in this machine's memory is refused whatever N")
    p.add_argument("--chunk-size", type=int, help="samples per chunk (default: from the sweep's size)")
    p.add_argument("--no-maps", action="store_true", help="do not draw the maps")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction,
                   help="a progress bar on stderr (default: only where stderr is a terminal)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--limits", choices=PROFILES,
                   help="run every sample under this limits profile (its table and maps go to "
                        "out/<sweep name>-<profile>); default: the sweep's own")
    p.add_argument("--list", action="store_true", help="list the built-in sweeps and exit")
    p.set_defaults(run=run)


class Bar:
    """The progress bar: tqdm on stderr (``enabled`` None: only where stderr is a terminal), resumed
    runs starting from the rows already there. Its rate counts from the first rows stored (the
    workers' start is not walking)."""

    def __init__(self, name, enabled=None):
        self.name, self.enabled, self.bar, self.timing = name, enabled, None, False

    def __call__(self, p):
        if self.enabled is False:
            return
        if self.bar is None:
            from tqdm import tqdm

            tqdm.monitor_interval = 0      # no monitor thread: nothing of its own to say at a Ctrl-C
            self.bar = tqdm(total=p.total, initial=p.done, desc=self.name, unit="walker", file=sys.stderr,
                            dynamic_ncols=True, smoothing=0.05,
                            disable=None if self.enabled is None else False)
            self.timing = p.done > p.initial
        elif not self.timing and p.done > self.bar.n:
            self.bar.reset(total=p.total)            # the clock restarts here, from these rows
            self.bar.initial = self.bar.n = self.bar.last_print_n = p.done
            self.bar.refresh()
            self.timing = True
        self.bar.update(p.done - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _ranges(summary):
    lines = []
    h = summary.get("holding")
    if h and "parameter" not in h:      # the slope alone
        lines.append(f"true slopes held (walked all {summary['steps']} steps) around the assumed "
                     f"{h['assumed_slope_deg']:g} deg, and what ends the walks just beyond each end:")
        for panel, e in h["panels"].items():
            r = e["around"]
            lines.append(f"  {panel:16s} " + (f"{r[0]:g} to {r[1]:g} deg (below: {e['below'] or 'grid end'}; above: "
                                              f"{e['above'] or 'grid end'})" if r else "none at the assumed slope"))
    elif h:
        lines.append(f"true slopes held (walked all {summary['steps']} steps; longest contiguous range, * where it "
                     f"contains the assumed {h['assumed_slope_deg']:g} deg), by {h['parameter']} multiplier:")
        for panel, entries in h["panels"].items():
            parts = []
            for e in entries:
                r = e["range"]
                star = "*" if e["around"] is not None and e["around"] == e["range"] else ""
                parts.append(f"x{e['at']:g}: " + (f"{r[0]:g} to {r[1]:g} deg{star}" if r else "none"))
            lines.append(f"  {panel:14s} " + "; ".join(parts))
    b = summary.get("basin")
    if b:
        lines.append(f"basin around the settled gait over {b['x']} x {b['y']}:")
        for what, key in (("converges", "panels"), ("walks all steps", "held")):
            for panel, e in b[key].items():
                box = e["component_box"]
                panel = "" if panel == "None" else f"{panel:14s} "    # "None": the sweep has no panel axis
                lines.append(f"  {panel}{e['fraction']:4.0%} of the grid {what}; connected set around the centre "
                             + (f"{b['x']} {box[0][0]:g}..{box[0][1]:g}, {b['y']} {box[1][0]:g}..{box[1][1]:g}" if box
                                else "empty"))
    return lines


def run(args):
    if args.list or not args.spec:
        for name in builtin_sweeps():
            spec = load_sweep(name, max_walkers=None)
            print(f"{name:22s} {len(spec):6d} walkers  {spec.description}")
        return 0
    check_options(args.workers, args.chunk_size, args.dask_timeout)
    if args.max_walkers < 1:
        return fail(f"--max-walkers must be at least 1, got {args.max_walkers}")
    spec = load_sweep(args.spec, args.limits, args.max_walkers)
    out = args.out or Path("out") / spec.name
    problem = unusable_folder(out)
    if problem:
        return fail(problem)
    client = connect(args.dask, args.dask_timeout) if args.dask else None
    try:
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            return fail(f"{out}: cannot create the folder ({exc.strerror})")
        with folder_lock(out):
            workers = dask_workers(client) if client else args.workers or os.cpu_count() or 1
            return _sweep(args, spec, out, client, workers)
    finally:
        if client is not None:
            client.close()


def _sweep(args, spec, out, client, workers):
    """Run the sweep (its folder locked), write its maps and summary, print the headline."""
    if not args.json:
        print(spec.summary(), file=sys.stderr)
        print(estimate(spec, workers, stored_rows(out, spec)), file=sys.stderr, flush=True)
        compile_first(spec.scenario.build(check_start=False, trajectory=False).problem, batch_kernel)
    bar = Bar(spec.name, enabled=args.progress)
    try:
        result = run_sweep(spec, out, workers=args.workers, dask=client, chunk_size=args.chunk_size,
                           progress=bar)
    finally:
        bar.close()
    summary = summarize(spec, out)
    summary.update(wall_s=result.wall_s, computed=result.computed, path=result.path, executor=result.executor,
                   workers=result.workers, chunk_size=result.chunk_size, table=str(result.table))
    maps = [] if args.no_maps else [str(p) for p in write_figures(spec, out)]
    summary["maps"] = maps
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
    if args.json:
        print(json.dumps(summary, default=str))
        return 0
    print(f"{spec.name}: {result.done} of {result.total} rows in {result.table} ({result.computed} computed now "
          f"in {result.wall_s:.1f} s, {result.executor}"
          + (f", {result.workers} workers" if result.executor == "processes" else "") + ")")
    print("status: " + ", ".join(f"{k} {v}" for k, v in sorted(summary["status"].items())))
    for line in _ranges(summary):
        print(line)
    for m in maps:
        print(f"wrote {m}")
    return 0
