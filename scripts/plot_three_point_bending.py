"""Load–deflection curve and crack path of scenarios/studies/three_point_bending.yaml.

    fydik run scenarios/studies/three_point_bending.yaml              # writes three_point_bending.nc (~30 s)
    python scripts/plot_three_point_bending.py three_point_bending.nc [-o docs/pictures/three_point_bending.png]

The load P is the force of the press: minus the sum of the reactions (output group
`reaction`) of the prescribed (loaded) points.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]


def load_deflection(ds):
    """(deflection (m), load (N), loaded point indices) of the top-middle prescribed points."""
    x0, y0 = ds.node_x.values, ds.node_y.values
    top = np.flatnonzero(np.isclose(y0, y0.max()))
    middle = top[np.argsort(np.abs(x0[top] - 0.5 * (x0.min() + x0.max())))[:3]]
    deflection = -(ds.y.values[:, middle[0]] - y0[middle[0]])
    load = -ds.reaction_y.values[:, middle].sum(axis=1)  # the press pushes the loaded points down
    return deflection, load, middle


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", nargs="?", default="three_point_bending.nc")
    parser.add_argument("-o", "--output", default=str(ROOT / "docs" / "pictures" / "three_point_bending.png"))
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    ds = fydik.open_result(args.result)
    deflection, load, loaded = load_deflection(ds)
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(13, 4.2), gridspec_kw={"width_ratios": [1, 1.6]}, constrained_layout=True
    )
    left.plot(deflection * 1e6, load / 1e3, lw=1.5)
    peak = int(np.argmax(load))
    left.plot(deflection[peak] * 1e6, load[peak] / 1e3, "o", color="C3")
    left.annotate(
        f"peak {load[peak] / 1e3:.2f} kN",
        (deflection[peak] * 1e6, load[peak] / 1e3),
        textcoords="offset points",
        xytext=(8, 4),
    )
    left.set_xlabel("deflection at midspan (µm)")
    left.set_ylabel("load P (kN)")
    left.set_title("load–deflection: peak and softening")
    left.grid(alpha=0.3)

    last = ds.time.size - 1
    ends = ds.spring_points.values
    damage = ds.spring_damage.values[last]
    scale = 100.0
    x = ds.node_x.values + scale * (ds.x.values[last] - ds.node_x.values)
    y = ds.node_y.values + scale * (ds.y.values[last] - ds.node_y.values)
    segments = np.stack([np.stack([x[ends[:, 0]], y[ends[:, 0]]], 1), np.stack([x[ends[:, 1]], y[ends[:, 1]]], 1)], 1)
    intact = damage < 1.0
    lines = LineCollection(segments[intact], array=damage[intact], cmap="viridis", clim=(0, 1), linewidths=0.6)
    right.add_collection(lines)
    right.add_collection(LineCollection(segments[~intact], colors="red", linewidths=1.2, linestyles="dotted"))
    right.set_xlim(x.min() - 0.005, x.max() + 0.005)
    right.set_ylim(y.min() - 0.005, y.max() + 0.005)
    right.set_aspect("equal")
    fig.colorbar(lines, ax=right, label="spring damage (broken: red dotted)", shrink=0.8)
    right.set_title(f"crack path at {deflection[last] * 1e6:.0f} µm (displacements ×{scale:g})")
    dissipated = float(ds.material_dissipation.values[last])
    right.set_xlabel(f"x (m); dissipated by damage {dissipated:.3f} J")
    fig.savefig(args.output, dpi=110)
    print(
        f"wrote {args.output}: peak {load[peak]:.0f} N at {deflection[peak] * 1e6:.1f} µm, "
        f"final {load[last]:.0f} N at {deflection[last] * 1e6:.1f} µm, dissipated {dissipated:.4f} J"
    )


if __name__ == "__main__":
    main()
