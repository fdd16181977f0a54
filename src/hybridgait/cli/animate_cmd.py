"""``hybridgait animate``: an animation of the walk (GIF, and MP4 when ffmpeg is present), or
with ``--strip`` a snapshot strip of poses (PNG, SVG or PDF)."""

import sys
from pathlib import Path

from .common import (Progress, add_command, add_scenario_arguments, add_steps_argument, bad_steps, fail, first_error,
                     out_of_range, scenario_from, unusable_file, walk_scenario)

MAX_PER_STEP = 50


def register(sub):
    p = add_command(sub, "animate", "animate a walk (GIF, MP4 with ffmpeg) or draw a snapshot strip (--strip)",
                    "Animate a walk: the slope at its true inclination, the legs coloured consistently, footprints, "
                    "the time and the step (1-based), and how a walk that did not complete ended. Writes a GIF, "
                    "and an MP4 beside it where ffmpeg is on PATH (it says so when it is not). With --strip: a "
                    "stroboscopic picture of poses for a paper.",
                    ["hybridgait animate paper-fig4 --out walk.gif",
                     "hybridgait animate paper-fig4 --strip --strip-steps 1:2 --out strip.pdf"])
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
    p.add_argument("--per-step", type=int, default=4,
                   help=f"poses per step in the strip, 1 to {MAX_PER_STEP} (default 4)")
    p.set_defaults(run=run)


def strip_steps(text):
    """``"A:B"`` (or ``"A"``) as ``(A, B)``, or None where it is not that."""
    a, _, b = text.partition(":")
    try:
        return int(a), int(b or a)
    except ValueError:
        return None


def output(args, name):
    """The output file, or the complaint about it."""
    if args.strip:
        out = args.out or Path(f"{name}-strip.png")
        ok = out.suffix.lower() in (".png", ".svg", ".pdf")
        return out, None if ok else f"--strip writes .png, .svg or .pdf, not {out.name!r}"
    out = args.out or Path(f"{name}.gif")
    ok = out.suffix.lower() in (".gif", ".mp4")
    return out, None if ok else f"animate writes .gif (and .mp4), not {out.name!r}"


def checks(args, out, wants_mp4, steps):
    """The complaint about the options and the output paths, before a walk of ``steps``, or None."""
    from ..viz.animation import ffmpeg_available

    requested = strip_steps(args.strip_steps) if args.strip_steps else None
    return first_error(
        bad_steps(args), out_of_range("--fps", args.fps, 1, 60),
        out_of_range("--per-step", args.per_step, 1, MAX_PER_STEP),
        args.strip_steps and not requested and f"--strip-steps expects A:B, got {args.strip_steps!r}",
        requested and not 1 <= requested[0] <= requested[1] <= steps
        and f"--strip-steps {args.strip_steps} outside the walk's steps 1..{steps}",
        out.suffix.lower() == ".mp4" and not ffmpeg_available() and "MP4 needs ffmpeg on PATH; write a .gif instead",
        unusable_file(out), wants_mp4 and unusable_file(out.with_suffix(".mp4")))


def run(args):
    from ..viz.animation import ffmpeg_available

    scenario = scenario_from(args, trajectory=True)
    out, bad_out = output(args, scenario.name)
    wants_mp4 = not args.strip and (out.suffix.lower() == ".mp4" or (not args.no_mp4 and ffmpeg_available()))
    problem = bad_out or checks(args, out, wants_mp4, args.steps or scenario["simulation.steps"])
    if problem:
        return fail(problem)
    result = walk_scenario(scenario, args.steps)
    if not result.walked:
        print(f"note: {scenario.name}: {result.headline()}", file=sys.stderr)
    problem = after_the_walk(args, result)
    if problem:
        return fail(problem)
    model = scenario.plant_model()
    if args.strip:
        from ..viz.strip import write_strip

        first, last = strip_range(args, result)
        paths = [write_strip(result, model, out, first, last, args.per_step)]
    else:
        from ..viz.animation import frame_times, write_animation

        with Progress("frames", len(frame_times(result, args.fps)), unit="frame") as bar:
            paths = write_animation(result, model, out, fps=args.fps, mp4=wants_mp4, title=scenario.name,
                                    progress=bar)
        if not wants_mp4 and not args.no_mp4:
            print("note: ffmpeg is not on PATH: no MP4 written, the GIF only", file=sys.stderr)
    for path in paths:
        print(f"wrote {path}")
    return 0


def strip_range(args, result):
    """The strip's steps ``(first, last)``: ``--strip-steps``, or the walk's last two."""
    from ..viz.pose import swing_phases

    last = swing_phases(result)
    return strip_steps(args.strip_steps) if args.strip_steps else (max(1, last - 1), last)


def after_the_walk(args, result):
    """The complaint about what the walk turned out to be (it fell before the strip's steps, it
    lasts too long to animate), or None."""
    from ..viz.animation import MAX_FRAMES, frame_times
    from ..viz.pose import swing_phases

    if result.trajectory is None or not len(result.trajectory.t):
        return "the walk has no trajectory to draw"
    if args.strip:
        first, last = strip_range(args, result)
        n = swing_phases(result)
        return None if last <= n else f"--strip-steps {first}:{last} outside the walk's steps 1..{n} ({result.headline()})"
    frames = len(frame_times(result, args.fps))
    return None if frames <= MAX_FRAMES else (
        f"the walk lasts {result.end_time:.1f} s: {frames} frames at {args.fps:g} fps, more than {MAX_FRAMES}; "
        "animate fewer steps (--steps) or lower --fps")
