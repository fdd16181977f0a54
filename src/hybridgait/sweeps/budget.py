"""What a sweep will cost before it starts: walkers, time, memory, disk; and the limit on its size.

The constants were measured on the 2-core development machine (``uphill-torso-mass``, the
three-link walker, 30 steps): a walker step costs about 1.1 ms of one core; the samples list
with its chunks about 600 bytes per walker in the coordinating process (``tracemalloc``), the
table read back for the summary and maps about 1.2 kB per row, and about 320 bytes per row on
disk. Other robots and scenarios cost more or less per step: the estimate is an order of
magnitude, and the progress bar then shows the measured rate.
"""

import math
import os
from dataclasses import dataclass

SECONDS_PER_WALKER_STEP = 1.1e-3
SAMPLE_BYTES = 600          # the samples list, its index and its chunks, per walker
ROW_BYTES = 1200            # a row of the table read back into Python
DISK_ROW_BYTES = 320        # a row of sweep.sqlite
MAX_WALKERS = 100_000       # the default limit (--max-walkers): about half an hour on two cores


def physical_memory():
    """Bytes of physical memory on this machine (None where the system does not say)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def memory_needed(walkers):
    return walkers * (SAMPLE_BYTES + ROW_BYTES)


def too_big(walkers, max_walkers=MAX_WALKERS):
    """Why a sweep of ``walkers`` cannot run: more than ``max_walkers`` (None: no limit), or
    samples and table that would not fit in this machine's memory; or None. It takes the count
    alone, so that it is asked before anything of that size exists."""
    if max_walkers is not None and walkers > max_walkers:
        return (f"the sweep has {walkers:,} walkers, more than the limit of {max_walkers:,} "
                f"(about {human_bytes(memory_needed(walkers))} of memory); "
                f"pass --max-walkers {walkers} to run it anyway")
    total = physical_memory()
    if total is not None and memory_needed(walkers) > total:
        return (f"the sweep has {walkers:,} walkers: its samples and table would need about "
                f"{human_bytes(memory_needed(walkers))} of memory, more than this machine's {human_bytes(total)}")
    return None


@dataclass(frozen=True)
class Estimate:
    walkers: int
    steps: int
    workers: int
    seconds: float          # wall time on ``workers`` cores
    memory: int             # bytes in the coordinating process
    disk: int               # bytes of sweep.sqlite

    def __str__(self):
        return (f"estimate: about {human_seconds(self.seconds)} on {self.workers} "
                f"worker{'s' if self.workers != 1 else ''} ({SECONDS_PER_WALKER_STEP * 1e3:g} ms per walker step), "
                f"{human_bytes(self.memory)} of memory, {human_bytes(self.disk)} on disk")


def estimate(spec, workers):
    """The cost of all of ``spec``'s walkers on ``workers`` cores (from ``len(spec)`` alone)."""
    n = len(spec)
    return Estimate(walkers=n, steps=spec.steps, workers=workers,
                    seconds=n * spec.steps * SECONDS_PER_WALKER_STEP / max(1, min(workers, n)),
                    memory=memory_needed(n), disk=n * DISK_ROW_BYTES)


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
