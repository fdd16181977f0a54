"""Keep numba's on-disk cache consistent with the package's sources.

numba keys a cached function on its own source file only: a function whose file did not
change keeps the compiled code of everything it calls, even when a callee's file did (an
upgrade, or a developer's edit). So when any source file of the package differs from what
the cache was built from, every cache file of the package is dropped and rebuilt on first
use. The sources' fingerprint is kept beside the caches.
"""

import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
MARKER = PACKAGE / "__pycache__" / "numba-sources.sha256"


def fingerprint():
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def drop_stale_caches():
    """Delete the package's numba cache files if the sources changed since they were built."""
    try:
        current = fingerprint()
        if MARKER.is_file() and MARKER.read_text() == current:
            return
        for path in PACKAGE.rglob("__pycache__/*.nb[ic]"):
            path.unlink(missing_ok=True)
        MARKER.parent.mkdir(exist_ok=True)
        MARKER.write_text(current)
    except OSError:      # a read-only installation: numba caches elsewhere, or not at all
        pass
