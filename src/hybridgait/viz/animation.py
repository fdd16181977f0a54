"""An animation of one walk (GIF always, MP4 when ffmpeg is present): the slope at its true
inclination, every link of the robot (one colour per physical leg), its point masses (the hip's
and the bodies' labelled), footprints of past steps, the time and step count, a marker at
each impact and, on the last frame of a walk that did not complete, how it ended ("fell in step
2"). The view follows the hip along the slope.

Every frame is drawn by ``WalkScene.draw(t)`` from ``pose.trajectory_poses``; the frame
shown at time ``t`` is the last trajectory sample at or before ``t`` (``pose.sample_at``).
"""

import shutil
import subprocess
from pathlib import Path

import numpy as np

from . import style
from .pose import (ending, footprints, ground_outline, labelled_masses, mass_marker_sizes, sample_at, surface_to_world,
                   swing_phases, trajectory_poses)
from .walk_figures import _pyplot

DEG = 180.0 / np.pi
IMPACT_FLASH = 0.25  # s: how long the impact marker stays after an impact
MAX_FRAMES = 3000    # frames of one animation (the GIF's frames are held in memory, about 0.25 MB each)


def draw_ground(ax, model, result, x_from, x_to, depth=4.0):
    """The ground of ``result``'s walk from ``x_from`` to ``x_to`` (m along its base plane),
    hatched below."""
    from matplotlib.patches import Polygon

    line = ground_outline(model, result, x_from, x_to)
    below = surface_to_world(np.array([[x_to, -depth], [x_from, -depth]]), 0.0, model.slope)
    ax.add_patch(Polygon(np.vstack((line, below)), closed=True, facecolor=style.GROUND_FACE,
                         edgecolor=style.GROUND_EDGE, hatch="////", lw=0.0, zorder=1))
    ax.plot(line[:, 0], line[:, 1], color=style.SURFACE_COLOR, lw=2.0, zorder=2, solid_capstyle="butt")


def frame_times(result, fps=25.0):
    """Frame times at ``fps`` over the walk, ending on its last sample."""
    t = result.trajectory.t
    times = np.arange(t[0], t[-1] + 1e-12, 1.0 / fps)
    if times[-1] < t[-1] - 1e-9:
        times = np.append(times, t[-1])
    return times


