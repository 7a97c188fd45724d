"""Draw every force law's curve along a loading path (docs/pictures/laws.png).

The curves come from the engine's own kernels (engine/laws.py, engine/history.py),
driven along a path of elongations with the history committed at every point, as the
time loop commits it at every accepted step.

    python scripts/plot_laws.py [-o docs/pictures/laws.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fydik_cli.compile import compile_scene
from fydik_cli.engine import codes
from fydik_cli.engine.history import response
from fydik_cli.engine.laws import law_value
from fydik_cli.scenario import load_text

LAWS = [
    ("brittle", "{type: brittle, k: 1000, tension_limit: 0.01, compression_limit: 0.02}", [0, 0.008, -0.015, 0.03]),
    (
        "softening (linear)",
        "{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2}",
        [0, 0.02, -0.005, 0.03, 0.0, 0.05],
    ),
    (
        "softening (exponential)",
        "{type: softening, k: 1000, limit: 0.01, fracture_energy: 0.2, softening: exponential}",
        [0, 0.02, 0.0, 0.04, 0.0, 0.08],
    ),
    (
        "plastic (hardening H = 200)",
        "{type: plastic, k: 1000, yield_force: 5, hardening: 200}",
        [0, 0.02, -0.02, 0.025],
    ),
    ("tension_only (gap 0.005)", "{type: tension_only, k: 1000, gap: 0.005}", [-0.01, 0.02]),
    ("compression_only (gap 0.005)", "{type: compression_only, k: 1000, gap: 0.005}", [-0.02, 0.01]),
]


def law_of(text: str):
    scenario = f"""
name: law
points:
  - {{id: a, x: 0, y: 0, mass: 1, fixed: [x, y]}}
  - {{id: b, x: 1, y: 0, mass: 1, fixed: [x, y]}}
springs:
  - {{points: [a, b], function: {text}}}
solver: {{step: 1, end_time: 1}}
"""
    sc = compile_scene(load_text(scenario)).scene
    return int(sc.spring_law[0]), sc.law_pool, int(sc.spring_start[0])


def curve(text: str, legs: list[float]):
    kind, pool, start = law_of(text)
    path = np.concatenate([np.linspace(a, b, 400) for a, b in zip(legs, legs[1:])])
    forces, s0, s1, broken = [], 0.0, 0.0, 0.0
    for x in path:
        if kind < codes.HISTORY:
            forces.append(law_value(kind, pool, start, x))
        elif broken:
            forces.append(0.0)
        else:
            f, s0, s1, _, broken = response(kind, pool, start, x, s0, s1)
            forces.append(f)
    return path, np.array(forces)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "-o", "--output", default=str(Path(__file__).resolve().parents[1] / "docs" / "pictures" / "laws.png")
    )
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 7), constrained_layout=True)
    for ax, (title, text, legs) in zip(axes.flat, LAWS):
        x, f = curve(text, legs)
        ax.plot(x * 1e3, f, lw=1.6)
        ax.plot(x[0] * 1e3, f[0], "o", ms=4, color="C1")
        ax.axhline(0, color="0.7", lw=0.6)
        ax.axvline(0, color="0.7", lw=0.6)
        ax.set_title(title)
        ax.set_xlabel("elongation dl (mm)")
        ax.set_ylabel("force F (N)")
    fig.suptitle("fydik force laws along a loading path (k = 1000 N/m; the dot is the start)")
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
