"""`fydik view result.nc --html out.html`: the viewer as one self-contained file, to attach
to a report or a mail. The page, its script, uPlot and the data are inlined: the structure
(as the server describes it), the energies at every frame, and the frames of the variables
the page draws (positions, the colour quantities, damage) as base64 float32. Above the size
limit the frames are subsampled evenly (first and last kept, as `fydik animate` does);
when not even two frames fit, it refuses.
"""

from __future__ import annotations

import base64
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..animate import animation_frames
from ..plot import PlotError
from . import scene
from .server import STATIC


@dataclass
class Written:
    frames: int
    total: int
    size: int


def embedded_variables(meta: dict) -> list[str]:
    """What the page draws: positions, the colour quantities, damage."""
    names = ["x", "y", *(c["variable"] for c in meta["colors"].values())]
    names += [n for n in ("spring_damage", "rotational_damage") if n in meta["variables"]]
    return list(dict.fromkeys(names))


def write_html(source, path: str | Path, limit: int) -> Written:
    """Write the page with the frames embedded into `path`, at most `limit` bytes."""
    path = Path(path)
    state = source.refresh()
    ds = source.dataset()
    meta = scene.describe(ds, state)
    names = embedded_variables(meta)
    total = state.frames
    if total == 0:
        raise PlotError("the file has no frames")
    energy = scene.energies(ds, total) if meta["energy"] else None
    per_frame = sum(4 * ds.sizes[meta["variables"][n]] for n in names) * 4 / 3  # base64 of float32
    page = _page()
    fixed = len(page) + len(json.dumps(meta)) + len(json.dumps(energy)) + 1024
    fits = int((limit - fixed) // per_frame) if limit > fixed else 0
    if fits < min(2, total):
        raise PlotError(
            f"--max-size {limit / 1e6:g} MB: not even two frames fit (the structure alone takes "
            f"{fixed / 1e6:.1f} MB, a frame {per_frame / 1e6:.1f} MB); raise --max-size or use "
            "fydik view (served)"
        )
    chosen = animation_frames(total, min(total, fits))
    values = {}
    for name in names:
        read = (
            [source.read([name], int(a), int(a) + 1)[name] for a in chosen]
            if len(chosen) < total
            else [source.read([name], 0, total)[name]]
        )
        values[name] = base64.b64encode(np.concatenate(read, axis=0).astype("<f4").tobytes()).decode("ascii")
    meta["frames"] = len(chosen)
    meta["time"] = [meta["time"][int(k)] for k in chosen]
    meta["variables"] = {n: meta["variables"][n] for n in names}
    meta["units"] = {n: meta["units"][n] for n in names}
    meta["histories"] = None
    meta["path"] = path.name
    if len(chosen) < total:
        meta["status"] = f"{meta['status']}; {len(chosen)} of {total} frames embedded"
    data = json.dumps({"meta": meta, "energy": energy, "frames": values}, separators=(",", ":"))
    text = page.replace("<!--DATA-->", f"<script>window.FYDIK_EMBEDDED = {_script_safe(data)};</script>")
    temporary = path.with_name(f".{path.name}.writing")
    try:
        temporary.write_text(text, encoding="utf-8")
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    return Written(len(chosen), total, len(text.encode("utf-8")))


def _script_safe(text: str) -> str:
    return text.replace("</", "<\\/")


def _page() -> str:
    """index.html with its style sheets and scripts inlined, and a place for the data."""
    html = (STATIC / "index.html").read_text(encoding="utf-8")
    for name in ("uPlot.min.css", "viewer.css"):
        html = html.replace(
            f'<link rel="stylesheet" href="static/{name}">',
            f"<style>\n{(STATIC / name).read_text(encoding='utf-8')}\n</style>",
        )
    scripts = "<!-- uPlot (MIT License, Copyright (c) 2022 Leon Sorokin): static/LICENSE.uPlot.txt -->\n"
    scripts += "".join(
        f"<script>\n{_script_safe((STATIC / name).read_text(encoding='utf-8'))}\n</script>\n"
        for name in ("uPlot.iife.min.js", "viewer.js")
    )
    html = html.replace(
        '<script src="static/uPlot.iife.min.js"></script>\n<script src="static/viewer.js"></script>',
        "<!--DATA-->\n" + scripts,
    )
    if "<!--DATA-->" not in html:
        raise RuntimeError("index.html lost the script tags standalone.py replaces")
    return html
