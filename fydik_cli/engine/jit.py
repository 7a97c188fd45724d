"""How the engine's kernels are compiled: `kernel`, `internal` and `inlined` share their
options, so that every kernel agrees, and differ only in what numba builds around them
(the wrappers and separate libraries are most of a cold start: ~14 s instead of ~24 s).

`_nrt=False` turns off numba's reference counting inside the kernels. The kernels never
allocate (all arrays come from the caller, which keeps them alive), and counting costs an
atomic call per array view: hundreds per right-hand-side evaluation, ~2 µs, more than the
forces of a 100-point scene. numba then refuses any allocation in a kernel at compile
time. (The option is numba's own, used by its `register_jitable`.) A callee compiled for
a kernel inherits the options it does not set itself, `_nrt` among them, and numba keeps
one compiled version per signature (the first caller's options win); so the parallel
engine's loops (parallel.py), whose thread launch allocates, keep numba's default.
"""

from __future__ import annotations

from numba import njit

kernel = njit(cache=True, error_model="numpy", _nrt=False, no_cfunc_wrapper=True)
"""A compiled, cached engine kernel (see the module docstring). No cfunc wrapper: nothing
takes a kernel as a first-class function, and for a kernel that takes the Scene the wrapper
(~420 flattened arguments) is most of its LLVM IR."""

internal = njit(cache=True, error_model="numpy", _nrt=False, no_cfunc_wrapper=True, no_cpython_wrapper=True)
"""A kernel only ever called from other kernels: no CPython wrapper either (unboxing the
Scene's ~60 arrays costs ~0.5 s of cold compile per kernel that takes it)."""

inlined = njit(cache=True, error_model="numpy", _nrt=False, no_cfunc_wrapper=True, inline="always")
"""Inlined into its callers by numba (one library fewer to link and re-generate code for)."""
