"""One driver per set of cases: advisory locks in the sweep folder, naming their holder.

A driver of the whole sweep holds `sweep.lock` exclusively; a shard's driver holds it
shared (shards run side by side) and its own `shard-K-of-N.lock` exclusively. So a
second driver of the same cases (the whole sweep twice, one shard twice, the whole sweep
beside a shard) is refused, and told who holds the folder (pid, host, since when),
instead of running every case a second time. Before taking them, a driver holds
`plan.lock` for the moment it compares its plan with the folder's (snapshot.py): drivers
starting together (a job array) check one after the other, and a replan (which changes
the plan under every driver) is refused while any driver runs. flock(2) locks belong to
the open file and go with the process, however it ends: a killed driver leaves no stale
lock; on Linux they work over NFS too. Where the file system has no locks, the sweep runs
unlocked (with a note); on Windows there are none.
"""

from __future__ import annotations

import json
import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path

from ..errors import FolderBusy

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None

SWEEP_LOCK = "sweep.lock"
PLAN_LOCK = "plan.lock"


def shard_lock_name(shard: tuple[int, int]) -> str:
    return f"shard-{shard[0]}-of-{shard[1]}.lock"


class FolderLock:
    """The locks of one driver: `planning()` while it settles the plan, then `hold()` for
    its cases (FolderBusy naming the holder if another driver has them); `release()`."""

    def __init__(self, folder: Path, shard: tuple[int, int] | None = None):
        self.folder, self.shard = Path(folder), shard
        self.what = "the whole sweep" if shard is None else f"shard {shard[0]}/{shard[1]}"
        self.handles: list = []
        """(open lock file, whether it names this driver)."""
        self.note: str | None = None
        """Why the folder could not be locked, when the file system has no locks."""

    @contextmanager
    def planning(self):
        """The plan lock, waited for: other drivers only hold it while they compare plans."""
        handle = self._open(PLAN_LOCK, fcntl.LOCK_EX) if fcntl is not None else None
        try:
            yield self
        finally:
            if handle is not None:
                self.handles.remove((handle, False))
                handle.close()

    def hold(self) -> FolderLock:
        """The locks of this driver's cases; FolderBusy if another driver holds them."""
        if fcntl is None:
            self.note = "no file locks on this system: two drivers on this folder would run its cases twice"
            return self
        try:
            if self._take(SWEEP_LOCK, self.shard is None) is not None and self.shard is not None:
                self._take(shard_lock_name(self.shard), True)
        except BaseException:
            self.release()
            raise
        return self

    def others(self) -> str | None:
        """Who else runs this sweep now (None if nobody does): asked before a replan."""
        if fcntl is None or not (self.folder / SWEEP_LOCK).exists():
            return None
        return self._holders() if _held(self.folder / SWEEP_LOCK) else None

    def _open(self, name: str, mode: int):
        handle = open(self.folder / name, "a+")
        try:
            fcntl.flock(handle, mode)
        except OSError as exc:
            handle.close()
            if isinstance(exc, BlockingIOError):
                raise
            self.note = (
                f"cannot lock {self.folder / name} ({exc.strerror or exc}): two drivers on this folder "
                "would run its cases twice"
            )
            return None
        self.handles.append((handle, False))
        return handle

    def _take(self, name: str, exclusive: bool):
        try:
            handle = self._open(name, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH) | fcntl.LOCK_NB)
        except BlockingIOError:
            raise FolderBusy(
                f"the sweep folder {self.folder} is in use by another fydik sweep "
                f"({self._holders(name)}): running the same cases beside it would run each of them "
                "twice. Wait for it to finish, or stop it (its finished cases are kept) and run "
                "again"
            ) from None
        if handle is not None and exclusive:  # say who holds it
            self.handles[-1] = (handle, True)
            handle.seek(0)
            handle.truncate()
            handle.write(
                json.dumps(
                    {"pid": os.getpid(), "host": socket.gethostname(), "since": time.time(), "running": self.what}
                )
                + "\n"
            )
            handle.flush()
        return handle

    def _holders(self, name: str = SWEEP_LOCK) -> str:
        holders = []
        if name == SWEEP_LOCK:  # held shared by shard drivers, or by the driver of the whole sweep
            holders = [_holder(path) for path in sorted(self.folder.glob("shard-*-of-*.lock")) if _held(path)]
        return "; ".join(holders or [_holder(self.folder / name)])

    def release(self):
        for handle, named in reversed(self.handles):
            if named:
                try:
                    handle.seek(0)
                    handle.truncate()  # no holder named once it is free
                except OSError:
                    pass
            handle.close()  # and the lock with it
        self.handles = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def _held(path: Path) -> bool:
    """Whether an open file holds a lock on `path` now (tried, and let go at once)."""
    try:
        with open(path, "a+") as handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(handle, fcntl.LOCK_UN)
            return False
    except OSError:
        return False


def _holder(path: Path) -> str:
    try:
        data = json.loads(path.read_text(encoding="utf-8") or "{}")
    except (OSError, ValueError):
        data = {}
    if not isinstance(data, dict) or "pid" not in data:
        return "a driver that did not say who it is"
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(data["since"])) if "since" in data else "?"
    return f"pid {data['pid']} on {data.get('host', '?')}, {data.get('running', 'running')} since {since}"
