"""One sweep at a time per folder: an advisory lock on ``OUT/sweep.lock``.

The lock is the operating system's (``fcntl.flock``, exclusive, not waiting), taken on the
file ``sweep.lock`` beside the table; the file says who holds it (pid, host, start time) so
that a refusal can name the owner. The kernel drops the lock when its holder ends in any way,
``kill -9`` included, so no lock outlives its sweep and there is no stale lock to clean up;
the file itself stays (an unlocked ``sweep.lock`` means nothing). A process that holds a
folder's lock may take it again (nested ``folder_lock``: the command line holds it around the
run, the maps and the summary; ``run_sweep`` takes it too). ``flock`` needs a local file
system, or one that forwards it (NFS since Linux 2.6.12 does).
"""

import fcntl
import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path

from .spec import SweepError

LOCK_FILE = "sweep.lock"
_held = {}        # resolved folder -> [file descriptor, depth] of the locks this process holds


class FolderLocked(SweepError):
    """Another process is running a sweep in this folder (the message names it)."""


def _owner(fd):
    os.lseek(fd, 0, os.SEEK_SET)
    return os.read(fd, 400).decode(errors="replace").strip() or "another process"


@contextmanager
def folder_lock(folder, work="sweep"):
    """Hold ``folder``'s lock for ``work`` (``OUT/<work>.lock``; the folder must exist):
    ``FolderLocked`` at once if another process holds it. ``hybridgait tune`` takes its own
    (``work = "tune"``) the same way."""
    key = Path(folder).resolve()
    if key in _held:
        _held[key][1] += 1
        try:
            yield
        finally:
            _held[key][1] -= 1
        return
    fd = os.open(key / (LOCK_FILE if work == "sweep" else f"{work}.lock"), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise FolderLocked(f"{folder} is in use by another {work} ({_owner(fd)}); wait for it to end, "
                               f"or stop it, or use another --out folder") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}, since "
                      f"{time.strftime('%Y-%m-%d %H:%M:%S')}\n".encode(), 0)
        _held[key] = [fd, 1]
        try:
            yield
        finally:
            del _held[key]
    finally:
        os.close(fd)       # closing the last descriptor releases the lock
