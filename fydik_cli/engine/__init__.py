"""Execute: numba kernels over the compiled arrays. Never imports pydantic, yaml or xarray.

numba's on-disk cache is keyed per source file, so an edit to a helper in one file can
leave a stale compiled caller in another. We therefore point numba at a cache folder
named after a hash of all engine sources (inside NUMBA_CACHE_DIR if the user set it, else
in the user's cache folder), set before numba is first imported.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def _cache_dir() -> str:
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    base = os.environ.get("FYDIK_NUMBA_BASE") or os.environ.get("NUMBA_CACHE_DIR")
    if base is None:
        base = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "fydik")
    os.environ.setdefault("FYDIK_NUMBA_BASE", base)
    return os.path.join(base, f"engine-{digest.hexdigest()[:16]}")


_CACHE_DIR = _cache_dir()


def compiled_before() -> bool:
    """Whether numba's cache holds any kernel of this engine: False on the first run after
    installing or updating fydik (the cache folder is named after the engine's sources), when
    every kernel a run uses is compiled (~15 s on a quiet machine), not loaded (~1 s)."""
    return any(Path(_CACHE_DIR).rglob("*.nbi"))


# OpenMP's own wait policy (spin a while, then sleep) for the parallel engine: forcing
# PASSIVE made every parallel region cost 60–75 µs of thread wake-up (the 100×100 lattice
# ran at half the serial speed). Sweep workers, one process per core, set PASSIVE
# (sweep/executors.share_cores).
if "numba" in __import__("sys").modules:  # imported before us: its config is already read
    import numba

    numba.config.CACHE_DIR = _CACHE_DIR
else:
    os.environ["NUMBA_CACHE_DIR"] = _CACHE_DIR
