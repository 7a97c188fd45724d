"""Checksums of what a partial output file holds, so that a checkpoint can vouch for it.

A checkpoint says "the partial file holds these N frames and E events", and `--resume`
appends after them: frames damaged since (a torn write when the disk filled or the run was
killed, a bad sector, a byte changed by hand) would go into the complete file unnoticed,
with exit code 0. So the writer keeps a running CRC-32 of everything it writes, per
variable, as the file stores it (after the cast to float32 with `precision: float32`):

    '<variable>'          the frames of each time-varying variable, and the events, in order
    'created:<variable>'  read back once, at the first checkpoint: the attributes of each
                          variable, and the data of those that do not grow (ids, initial
                          coordinates, connectivity, units, ...), as the file was created

The global attributes are left out (a resume writes them again, and adds a line to
`history`), and so are variables added after the first checkpoint (a run's metrics, written
at its end): each sum names what it covers. The checkpoint stores these sums; `--resume`
recomputes them from the file, and refuses, naming the variables, when one differs.

Cost against coverage. Everything is covered, not only the last frame or the events: a
frame is stored in chunks that span several frames (all of them, for a small scene), and
the write of a later frame rewrites the whole chunk, so a torn write after a checkpoint can
damage any frame that shares its chunk, and a changed byte can be anywhere. The price is
one pass of CRC-32 over the bytes as they are written (zlib: about 1.8 GB/s here; SHA-256
ran at 0.66 GB/s), none for runs without checkpoints (sweeps, `simulate`), and one read of
the file on resume. Measured on the 316 × 316 benchmark lattice with a frame every step,
all variables (12.7 MB per frame: the most output per step a run can write;
benchmarks/checksum_cost.py): 12–13 ms per step of CRC-32 in 145–190 ms per step of run
(SHA-256: 27 ms), so under 10 %, and about 0.1 ms per step with a frame every 100 steps; the
read-back of what the file was created with, once, 0.4–1 s (10^5 points, 4·10^5 springs:
their ids); a resume reads the file back at 400–600 MB/s.
"""

from __future__ import annotations

import zlib

import numpy as np

CREATED = "created:"
"""Prefix of the sums of what a variable was created with (attributes, fixed data)."""
GROWING = ("time", "event")
"""The dimensions along which a writer appends (frames, events)."""
READ_BYTES = 64 << 20
"""Resume reads the file back in slabs of about this many bytes."""


class Digest:
    """Running CRC-32s of the values appended to a file, by variable name (`sums`, what a
    checkpoint stores)."""

    def __init__(self, sums: dict[str, int] | None = None):
        self.sums: dict[str, int] = dict(sums or {})

    def add(self, name: str, values: np.ndarray) -> None:
        """Fold in the next values of `name` (stored dtype, C order: as the file holds them)."""
        self.sums[name] = zlib.crc32(_bytes(values), self.sums.get(name, 0))

    def add_created(self, ds) -> None:
        """Add, once, what each variable of the file was created with (read back from it)."""
        self.sums.update({CREATED + name: created_sum(var) for name, var in ds.variables.items()})

    @property
    def has_created(self) -> bool:
        return any(name.startswith(CREATED) for name in self.sums)

    def growing(self) -> Digest:
        """Only the sums of what grows (frames, events)."""
        return Digest({name: value for name, value in self.sums.items() if not name.startswith(CREATED)})


def _bytes(values) -> np.ndarray | bytes:
    values = np.ascontiguousarray(values)
    if values.dtype == object:  # strings (ids)
        return "\0".join(map(str, values.ravel())).encode("utf-8", "surrogatepass")
    return values.reshape(-1).view(np.uint8)


def created_sum(var) -> int:
    """CRC-32 of a variable's dtype, dimensions and attributes, and of its data if it does
    not grow."""
    crc = zlib.crc32(f"{var.dtype} {var.dimensions}\n".encode())
    for key in var.ncattrs():
        value = np.asarray(var.getncattr(key))
        crc = zlib.crc32(f"{key}={value.dtype.str}:".encode(), crc)
        crc = zlib.crc32(_bytes(value), crc)
    if not var.dimensions or var.dimensions[0] not in GROWING:
        masked = var.mask
        var.set_auto_mask(False)  # what the file holds (an unwritten value is its fill value)
        try:
            crc = zlib.crc32(_bytes(np.asarray(var[...])), crc)
        finally:
            var.set_auto_mask(masked)
    return crc


def read_back(ds, names, frames: int, events: int) -> Digest:
    """The sums of `names` as the file holds them: the first `frames` frames and `events`
    events of each (a dataset opened with auto-masking off). Raises what netCDF raises on
    a damaged file, and KeyError for a variable it does not have."""
    found = Digest()
    for name in names:
        if name.startswith(CREATED):
            found.sums[name] = created_sum(ds.variables[name[len(CREATED) :]])
            continue
        var = ds.variables[name]
        if not var.dimensions or var.dimensions[0] not in GROWING:
            raise KeyError(name)
        count = frames if var.dimensions[0] == "time" else events
        if var.shape[0] < count:
            raise ValueError(
                f"its variable '{name}' has {var.shape[0]} values along {var.dimensions[0]}, fewer than {count}"
            )
        found.sums[name] = 0
        for start in range(0, count, slab(var)):
            found.add(name, np.asarray(var[start : min(count, start + slab(var))]))
    return found


def slab(var) -> int:
    """How many values along the growing dimension to read at once: about READ_BYTES."""
    row = max(1, var.dtype.itemsize * int(np.prod(var.shape[1:], dtype=np.int64)))
    return max(1, READ_BYTES // row)


def differences(expected: dict[str, int], found: Digest) -> list[str]:
    """The names whose sums differ."""
    return [name for name in expected if found.sums.get(name) != expected[name]]
