"""What two threads can gain on this machine at all: a loop that only streams memory and
a loop that only computes, each on one thread and on two (numba prange, as the parallel
engine). The parallel engine's speed-up on the lattice lies between the two: its element
loops compute, its point passes and RK combinations stream.

    python benchmarks/parallel_ceiling.py
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from numba import get_num_threads, njit, prange  # noqa: E402

import fydik_cli.engine  # noqa: E402,F401  (the engine's numba settings)


@njit(fastmath=True)
def stream(a):
    total = 0.0
    for i in range(a.size):
        total += a[i]
    return total


@njit(fastmath=True, parallel=True)
def stream_parallel(a, parts):
    totals = np.zeros(parts)
    for c in prange(parts):
        lo, hi = a.size * c // parts, a.size * (c + 1) // parts
        total = 0.0
        for i in range(lo, hi):
            total += a[i]
        totals[c] = total
    return totals.sum()


@njit
def compute(a, repeats):
    for i in range(a.size):
        x = a[i]
        for _ in range(repeats):
            x = math.sqrt(x * x + 1.0) * 0.999
        a[i] = x


@njit(parallel=True)
def compute_parallel(a, repeats, parts):
    for c in prange(parts):
        for i in range(a.size * c // parts, a.size * (c + 1) // parts):
            x = a[i]
            for _ in range(repeats):
                x = math.sqrt(x * x + 1.0) * 0.999
            a[i] = x


def median_seconds(fn, *args, runs=9):
    fn(*args)
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - started)
    return float(np.median(times))


def main():
    parts = get_num_threads()
    print(f"threads: {parts}\n")
    print("| loop | data | one thread | two threads | speed-up |")
    print("|---|---|---|---|---|")
    for megabytes in (1, 16, 64, 256):
        a = np.ones(megabytes * 131072)
        one, two = median_seconds(stream, a), median_seconds(stream_parallel, a, parts)
        gb = megabytes / 1024
        print(f"| streaming sum | {megabytes} MB | {gb / one:.1f} GB/s | {gb / two:.1f} GB/s | **{one / two:.2f}** |")
    a = np.ones(10_000)
    one, two = median_seconds(compute, a, 2000), median_seconds(compute_parallel, a, 2000, parts)
    print(f"| sqrt chain (compute only) | 80 kB | {one * 1e3:.0f} ms | {two * 1e3:.0f} ms | **{one / two:.2f}** |")


if __name__ == "__main__":
    main()