class WalkScene:
    """A matplotlib figure of the walker that ``draw(t)`` moves to time ``t``.

    The artists are attributes (``links``, one line per link in the model's order; ``masses``,
    one marker per point mass; ``mass_labels``; ``footprints``, ``impact``, ``clock``), so
    tests can read what was drawn; ``pixel(point)`` maps a world point to (column, row) of
    ``frame()``.
    """

    def __init__(self, result, model, title="", size=(6.4, 4.0), dpi=100, view_width=None):
        if result.trajectory is None or not len(result.trajectory.t):
            raise ValueError("the walk has no trajectory to animate (simulate with trajectory=True)")
        plt = _pyplot()
        self.result, self.model = result, model
        self.poses = p = trajectory_poses(model, result.trajectory)
        self.feet = footprints(model, result)
        self.impact_times = np.array([s.t_impact for s in result.steps])
        height = float(np.max(np.linalg.norm(p.links - p.hip[:, None, None, :], axis=-1)))
        self.view_width = view_width or max(3.4, 3.4 * height / 1.75)
        self.fig = fig = plt.figure(figsize=size, dpi=dpi)
        self.ax = ax = fig.add_axes((0, 0, 1, 1))
        ax.set_aspect("equal")
        ax.set_axis_off()
        self.view_height = self.view_width * size[1] / size[0]
        along = np.concatenate((result.trajectory.stance_x, [self._surface_x(self.feet[-1])]))
        w = self.view_width
        draw_ground(ax, model, result, along.min() - 2 * w, along.max() + 2 * w)
        self.hip_trace, = ax.plot([], [], color=style.HIP_TRACE_COLOR, lw=1.0, ls="--", zorder=3)
        self.footprints = ax.scatter(np.zeros(0), np.zeros(0), marker="^", s=46, zorder=4, linewidths=0.6,
                                     edgecolors="k")
        kw = dict(lw=4.0, solid_capstyle="round", zorder=5)
        self.links = [ax.plot([], [], color=style.TORSO_COLOR, **kw)[0] for _ in p.groups]
        sizes = mass_marker_sizes(p.mass_values)
        self.labelled = labelled_masses(model)
        self.masses = [ax.plot([], [], "o", ms=ms, color=style.MASS_COLORS[k in self.labelled],
                               mec="white" if k in self.labelled else None, mew=1.2, zorder=6 + (k in self.labelled))[0]
                       for k, ms in enumerate(sizes)]
        label = dict(fontsize=9, fontweight="bold", zorder=8, ha="left", va="bottom", color=style.MASS_COLORS[True])
        self.mass_labels = {k: ax.text(0, 0, f"{p.mass_names[k]} {p.mass_values[k]:.3g} kg", **label)
                            for k in self.labelled}
        self.impact, = ax.plot([], [], "o", ms=26, mfc="none", mec=style.IMPACT_COLOR, mew=2.5, zorder=9)
        self.impact_text = ax.text(0.5, 0.06, "", transform=ax.transAxes, ha="center", fontsize=11,
                                   color=style.IMPACT_COLOR, fontweight="bold", zorder=10,
                                   bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="none", alpha=0.85))
        box = dict(boxstyle="round,pad=0.35", fc="white", ec="0.7", alpha=0.9)
        self.clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", ha="left", fontsize=11,
                             family="monospace", bbox=box, zorder=10)
        slope_text = f"slope {model.slope * DEG:+.1f}\N{DEGREE SIGN} ({'uphill' if model.slope >= 0 else 'downhill'})"
        ax.text(0.98, 0.97, (title + "\n" if title else "") + slope_text, transform=ax.transAxes, va="top",
                ha="right", fontsize=9, bbox=box, zorder=10)
        ax.annotate("", xy=(0.965, 0.62), xytext=(0.965, 0.76), xycoords="axes fraction",
                    arrowprops=dict(arrowstyle="-|>", color="0.35", lw=1.4), zorder=10)
        ax.text(0.945, 0.69, "g", transform=ax.transAxes, ha="right", va="center", fontsize=10, color="0.35",
                style="italic", zorder=10)
        ax.text(0.02, 0.03, "\N{BLACK CIRCLE} link masses    \N{BLACK UP-POINTING TRIANGLE} footprints",
                transform=ax.transAxes, fontsize=8, color="0.2", bbox=box, zorder=10)
        self.n_steps = swing_phases(result)
        self.ending = ending(result)

    def _surface_x(self, world_point):
        c, s = np.cos(self.model.slope), np.sin(self.model.slope)
        return world_point[0] * c + world_point[1] * s

    def draw(self, t):
        """Move every artist to time ``t``; returns the trajectory sample shown."""
        p = self.poses
        i = int(sample_at(p.t, t))
        legs = style.LEG_COLORS
        for k, artist in enumerate(self.links):
            ends = p.links[i, k]
            artist.set_data(ends[:, 0], ends[:, 1])
            leg = p.leg_of(k, i)
            artist.set_color(style.TORSO_COLOR if leg is None else legs[leg])
        for k, artist in enumerate(self.masses):
            artist.set_data([p.masses[i, k, 0]], [p.masses[i, k, 1]])
        for k, text in self.mass_labels.items():
            text.set_position((p.masses[i, k, 0] + 0.07, p.masses[i, k, 1] + 0.06))
        impacts = int(np.searchsorted(self.impact_times, p.t[i], side="right"))
        feet = self.feet[: impacts + 1]
        self.footprints.set_offsets(feet)
        self.footprints.set_facecolors([legs[j % 2] for j in range(len(feet))])
        recent = p.t[i] - self.impact_times[impacts - 1] if impacts else np.inf
        if self.ending and i == len(p) - 1:
            self.impact.set_data([], [])
            self.impact_text.set_text(self.ending)
        elif recent <= IMPACT_FLASH:
            self.impact.set_data([self.feet[impacts, 0]], [self.feet[impacts, 1]])
            self.impact.set_alpha(1.0 - 0.7 * recent / IMPACT_FLASH)
            self.impact_text.set_text(f"impact {impacts}")
        else:
            self.impact.set_data([], [])
            self.impact_text.set_text("")
        lo = int(sample_at(p.t, p.t[i] - 2.0))
        self.hip_trace.set_data(p.hip[lo: i + 1, 0], p.hip[lo: i + 1, 1])
        self.clock.set_text(f"t = {p.t[i]:5.2f} s\nstep {p.step[i] + 1:2d} / {self.n_steps}")
        cx, cy = p.hip[i]
        w, h = self.view_width, self.view_height
        self.ax.set_xlim(cx - 0.5 * w, cx + 0.5 * w)
        self.ax.set_ylim(cy - 0.62 * h, cy + 0.38 * h)
        return i

    def frame(self, t=None):
        """The RGB image (rows, columns, 3) of the scene, drawn at ``t`` if given."""
        if t is not None:
            self.draw(t)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def pixel(self, point):
        """(column, row) in ``frame()`` of world point ``point`` (after ``draw``)."""
        x, y = self.ax.transData.transform(point)
        height = self.fig.canvas.get_width_height()[1]
        return x, height - y

    def close(self):
        _pyplot().close(self.fig)


