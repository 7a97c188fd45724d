"""One driver per set of cases: advisory locks in the sweep folder, naming their holder.

A driver of the whole sweep holds `sweep.lock` exclusively; a shard's driver holds it
shared (shards run side by side) and its own `shard-K-of-N.lock` exclusively.
So a second driver of the same cases (the whole sweep twice, one shard twice, the whole
sweep beside a shard, a replan beside anything) is refused, and told who holds the folder
(pid, host, since when), instead of running every case a second time. flock(2) locks
belong to the open file and go with the process, however it ends: a killed driver leaves
no stale lock; on Linux they work over NFS too. Where the file system has no locks, the
sweep runs unlocked (with a note); on Windows there are none.
"""
from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

from ..errors import SweepError

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None

SWEEP_LOCK = "sweep.lock"


class FolderBusy(SweepError):
    """Another driver runs these cases now."""

    exit_code = 1


def shard_lock_name(shard: tuple[int, int]) -> str:
    return f"shard-{shard[0]}-of-{shard[1]}.lock"


class FolderLock:
    """The locks of one driver; `acquire` raises FolderBusy naming the holder."""

    def __init__(self, folder: Path, shard: tuple[int, int] | None = None, exclusive: bool = False):
        self.folder, self.shard = Path(folder), shard
        self.exclusive = exclusive or shard is None
        """Hold the whole folder (the whole sweep, or a replan), not only a shard of it."""
        self.handles: list = []
        """(open lock file, whether it names this driver)."""
        self.note: str | None = None
        """Why the folder could not be locked, when the file system has no locks."""

    def acquire(self) -> "FolderLock":
        if fcntl is None:
            self.note = "no file locks on this system: two drivers on this folder would run its cases twice"
            return self
        what = "the whole sweep" if self.shard is None else f"shard {self.shard[0]}/{self.shard[1]}"
        try:
            main = self._take(SWEEP_LOCK, self.exclusive, what)
            if main is None:
                return self
            if self.shard is not None and not self.exclusive:
                self._take(shard_lock_name(self.shard), True, what)
        except BaseException:
            self.release()
            raise
        return self

    def _take(self, name: str, exclusive: bool, what: str):
        handle = open(self.folder / name, "a+")
        try:
            fcntl.flock(handle, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH) | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise FolderBusy(self._busy(name, exclusive)) from None
        except OSError as exc:  # a file system without locks (ENOLCK, EOPNOTSUPP, ENOSYS)
            handle.close()
            self.note = f"cannot lock {self.folder / name} ({exc.strerror or exc}): two drivers on this folder " \
                        "would run its cases twice"
            return None
        self.handles.append((handle, exclusive))
        if exclusive:
            handle.seek(0)
            handle.truncate()
            handle.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "since": time.time(),
                                     "running": what}) + "\n")
            handle.flush()
        return handle

    def _busy(self, name: str, wanted_exclusive: bool) -> str:
        holders = []
        if name == SWEEP_LOCK and wanted_exclusive:  # held shared by shard drivers, or by one driver
            holders = [_holder(path) for path in sorted(self.folder.glob("shard-*-of-*.lock")) if _held(path)]
        if not holders:
            holders = [_holder(self.folder / name)]
        shown = "; ".join(holders)
        return (f"the sweep folder {self.folder} is in use by another fydik sweep ({shown}): running the same "
                "cases beside it would run each of them twice. Wait for it to finish, or stop it (its finished "
                "cases are kept) and run again")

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
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _held(path: Path) -> bool:
    """Whether another open file holds a lock on `path` now (tried, and let go at once)."""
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
