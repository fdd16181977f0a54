"""A second process holding a folder's lock, for the tests of one run per folder."""

import subprocess
import sys


def hold_lock(folder, work="sweep"):
    """A separate process that holds ``folder``'s ``work`` lock (``folder_lock``) until killed."""
    code = ("import time\nfrom hybridgait.sweeps.lock import folder_lock\n"
            f"with folder_lock({str(folder)!r}, {work!r}):\n    print('locked', flush=True)\n    time.sleep(120)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc
