"""The progress bar of a run: simulated time of end_time, steps per second, time left.

In a terminal rich draws it live. In a Jupyter notebook rich's own live display needs
ipywidgets, so there the bar is one output that IPython's display updates in place
(`display_id`), which every notebook front end supports."""

from __future__ import annotations

import time
from contextlib import contextmanager

NOTEBOOK_REFRESH = 0.25
"""Seconds between updates of the notebook's output (the terminal's bar refreshes 4 times a second)."""


@contextmanager
def run_progress(end_time: float, console=None):
    """Yields `update(t, step)`, the `progress` callback of `runner.run`."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    console = console or Console()
    notebook = console.is_jupyter
    columns = (
        TextColumn("[bold]t[/] = {task.fields[t]:.4g} / {task.fields[end]:.4g} s"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TextColumn("{task.fields[rate]} steps/s"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    progress = Progress(*columns, console=console, transient=False, refresh_per_second=4, auto_refresh=not notebook)
    task = progress.add_task("run", total=end_time, t=0.0, end=end_time, rate="compiling")
    start, first, shown = None, 0, 0.0
    if notebook:
        from IPython.display import display

        output = display(progress.get_renderable(), display_id=True)

    def update(t: float, step: int) -> None:
        nonlocal start, first, shown
        now = time.perf_counter()
        if start is None:  # the first call comes once the engine is compiled (or resumed)
            start, first = now, step
        rate = f"{(step - first) / (now - start):,.0f}" if now > start else "-"
        progress.update(task, completed=t, t=t, rate=rate)
        if notebook and (now - shown >= NOTEBOOK_REFRESH or t >= end_time):
            output.update(progress.get_renderable())
            shown = now

    if notebook:
        yield update
        output.update(progress.get_renderable())
        return
    with progress:
        yield update
