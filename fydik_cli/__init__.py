"""fydik: discrete dynamical models of 2D structures (FyDiK2D).

The Python API, for notebooks and scripts::

    import fydik_cli as fydik
    scenario = fydik.load_file("scenarios/cantilever.yaml", overrides=["solver.end_time=0.1"])
    scenario = fydik.load_data({"name": "osc", ...})   # or a scenario built as data (dicts, lists)
    ds = fydik.simulate(scenario)          # xarray.Dataset in memory, time in seconds
    ds = fydik.simulate(scenario, progress=True)       # with a progress bar (terminal or notebook)
    fydik.run(scenario, "out.nc")          # or write the netCDF file, as `fydik run` does
    ds = fydik.open_result("out.nc")       # open a result with time in seconds
    fig = fydik.plot_result(ds, [0, 0.5], histories=["point:p10:y"], energy=True)  # a Figure
    fydik.write_animation(ds, "out.gif")   # a movie of the structure (needs matplotlib)
"""

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "load_file",
    "load_text",
    "load_data",
    "run",
    "simulate",
    "open_result",
    "ScenarioError",
    "RunError",
    "plot_result",
    "plot_structure",
    "plot_histories",
    "write_animation",
]


def open_result(path, **kwargs):
    """Open a fydik netCDF file with xarray, with `time` in seconds since the start of the run."""
    import xarray as xr

    return xr.open_dataset(path, decode_times=False, **kwargs)


_LAZY = {
    "load_file": "scenario",
    "load_text": "scenario",
    "load_data": "scenario",
    "run": "runner",
    "simulate": "runner",
    "ScenarioError": "errors",
    "RunError": "errors",
    "plot_result": "plot",
    "plot_structure": "plot",
    "plot_histories": "plot",
    "write_animation": "animate",
}


def __getattr__(name):  # imported on first use, so `fydik --help` stays fast
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'fydik_cli' has no attribute '{name}'")


def __dir__():  # the lazily imported API too, for tab completion
    return sorted(set(globals()) | set(__all__))
