"""Load–displacement path and shapes of scenarios/shallow_arch.yaml (docs/pictures/shallow_arch.png).

    fydik run scenarios/shallow_arch.yaml
    python scripts/plot_arch.py shallow_arch.nc [-o docs/pictures/shallow_arch.png]

The load on the crown is P = -reaction_y there: the drive's force on the crown, downwards
(the run is slow and lightly damped, so inertia and damping take a negligible part of it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]


def crown_path(ds, crown: str = "arch.10"):
    """(crown displacement downwards (m), load P (N), crown index)."""
    ids = [str(v) for v in ds.point_id.values]
    c = ids.index(crown)
    u = -(ds.y.values[:, c] - ds.node_y.values[c])
    return u, -ds.reaction_y.values[:, c], c


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("result", nargs="?", default="shallow_arch.nc")
    parser.add_argument("-o", "--output", default=str(ROOT / "docs" / "pictures" / "shallow_arch.png"))
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = fydik.open_result(args.result)
    u, load, _ = crown_path(ds)
    rise = float(ds.node_y.values.max() - ds.node_y.values.min())
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    left.plot(u / rise, load, lw=1.5)
    left.axhline(0, color="0.6", lw=0.8)
    limit = int(np.argmax(np.where(u < rise, load, -np.inf)))
    left.plot(u[limit] / rise, load[limit], "o", color="C3")
    left.annotate(
        f"limit load {load[limit]:.2f} N", (u[limit] / rise, load[limit]), textcoords="offset points", xytext=(8, 4)
    )
    left.set_xlabel("crown displacement u / h")
    left.set_ylabel("crown load P = dW/du (N)")
    left.set_title("displacement control through the snap")
    left.set_ylim(min(load.min() * 1.3, -1), 2 * load[limit])
    left.grid(alpha=0.3)
    order = np.argsort(ds.node_x.values)
    for target in (0.0, u[limit] / rise, 1.0, 1.7, 2.4):
        k = int(np.argmin(np.abs(u / rise - target)))
        right.plot(ds.x.values[k, order], ds.y.values[k, order], "-o", ms=2, label=f"u = {u[k] / rise:.2f} h")
    right.legend(fontsize=8, loc="lower center", ncol=3)
    right.set_title("shapes (vertical scale exaggerated): the asymmetric snap")
    right.set_xlabel("x (m)")
    right.set_ylabel("y (m)")
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}: limit load {load[limit]:.3f} N at u = {u[limit] / rise:.3f} h")


if __name__ == "__main__":
    main()
