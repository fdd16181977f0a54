"""``reproduce``: every simulation figure of the paper (Figs. 2-6) and every quantitative claim,
measured, with the data of each part cached in ``OUT/data/PART.json`` so that an interrupted
run loses nothing finished (a later run reuses what is there; delete a file to redo a part).

The library never prints: progress goes to the ``progress`` callback (the command line
sends it to stderr).
"""

import json
import multiprocessing
import os
import signal
from dataclasses import dataclass, field
from pathlib import Path

from . import parts
from .walks import walk_summary


@dataclass
class Context:
    jobs: int = 2
    monte_carlo: int = 400
    seed: int = 20260
    fig2_steps: int = 20
    long_steps: int = 300
    orbit_warmup: int = 20
    steps: int = 30
    newton_iter: int = 8
    slope_min: int = -30
    slope_max: int = 50
    progress: callable = field(default=lambda msg: None)
    _pool: object = None

    def map(self, tasks):
        if self.jobs > 1 and len(tasks) > 1:
            if self._pool is None:
                self._pool = multiprocessing.Pool(self.jobs, initializer=_ignore_interrupts)
            return self._pool.map(walk_summary, tasks)
        return [walk_summary(t) for t in tasks]

    def close(self, interrupted=False):
        """Stop the workers: at once where the run was interrupted (the part they work on is
        lost, the parts finished are on disk), else once they are done."""
        if self._pool is not None:
            if interrupted:
                self._pool.terminate()
            else:
                self._pool.close()
            self._pool.join()
            self._pool = None


def _ignore_interrupts():
    """In a worker: Ctrl-C is the parent's to handle (it stops the workers), not each worker's."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def part_list():
    """``(name, function)`` for every part, in the order of the report."""
    def suffix(profile):
        return "" if profile == "ideal" else f"-{profile}"

    def each_profile(name, fn, *args):
        return [(name + suffix(p), (lambda p: lambda c: fn(c, *args, profile=p))(p)) for p in parts.PROFILES]

    robustness = each_profile("robust-single", parts.part_robust_single) \
        + each_profile("robust-random", parts.part_robust_random)
    for k in parts.KINDS:
        robustness += each_profile(f"slopes-{k}", parts.part_slopes, k)
    for k in parts.KINDS:
        robustness += each_profile(f"slopes-nominal-{k}", parts.part_slopes, k, "paper-fig3")
    return ([("statics", parts.part_statics),
             ("fig2-identity", lambda c: parts.part_fig2(c, "identity")),
             ("fig2-paper", lambda c: parts.part_fig2(c, "paper")),
             ("fig3-fig4", parts.part_fig3_fig4)]
            + robustness
            + [("limits-alone", parts.part_limits_alone),
               ("downhill", parts.part_downhill), ("grizzle", parts.part_grizzle)])


def kept_studies(name):
    """The studies beyond the paper kept in ``name``.json, measured by the command each names:
    ``rough-ground`` (``hybridgait metastability``: ``label``, ``command``, ``rows``) and
    ``slope-ranges`` (``hybridgait sweep``: ``label``, ``limits``, ``command``, ``steps``,
    ``walkers`` and each controller's ``holding``, the sweep summary's)."""
    return json.loads((Path(__file__).parent / f"{name}.json").read_text())["studies"]


def reproduce(out, progress=None, jobs=None, **sizes):
    """Run (or reuse) every part, write the figures and ``REPRODUCTION.md`` into ``out``.

    Returns the path of the report. ``sizes`` override ``Context`` fields (``monte_carlo``,
    ``seed``, ``slope_min``, ``slope_max``, ...).
    """
    out = Path(out)
    (out / "data").mkdir(parents=True, exist_ok=True)
    ctx = Context(jobs=jobs or min(4, os.cpu_count() or 1), progress=progress or (lambda m: None), **sizes)
    data = {}
    try:
        for name, fn in part_list():
            path = out / "data" / f"{name}.json"
            if path.is_file():
                ctx.progress(f"{name}: cached ({path})")
                data[name] = json.loads(path.read_text())
                continue
            data[name] = fn(ctx)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(data[name]))
            tmp.replace(path)
    except BaseException:
        ctx.close(interrupted=True)
        raise
    ctx.close()
    data["rough-ground"], data["slope-ranges"] = kept_studies("rough-ground"), kept_studies("slope-ranges")
    from ...viz.reproduction_figures import write_figures
    from .report import report_markdown

    ctx.progress("figures")
    figures = write_figures(data, out)
    sizes_used = {"monte_carlo": ctx.monte_carlo, "seed": ctx.seed, "slope grid": f"{ctx.slope_min}..{ctx.slope_max} deg, 1 deg"}
    report = out / "REPRODUCTION.md"
    report.write_text(report_markdown(data, figures, sizes_used))
    return report
