"""A movie of a result: the structure view of `plot.py`, redrawn frame by frame into a GIF
(Pillow, bundled with matplotlib) or an MP4 (ffmpeg, when it is installed).

The axis limits and the colour scale are fixed over the whole movie (they cover every
frame drawn), so motion and colour changes read truthfully from frame to frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plot import (
    PlotError,
    Structure,
    StructureStyle,
    color_label,
    color_norm,
    limits,
    seconds,
    structure_size,
    structure_title,
)

FORMATS = (".gif", ".mp4")


def animation_frames(count: int, limit: int) -> np.ndarray:
    """At most `limit` frame indices out of `count`, evenly spread, first and last included."""
    if limit < 1:
        raise PlotError(f"--frames {limit}: must be at least 1")
    if count <= limit:
        return np.arange(count)
    if limit == 1:
        return np.array([count - 1])
    # spacing >= 1, so rounding half up keeps the indices distinct (np.round's half-to-even would not)
    return np.floor(np.linspace(0, count - 1, limit) + 0.5).astype(np.int64)


def _writer(path: Path, fps: float):
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise PlotError(
                f"{path}: writing .mp4 needs ffmpeg, which is not installed (not on PATH): install "
                "it (e.g. apt install ffmpeg, conda install ffmpeg) or write a .gif",
                exit_code=1,
            )
        return animation.FFMpegWriter(fps=fps, codec="h264", extra_args=["-pix_fmt", "yuv420p"])
    raise PlotError(f"-o {path}: the movie is written as .gif or .mp4, not '{path.suffix or '(no suffix)'}'")


class Movie:
    """A movie of the structure, checked and laid out on construction (so a bad request
    fails before any frame is drawn); `write` draws and writes its frames."""

    def __init__(
        self,
        ds,
        path,
        *,
        fps: float = 20.0,
        frames: int = 200,
        color: str | None = None,
        broken: str | None = None,
        scale: float = 1.0,
        events: bool = False,
        dpi: int = 100,
    ):
        from matplotlib.figure import Figure

        self.path = Path(path)
        if not (fps > 0):
            raise PlotError(f"--fps {fps:g}: must be positive")
        self.fps, self.dpi = float(fps), int(dpi)
        self.writer = _writer(self.path, self.fps)
        for needed in ("x", "y"):
            if needed not in ds.variables:
                raise PlotError(f"the movie needs '{needed}', which the file does not have")
        self.t = seconds(ds)
        if self.t.size == 0:
            raise PlotError("the file has no frames")
        style = StructureStyle(color, broken, scale, events).resolve(ds)
        self.frames = animation_frames(self.t.size, frames)
        width, height = structure_size(ds, self.frames, style, panels=1)
        fig = self.figure = Figure(figsize=(width, height), dpi=self.dpi, layout="constrained")
        ax = fig.subplots()
        self.structure = Structure(ds, ax, style, color_norm(ds, style, self.frames))
        x0, x1, y0, y1 = limits(ds, self.frames, style.scale)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_xlabel("x (m)", fontsize=9)
        ax.set_ylabel("y (m)", fontsize=9)
        fig.suptitle(structure_title(ds, style), fontsize=11)
        mappable = self.structure.draw(int(self.frames[0])).mappable()
        if mappable is not None:
            bar = fig.colorbar(mappable, ax=ax, shrink=0.9, aspect=25)
            bar.set_label(color_label(ds, style), fontsize=9)
            bar.ax.tick_params(labelsize=8)
        handles = self.structure.legend_handles()
        if handles:
            fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8, frameon=False)
        self.clock = ax.set_title(f"t = {self.t[-1]:.6g} s", fontsize=10)
        fig.draw_without_rendering()  # lay out once: every frame then has the same geometry
        fig.set_layout_engine("none")
        self.digits = max(4, int(np.ceil(np.log10(max(self.t.size, 10)))) + 1)

    def write(self, progress=None) -> Path:
        """Draw every frame into the file; progress(done, total) after each."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.writer.saving(self.figure, str(self.path), self.dpi):
            for done, frame in enumerate(self.frames, 1):
                self.structure.draw(int(frame))
                self.clock.set_text(f"t = {self.t[frame]:.{self.digits}g} s")
                self.writer.grab_frame()
                if progress is not None:
                    progress(done, len(self.frames))
        return self.path


def write_animation(
    ds,
    path,
    *,
    fps: float = 20.0,
    frames: int = 200,
    color: str | None = None,
    broken: str | None = None,
    scale: float = 1.0,
    events: bool = False,
    dpi: int = 100,
    progress=None,
) -> Path:
    """Write a movie of the structure over time to `path` (.gif or .mp4) and return the path.

    frames: at most this many frames, evenly subsampled (first and last included);
    progress(done, total) is called after each frame. Options as for `plot.plot_structure`."""
    return Movie(
        ds, path, fps=fps, frames=frames, color=color, broken=broken, scale=scale, events=events, dpi=dpi
    ).write(progress)
