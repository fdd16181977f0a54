"""What a sweep will cost before it starts: walkers, time, memory, disk; and the limit on its size.

The constants were measured on the 2-core development machine (``uphill-torso-mass``, the
three-link walker, 30 steps): a walker step costs about 1.1 ms of one core, and a row about
320 bytes on disk. The coordinating process holds per walker only a byte of the mask of rows
done, the 8-byte index of a missing one and 8 bytes per random axis's draw: the samples are
made a chunk at a time, and the summary and maps read the table grouped into cells by SQLite.
Other robots and scenarios cost more or less per step, and a walker that stops early (a fall,
early exit at a gait) walks fewer steps: the estimate is an order of magnitude, and the
progress bar then shows the measured rate.
"""

import math
import os
import shutil
from dataclasses import dataclass

SECONDS_PER_WALKER_STEP = 1.1e-3
WALKER_BYTES = 9            # the mask of rows done and the index of a missing row, per walker
DRAW_BYTES = 8              # a random axis's draw, per walker
DISK_ROW_BYTES = 320        # a row of sweep.sqlite
MAX_WALKERS = 100_000       # the default limit (--max-walkers): about half an hour on two cores


def physical_memory():
    """Bytes of physical memory on this machine (None where the system does not say)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def memory_needed(walkers, random_axes=0):
    return walkers * (WALKER_BYTES + DRAW_BYTES * random_axes)


def too_big(walkers, max_walkers=MAX_WALKERS, random_axes=0):
    """Why a sweep of ``walkers`` cannot run: more than ``max_walkers`` (None: no limit), or
    its bookkeeping (``memory_needed``) would not fit in this machine's memory; or None. It
    takes the counts alone, so that it is asked before anything of that size exists."""
    if max_walkers is not None and walkers > max_walkers:
        return (f"the sweep has {walkers:,} walkers, more than the limit of {max_walkers:,} "
                f"(about {human_seconds(walkers * 30 * SECONDS_PER_WALKER_STEP / (os.cpu_count() or 1))} "
                f"on this machine's {os.cpu_count() or 1} cores at 30 steps each); "
                f"pass --max-walkers {walkers} to run it anyway")
    total = physical_memory()
    if total is not None and memory_needed(walkers, random_axes) > total:
        return (f"the sweep has {walkers:,} walkers: its bookkeeping alone would need about "
                f"{human_bytes(memory_needed(walkers, random_axes))} of memory, more than this machine's "
                f"{human_bytes(total)}")
    return None


def disk_problem(rows, folder):
    """Why ``rows`` more rows cannot be stored in ``folder``'s table (too little free disk), or None."""
    need, free = rows * DISK_ROW_BYTES, shutil.disk_usage(folder).free
    if need > free:
        return (f"{folder}: the sweep's {rows:,} rows to compute need about {human_bytes(need)} on disk, "
                f"and {human_bytes(free)} is free there")
    return None


@dataclass(frozen=True)
class Estimate:
    walkers: int            # still to walk
    steps: int
    workers: int
    seconds: float          # wall time on ``workers`` cores
    memory: int             # bytes in the coordinating process
    disk: int               # bytes of sweep.sqlite
    at_most: bool = False   # walkers may stop early (early exit): the time is an upper bound
    stored: int = 0         # rows the table already holds (a resumed sweep)

    def __str__(self):
        missing = f" for the {self.walkers:,} walkers still to walk" if self.stored else ""
        return (f"estimate{missing}: {'at most' if self.at_most else 'about'} {human_seconds(self.seconds)} on "
                f"{self.workers} worker{'s' if self.workers != 1 else ''} "
                f"({SECONDS_PER_WALKER_STEP * 1e3:g} ms per walker step), {human_bytes(self.memory)} of memory, "
                f"{human_bytes(self.disk)} on disk")


def estimate(spec, workers, stored=0):
    """The cost of ``spec``'s walkers that its table does not hold yet (``stored`` rows) on
    ``workers`` cores: time for those, memory and disk for the whole sweep."""
    total = len(spec)
    n = max(0, total - stored)
    return Estimate(walkers=n, steps=spec.steps, workers=workers,
                    seconds=n * spec.steps * SECONDS_PER_WALKER_STEP / max(1, min(workers, n)),
                    memory=memory_needed(total, len(spec.random_axes)), disk=total * DISK_ROW_BYTES,
                    at_most=bool((spec.basin or {}).get("early_exit")), stored=stored)


def human_seconds(s):
    if s < 60:
        return f"{max(s, 1):.0f} s"
    if s < 3600:
        return f"{s / 60:.0f} min"
    if s < 86400 * 2:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.0f} days"


def human_bytes(b):
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= size:
            return f"{b / size:.{0 if b >= 10 * size else 1}f} {unit}"
    return f"{math.ceil(b)} B"
