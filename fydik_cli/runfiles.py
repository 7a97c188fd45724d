"""The files a run owns, and the two rules that keep a run from destroying what is not its own.

A run writes its output through '<stem>.partial.nc', keeps its state in a checkpoint, and
replaces or deletes these files as it goes. So:

1. Every path is checked before anything runs (`check`): a usable file name in an existing
   folder, never the scenario file or a table it reads, never another of the run's own
   files, and never an existing file fydik did not write there (a run deletes its
   checkpoint when it completes, and a fresh run replaces the partial file). A path that
   breaks a rule is bad input: `PathError`, exit code 2, naming `-o` or the YAML key.
2. A run claims its files for its whole life (`claim`): an exclusive `flock` on a lock file
   beside each one ('.<name>.lock', holding the owner's pid), taken without waiting. A
   second run, or a `--resume`, to the same output, partial file or checkpoint is refused
   (`Busy`, exit code 1: nothing is wrong with the input, the files are taken) instead of
   mixing its frames into the first's or deleting its checkpoint. The kernel drops a lock
   when its process ends, killed or not: a lock file left by a killed run claims nothing.
"""

from __future__ import annotations

import os
import socket
from datetime import datetime
from pathlib import Path

from .errors import Busy, FydikError, PathError, Problem, RunError  # Busy, PathError: raised here

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
"""The first bytes of every HDF5 (netCDF-4) file: what a partial output or a checkpoint
starts with."""


# --- 1. which paths a run may use -----------------------------------------------------


def check(loaded, given, output: Path, checkpoint=None) -> None:
    """Before anything runs: PathError for a path the run must not use, RunError for a
    folder it cannot write in. `given` is the output as the user wrote it (`-o`, which
    may end with a slash that Path drops; None when it comes from the scenario),
    `output` the path the run writes, `checkpoint` its checkpoint.Settings (or None)."""
    from .output import partial_path

    out_where = _Where(loaded, given, ("output", "path") if loaded.scenario.output.path is not None else ("name",))
    text = str(given) if given is not None else loaded.scenario.output.path
    _check_name(text, output, out_where, "output")
    inputs = input_files(loaded)
    partial = partial_path(output)
    for path, what in ((output, "output"), (partial, "partial output")):
        for source, kind in inputs:
            if _same_file(path, source):
                raise PathError(
                    out_where.say(f"the {what} {path} would overwrite {kind} {source}: give another output file")
                )
    if output.exists() and file_kind(output) == "checkpoint":
        raise PathError(
            out_where.say(
                f"{output} is a fydik checkpoint (the state of an interrupted run): "
                "writing the output there would destroy it; give another output file"
            )
        )
    if partial.exists() and not _may_be_partial(partial):
        raise PathError(
            out_where.say(
                f"the partial output {partial} exists and is not a netCDF file fydik wrote: "
                "a run replaces it; remove it yourself or give another output file"
            )
        )
    if checkpoint is not None:
        declared = loaded.scenario.output.checkpoint
        custom = not isinstance(declared, bool) and declared.path is not None
        ck_where = _Where(loaded, None, ("output", "checkpoint", "path")) if custom else out_where
        ck = Path(checkpoint.path)
        label = "the checkpoint" if custom else "its checkpoint"
        if custom:
            _check_name(declared.path, ck, ck_where, "checkpoint")
        for path, what in ((output, "the output"), (partial, "the partial output")):
            if _same_file(ck, path):
                raise PathError(ck_where.say(f"{label} {ck} is {what} of the run: give the checkpoint its own file"))
        for source, kind in inputs:
            if _same_file(ck, source):
                raise PathError(
                    ck_where.say(
                        f"{label} {ck} is {kind}: a run deletes its checkpoint when it "
                        "completes; give the checkpoint its own file"
                    )
                )
        if ck.is_dir():
            raise PathError(ck_where.say(f"{label} path {ck} is a folder; give a file name"))
        if ck.exists() and file_kind(ck) not in ("checkpoint", "damaged"):
            raise PathError(
                ck_where.say(
                    f"{label} path {ck} holds a file that is not a fydik checkpoint: a run replaces its checkpoint and "
                    f"deletes it when it completes, so it leaves alone a file it did not write; remove it yourself "
                    f"or {'choose another output.checkpoint.path' if custom else 'set output.checkpoint.path'}"
                )
            )
    _check_writable(output.parent, "output", "with -o")
    if checkpoint is not None and checkpoint.enabled:
        _check_writable(Path(checkpoint.path).parent, "checkpoint", "with output.checkpoint.path")


