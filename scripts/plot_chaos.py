"""Sensitive dependence on initial conditions: runs scenarios/double_pendulum.yaml with
delta = 0 and 1e-9 rad and draws the separation of the lower bobs (docs/pictures/chaos.png).

    python scripts/plot_chaos.py [-o docs/pictures/chaos.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fydik_cli as fydik

ROOT = Path(__file__).resolve().parents[1]


def separation(delta: float = 1e-9, end_time: float | None = None):
    """(time, distance between the lower bobs of the runs with delta = 0 and `delta`, the first run)."""
    runs = []
    for value in (0.0, delta):
        overrides = [f"parameters.delta={value}"] + ([f"solver.end_time={end_time}"] if end_time else [])
        runs.append(fydik.simulate(fydik.load_file(ROOT / "scenarios" / "double_pendulum.yaml", overrides)))
    a, b = runs
    distance = np.hypot(a.x.values[:, 2] - b.x.values[:, 2], a.y.values[:, 2] - b.y.values[:, 2])
    return a.time.values, distance, a


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=str(ROOT / "docs" / "pictures" / "chaos.png"))
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, d, a = separation()
    fit = (t > 2) & (t < 10)
    rate, offset = np.polyfit(t[fit], np.log(d[fit]), 1)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    left.semilogy(t, d, lw=1.2, label="|r₂(δ = 10⁻⁹) − r₂(δ = 0)|")
    left.semilogy(t[fit], np.exp(offset + rate * t[fit]), "--", color="C3", label=f"e^(λt), λ = {rate:.2f}/s")
    left.set_xlabel("time (s)")
    left.set_ylabel("separation of the lower bobs (m)")
    left.legend()
    left.set_title("two runs 10⁻⁹ rad apart")
    right.plot(a.x.values[:, 2], a.y.values[:, 2], lw=0.5)
    right.plot([0], [0], "ko")
    right.set_aspect("equal")
    right.set_title("path of the lower bob (δ = 0)")
    right.set_xlabel("x (m)")
    right.set_ylabel("y (m)")
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}: lambda = {rate:.3f}/s")


if __name__ == "__main__":
    main()
