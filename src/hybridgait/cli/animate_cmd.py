"""``hybridgait animate``: an animation of the walk (GIF, and MP4 when ffmpeg is present), or
with ``--strip`` a snapshot strip of poses (PNG, SVG or PDF)."""

import sys
from pathlib import Path

from ..simulate import simulate
from .common import add_scenario_arguments, add_steps_argument, bad_steps, fail, scenario_from


def register(sub):
    p = sub.add_parser("animate", help="animate a walk (GIF, MP4 with ffmpeg) or draw a snapshot strip (--strip)")
    add_scenario_arguments(p)
    p.add_argument("--out", type=Path,
                   help="output file: .gif (the .mp4 is written beside it when ffmpeg is present) or .mp4; "
                        "with --strip .png, .svg or .pdf (default: SCENARIO.gif or SCENARIO-strip.png)")
    add_steps_argument(p)
    p.add_argument("--fps", type=float, default=25.0, help="frames per second of the animation (default 25)")
    p.add_argument("--no-mp4", action="store_true", help="write only the GIF, even when ffmpeg is present")
    p.add_argument("--strip", action="store_true", help="draw a snapshot strip of poses instead of an animation")
    p.add_argument("--strip-steps", default=None, metavar="A:B",
                   help="steps of the strip, 1-based and inclusive, e.g. 1:2 (default: the last two)")
    p.add_argument("--per-step", type=int, default=4, help="poses per step in the strip (default 4)")
    p.set_defaults(run=run)


def run(args):
    if bad_steps(args):
        return fail(bad_steps(args))
    if not 1 <= args.fps <= 60:
        return fail("--fps must lie in [1, 60]")
    scenario = scenario_from(args)
    if args.strip:
        out = args.out or Path(f"{scenario.name}-strip.png")
        if out.suffix.lower() not in (".png", ".svg", ".pdf"):
            return fail(f"--strip writes .png, .svg or .pdf, not {out.name!r}")
    else:
        out = args.out or Path(f"{scenario.name}.gif")
        if out.suffix.lower() not in (".gif", ".mp4"):
            return fail(f"animate writes .gif (and .mp4), not {out.name!r}")
    from ..viz.animation import ffmpeg_available

    want_mp4 = out.suffix.lower() == ".mp4"
    if want_mp4 and not ffmpeg_available():
        return fail("MP4 needs ffmpeg on PATH; write a .gif instead")
    result = simulate(scenario, steps=args.steps)
    if result.trajectory is None or not len(result.trajectory.t):
        return fail("the walk has no trajectory to draw")
    if result.outcome != "completed":
        print(f"note: {scenario.name}: {result.outcome} after {result.steps_completed} steps", file=sys.stderr)
    model = scenario.plant_model()
    if args.strip:
        from ..viz.strip import write_strip

        last = int(result.trajectory.step.max()) + 1
        if args.strip_steps:
            try:
                a, _, b = args.strip_steps.partition(":")
                first, last_req = int(a), int(b or a)
            except ValueError:
                return fail(f"--strip-steps expects A:B, got {args.strip_steps!r}")
        else:
            first, last_req = max(1, last - 1), last
        if not 1 <= first <= last_req <= last:
            return fail(f"--strip-steps {first}:{last_req} outside the walk's steps 1..{last}")
        if args.per_step < 1:
            return fail("--per-step must be at least 1")
        paths = [write_strip(result, model, out, first, last_req, args.per_step)]
    else:
        from ..viz.animation import write_animation

        mp4 = None if not args.no_mp4 else False
        if want_mp4:
            mp4 = True
        paths = write_animation(result, model, out, fps=args.fps, mp4=mp4, title=scenario.name)
    for path in paths:
        print(f"wrote {path}")
    return 0
