"""The frame buffer of a run: a record of frame arrays (engine/scene.FrameRecord) for the
kernels to fill, each field as wide as the variable table (variables.py) makes it for the
variables the run writes (zero wide for the others: `measure` skips them)."""

from __future__ import annotations

from . import variables
from .compile import CompiledScene
from .engine.scene import FrameRecord, new_frames
from .solvers import METHODS


def scene_sizes(compiled: CompiledScene) -> dict[str, int]:
    """The sizes of variables.py for a compiled scene (its history elements counted)."""
    sc = compiled.scene
    return variables.sizes(
        compiled.n_points,
        len(compiled.spring_ids),
        len(compiled.rotational_ids),
        sc.spring_history.shape[0],
        sc.rot_history.shape[0],
        static=not METHODS[compiled.method].dynamic,
        arc_length=compiled.control == "arc_length",
        contact=sc.contact_radius.size > 0,
    )


class Frames:
    """A reusable buffer of `capacity` frames for the variables of the chosen groups."""

    def __init__(self, compiled: CompiledScene, groups, capacity: int):
        self.widths = variables.field_widths(scene_sizes(compiled), groups)
        self.record: FrameRecord = new_frames(capacity, **self.widths)

    @property
    def time(self):
        return self.record.time

    def head(self, count: int) -> FrameRecord:
        """The first `count` frames (views)."""
        return FrameRecord(*(values[:count] for values in self.record))

    @staticmethod
    def bytes_per_frame(compiled: CompiledScene, groups) -> int:
        """Memory of one frame of the buffer (float64): its time and its fields."""
        return 8 * (1 + sum(variables.field_widths(scene_sizes(compiled), groups).values()))