def ffmpeg_available():
    return shutil.which("ffmpeg") is not None


def write_animation(result, model, out, fps=25.0, mp4=None, title="", dpi=100, hold=1.0, progress=None):
    """Render the walk to ``out`` (a .gif; with ``mp4=True``, or ``None`` and ffmpeg present,
    also the .mp4 beside it). Each frame is drawn once and sent to both; the last one is held
    ``hold`` seconds; ``progress(frames drawn)`` is called after each. An interrupted or failed
    rendering leaves no partial MP4 behind. Returns the paths."""
    from PIL import Image

    out = Path(out)
    gif = out.with_suffix(".gif")
    if mp4 is None:
        mp4 = ffmpeg_available()
    if mp4 and not ffmpeg_available():
        raise RuntimeError("MP4 needs ffmpeg, which is not on PATH")
    scene = WalkScene(result, model, title=title, dpi=dpi)
    width, height = scene.fig.canvas.get_width_height()
    encoder = None
    mp4_path = out.with_suffix(".mp4")
    if mp4:
        encoder = subprocess.Popen(
            ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
             "-r", f"{fps:g}", "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "23",
             "-movflags", "+faststart", str(mp4_path)], stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    frames = []
    times = frame_times(result, fps)
    finished = False
    try:
        for k, t in enumerate(times):
            rgb = scene.frame(t)
            frames.append(Image.fromarray(rgb).quantize(colors=96, method=Image.Quantize.FASTOCTREE,
                                                        dither=Image.Dither.NONE))
            if encoder is not None:
                repeat = 1 + (int(round(hold * fps)) if k == len(times) - 1 else 0)
                encoder.stdin.write(rgb.tobytes() * repeat)
            if progress is not None:
                progress(k + 1)
        finished = True
    finally:
        scene.close()
        if encoder is not None:
            encoder.stdin.close()
            err = encoder.stderr.read().decode(errors="replace")
            failed = encoder.wait() != 0
            if not finished or failed:
                mp4_path.unlink(missing_ok=True)
            if failed and finished:
                raise RuntimeError(f"ffmpeg failed: {err.strip()}")
    ms = int(round(1000 / fps))
    durations = [ms] * (len(frames) - 1) + [ms + int(round(1000 * hold))]
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=durations, loop=0)
    return [gif] + ([mp4_path] if mp4 else [])
