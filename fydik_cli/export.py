"""A result for ParaView (and pyvista), written through meshio: ParaView cannot read the
file's 1-D UGRID network, but reads VTK and XDMF.

Both formats hold the same mesh and arrays at every frame:
- points at their positions of the frame (z = 0), with point data `displacement` (from the
  initial position) and `velocity` (3 components, z = 0, as ParaView's vector filters want);
- springs as `line` cells, with cell data `spring_force`, `spring_elongation`, and the
  damage variables when the file has them;
- rotational springs as `vertex` cells at their centre point, with cell data `moment`,
  `rotation` (and their damage); each cell array is NaN on the cells of the other kind
  (vtu only, where the structure also has springs: meshio cannot write XDMF's mixed
  topology of lines and vertices).
A structure without springs or rotational springs gets one `vertex` cell per point.

`vtu`: a `.pvd` collection with one `.vtu` per frame (what ParaView and pyvista open
anywhere); `xdmf`: one `.xdmf` with one `.h5` beside it, the connectivity written once and
each frame's arrays appended (fewer, smaller files for long or large runs, read lazily).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .plot import PlotError, connectivity, initial_positions, seconds

FORMATS = ("vtu", "xdmf")
SPRING_DATA = ("spring_force", "spring_elongation", "spring_damage", "spring_plastic_elongation")
ROTATIONAL_DATA = ("moment", "rotation", "rotational_damage", "rotational_plastic_rotation")


@dataclass
class Exported:
    index: Path
    """The file to open: the .pvd or the .xdmf."""
    frames: int
    note: str | None = None
    """What the format could not hold, when so."""


def _vectors(x, y) -> np.ndarray:
    return np.column_stack([x, y, np.zeros_like(x)])


def mesh_of(ds):
    """(cells, cell data names by block, cell counts) of the structure, as meshio takes them."""
    springs = connectivity(ds, "spring_points", 2)
    joints = connectivity(ds, "rotational_spring_points", 3)
    blocks = []
    if len(springs):
        blocks.append(("line", springs.astype(np.int64)))
    if len(joints):
        blocks.append(("vertex", joints[:, 1:2].astype(np.int64)))
    if not blocks:
        blocks.append(("vertex", np.arange(ds.sizes["point"], dtype=np.int64)[:, None]))
    return blocks


def frame_data(ds, frame: int, blocks):
    """(points, point data, cell data) of one frame."""
    x = np.asarray(ds["x"].isel(time=frame).values, float)
    y = np.asarray(ds["y"].isel(time=frame).values, float)
    x0, y0 = initial_positions(ds)
    point_data = {"displacement": _vectors(x - x0, y - y0)}
    if "vx" in ds.variables and "vy" in ds.variables:
        point_data["velocity"] = _vectors(
            np.asarray(ds["vx"].isel(time=frame).values, float), np.asarray(ds["vy"].isel(time=frame).values, float)
        )
    cell_data = {}
    kinds = [kind for kind, _ in blocks]
    for names, target, dim in ((SPRING_DATA, "line", "spring"), (ROTATIONAL_DATA, "vertex", "rotational_spring")):
        if target not in kinds:  # (XDMF: the rotational springs left out)
            continue
        for name in names:
            if name in ds.variables and ds.sizes.get(dim, 0):
                values = np.asarray(ds[name].isel(time=frame).values, float)
                cell_data[name] = [values if kind == target else np.full(len(cells), np.nan) for kind, cells in blocks]
    return _vectors(x, y), point_data, cell_data


def export_result(ds, folder: str | Path, format_: str = "vtu", progress=None) -> Exported:
    """Write every frame of `ds` into `folder` as `format_` (vtu or xdmf); returns the index file."""
    import meshio

    if format_ == "xdmf":
        try:
            import h5py  # noqa: F401  (meshio writes XDMF's heavy data with it)
        except ImportError:
            raise PlotError(
                "--format xdmf needs h5py: pip install 'fydik[view]' (or pip install h5py)", exit_code=1
            ) from None
    if format_ not in FORMATS:
        raise PlotError(f"--format {format_}: choose one of {', '.join(FORMATS)}")
    for needed in ("x", "y"):
        if needed not in ds.variables:
            raise PlotError(f"the export needs '{needed}' (positions), which the file does not have")
    folder = Path(folder).absolute()
    if folder.exists() and not folder.is_dir():
        raise PlotError(f"-o {folder}: not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    t = seconds(ds)
    name = str(ds.attrs.get("title", "") or "result").replace("/", "_") or "result"
    blocks = mesh_of(ds)
    cells = [meshio.CellBlock(kind, data) for kind, data in blocks]
    if format_ == "vtu":
        entries = []
        width = max(4, len(str(t.size - 1)))
        for frame in range(t.size):
            points, point_data, cell_data = frame_data(ds, frame, blocks)
            piece = f"{name}_{frame:0{width}d}.vtu"
            meshio.write(folder / piece, meshio.Mesh(points, cells, point_data=point_data, cell_data=cell_data))
            entries.append(f'    <DataSet timestep="{float(t[frame])!r}" part="0" file={quoteattr(piece)}/>')
            if progress is not None:
                progress(frame + 1, t.size)
        index = folder / f"{name}.pvd"
        index.write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            + "\n".join(entries)
            + "\n  </Collection>\n</VTKFile>\n"
        )
        return Exported(index, t.size)
    index = folder / f"{name}.xdmf"
    x0, y0 = initial_positions(ds)
    note = None
    if len(blocks) > 1:  # meshio's XDMF writer fails on mixed topologies (line + vertex cells)
        note = "the XDMF file holds the springs only: the rotational springs' data is in --format vtu"
        blocks = blocks[:1]
        cells = cells[:1]
    # meshio writes the .h5 into the working directory (named after the .xdmf): write from the folder
    with contextlib.chdir(folder), meshio.xdmf.TimeSeriesWriter(index.name) as writer:
        writer.write_points_cells(_vectors(x0, y0), cells)
        for frame in range(t.size):
            points, point_data, cell_data = frame_data(ds, frame, blocks)
            # XDMF keeps one geometry: the frame's positions go in as point data `position`
            writer.write_data(float(t[frame]), point_data={**point_data, "position": points}, cell_data=cell_data)
            if progress is not None:
                progress(frame + 1, t.size)
    return Exported(index, t.size, note)
