"""The progress bar of a run: simulated time of end_time, steps per second, time left.

rich draws it in a terminal, and in a Jupyter notebook too (as a live widget, which needs
ipywidgets; without it rich prints the bar once, at the end)."""
from __future__ import annotations

import time
from contextlib import contextmanager


@contextmanager
def run_progress(end_time: float, console=None):
    """Yields `update(t, step)`, the `progress` callback of `runner.run`."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    columns = (TextColumn("[bold]t[/] = {task.fields[t]:.4g} / {task.fields[end]:.4g} s"), BarColumn(),
               TextColumn("{task.percentage:>5.1f}%"), TextColumn("{task.fields[rate]} steps/s"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, console=console or Console(), transient=False, refresh_per_second=4) as progress:
        task = progress.add_task("run", total=end_time, t=0.0, end=end_time, rate="compiling")
        start, first = None, 0

        def update(t: float, step: int) -> None:
            nonlocal start, first
            if start is None:  # the first call comes once the engine is compiled (or resumed)
                start, first = time.perf_counter(), step
            elapsed = time.perf_counter() - start
            rate = f"{(step - first) / elapsed:,.0f}" if elapsed > 0 else "-"
            progress.update(task, completed=t, t=t, rate=rate)

        yield update