def _check_name(text: str | None, path: Path, where: _Where, what: str):
    if text is not None and not str(text).strip():
        raise PathError(where.say(f"the {what} path is empty: give a file name, e.g. run.nc"))
    if text is not None and str(text).endswith(("/", os.sep) + ((os.altsep,) if os.altsep else ())):
        raise PathError(
            where.say(
                f"the {what} path '{text}' ends with a slash, so it names a folder: give a file "
                f"name (e.g. {text}run.nc)"
            )
        )
    try:  # netCDF/HDF5 take file names as UTF-8: bytes that are not (a surrogate escape) cannot be opened
        str(path.absolute()).encode("utf-8")
    except UnicodeEncodeError as exc:
        bad = str(path.absolute())[exc.start]
        raise PathError(
            where.say(
                f"the {what} path {ascii(str(path.absolute()))} holds the byte 0x{ord(bad) & 0xFF:02x}, which is "
                "not UTF-8 (netCDF file names are UTF-8): give a name in UTF-8"
            )
        ) from None
    if path.name in ("", ".", "..") or path.is_dir():
        raise PathError(where.say(f"the {what} path {path} is a folder: give a file name (e.g. {path / 'run.nc'})"))
    folder = path.parent
    if not folder.exists():
        raise PathError(where.say(f"the {what} folder {folder} does not exist (create it first)"))
    if not folder.is_dir():
        raise PathError(where.say(f"the {what} path {path} is inside {folder}, which is a file, not a folder"))


def _check_writable(folder: Path, what: str, elsewhere: str):
    if not os.access(folder, os.W_OK | os.X_OK):
        raise RunError(
            f"cannot write the {what} in {folder}: permission denied (choose another folder, e.g. "
            f"{elsewhere}, or make it writable)"
        )


class _Where:
    """Names where a path was given, for messages: `-o`, or a YAML key with its line."""

    def __init__(self, loaded, given, key: tuple):
        self.loaded, self.given, self.key = loaded, given, key

    def say(self, message: str) -> str:
        if self.given is not None:
            return f"-o {str(self.given)!r}: {message}"
        dotted = ".".join(self.key)
        for override in self.loaded.overrides:
            key = override.split("=", 1)[0].strip()
            if dotted == key or dotted.startswith(key + "."):
                return str(Problem(self.key, f"{message} (set by --set)"))
        return str(Problem(self.key, message, self._line()))

    def _line(self) -> int | None:
        if not self.loaded.text:
            return None
        from .scenario.yamlsource import parse

        try:
            lines = parse(self.loaded.text).lines
        except FydikError:
            return None
        return lines.get(self.key)


def input_files(loaded) -> list[tuple[Path, str]]:
    """The files the scenario was read from: (path, 'the scenario file' or 'the table ...')."""
    found = []
    if loaded.path is not None:
        found.append((Path(loaded.path), "the scenario file"))
    folder = Path(loaded.path).parent if loaded.path is not None else Path.cwd()
    for key in ("points", "springs", "rotational_springs"):
        for item in getattr(loaded.scenario, key) or ():
            table = getattr(item, "table", None)
            if isinstance(table, str):
                file = Path(table).expanduser()
                found.append((file if file.is_absolute() else folder / file, f"the table {table} of {key}"))
    return found


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # one does not exist (yet)
        return Path(os.path.abspath(a)) == Path(os.path.abspath(b))


