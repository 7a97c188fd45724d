"""How the engine's kernels are compiled: one decorator, so that every kernel agrees.

`_nrt=False` turns off numba's reference counting inside the kernels. The kernels never
allocate (all arrays come from the caller, which keeps them alive), and counting costs an
atomic call per array view: hundreds per right-hand-side evaluation, ~2 µs, more than the
forces of a 100-point scene. numba then refuses any allocation in a kernel at compile
time. (The option is numba's own, used by its `register_jitable`.) A kernel's callees are
compiled with its options, so the parallel engine's loops (parallel.py), whose thread
launch allocates, keep numba's default.
"""
from __future__ import annotations

from numba import njit

kernel = njit(cache=True, error_model="numpy", _nrt=False)
"""A compiled, cached engine kernel (see the module docstring)."""