def _may_be_partial(path: Path) -> bool:
    """An HDF5 file, or what a run killed as it created one leaves (an empty file, or one
    whose first bytes were never written)."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(512)
    except OSError:
        return False
    return head.startswith(HDF5_SIGNATURE) or not head.strip(b"\0")


def _starts_with(path: Path, prefix: bytes) -> bool:
    try:
        with open(path, "rb") as handle:
            return handle.read(len(prefix)) == prefix
    except OSError:
        return False


def file_kind(path: Path) -> str:
    """'checkpoint' (a fydik checkpoint), 'damaged' (an HDF5 file netCDF cannot read: at a
    checkpoint path, a checkpoint that was damaged, which a fresh run may replace),
    'netcdf' (another netCDF-4 file) or 'other'."""
    if not _starts_with(path, HDF5_SIGNATURE):
        return "other"
    import netCDF4

    try:
        with netCDF4.Dataset(path, "r") as ds:
            names = ds.ncattrs()
            title = ds.getncattr("title") if "title" in names else None
    except Exception:  # noqa: BLE001 - netCDF's errors on a damaged file are of many types
        return "damaged"
    return "checkpoint" if title == "fydik checkpoint" else "netcdf"


# --- 2. one run at a time per file ------------------------------------------------------


def lock_path(path: Path) -> Path:
    """'.<name>.lock' beside the file."""
    path = Path(path)
    return path.with_name(f".{path.name}.lock")


class Claim:
    """The exclusive hold of a run on its files, for as long as it lives (a context
    manager: released, and its lock files removed, on exit)."""

    def __init__(self, files: dict[Path, str], notice=None):
        self._held: list[tuple[Path, int]] = []
        try:
            for path, what in files.items():
                fd = _lock(Path(path), what, notice)
                if fd is not None:
                    self._held.append((lock_path(path), fd))
        except BaseException:
            self.release()
            raise

    def release(self):
        for lock, fd in reversed(self._held):
            try:  # removed while still held: whoever opens it after finds it gone and starts over
                os.unlink(lock)
            except OSError:
                pass
            os.close(fd)
        self._held = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def claim(files: dict[Path, str], notice=None) -> Claim:
    """Claim `files` ({path: what it is, for messages}) for this process; Busy (naming the
    process that holds one) if another has one of them. On a file system without `flock`
    the run goes on unclaimed, with a notice."""
    return Claim(files, notice)


def _lock(path: Path, what: str, notice) -> int | None:
    try:
        import fcntl
    except ImportError:  # not POSIX: no claims
        return None
    lock = lock_path(path)
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:  # a folder the run does not write in (checked before for those it does)
            if notice is not None:
                notice(
                    f"cannot create the lock file {lock} ({exc.strerror or exc}): make sure no other run writes {path}"
                )
            return None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise Busy(
                f"the {what} {path} is in use by another fydik run ({holder}): wait for it to end (or stop "
                f"it: --resume then continues it); to run both at once, give this one another "
                f"{'output.checkpoint.path' if what == 'checkpoint' else '-o'}"
            ) from None
        except OSError as exc:  # a file system without flock (some network file systems)
            os.close(fd)
            if notice is not None:
                notice(f"cannot lock {lock} ({exc.strerror or exc}): make sure no other run writes {path}")
            return None
        try:
            current = os.stat(lock)
        except FileNotFoundError:
            current = None
        opened = os.fstat(fd)
        if current is not None and (current.st_dev, current.st_ino) == (opened.st_dev, opened.st_ino):
            break
        os.close(fd)  # its owner removed it as we opened it: take the new one
    stamp = datetime.now().astimezone().isoformat(timespec="seconds")
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()} since {stamp}\n".encode(), 0)
    return fd


def _holder(fd: int) -> str:
    try:
        text = os.pread(fd, 300, 0).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    if not text.startswith("pid "):
        return "a process that is starting"
    host = f" on {socket.gethostname()} "
    return text.replace(host, " ", 1) if host in text else text


def held(path: Path) -> bool:
    """Whether a live process claims `path` (a sweep leaves the partial files of a case's
    still-running worker alone)."""
    try:
        import fcntl
    except ImportError:
        return False
    try:
        fd = os.open(lock_path(path), os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)
    return False


def remove_unless_claimed(path: Path, keep: bool = False) -> bool:
    """Remove `path` and its lock file (only the lock file: `keep`) unless a live run claims
    it: what killed runs left is cleared, what a run still going writes is not. True if
    they are gone."""
    path = Path(path)
    try:
        with claim({path: "file"}):
            if not keep:
                path.unlink(missing_ok=True)
    except Busy:
        return False
    except OSError:
        return not path.exists()
    return True
