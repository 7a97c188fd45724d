"""The benchmark scene "lattice" (../shared/bench/README.md) as a fydik scenario.

Same points, springs and rotational springs in the same order as the C reference, built
as scenario data and passed through fydik's own validation and compilation.
"""

from __future__ import annotations


def lattice_data(
    nx: int, ny: int, step: float = 1e-3, end_time: float = 1.0, rotational: bool = True, damping: bool = True
) -> dict:
    def pid(ix, iy):
        return iy * nx + ix

    points = []
    for iy in range(ny):
        for ix in range(nx):
            point = {"id": pid(ix, iy), "x": float(ix), "y": float(iy), "mass": 1.0}
            if iy == 0:
                point["fixed"] = ["x", "y"]
            elif iy == ny - 1:
                point["velocity"] = [0.0, 0.1]
            points.append(point)
    springs = []
    for kind, (dx0, dy0, dx1, dy1), law in (
        ("h", (0, 0, 1, 0), "axis"),
        ("v", (0, 0, 0, 1), "axis"),
        ("d", (0, 0, 1, 1), "diagonal"),
        ("e", (1, 0, 0, 1), "diagonal"),
    ):
        for iy in range(ny - (dy0 or dy1)):
            for ix in range(nx - max(dx0, dx1)):
                springs.append(
                    {
                        "id": f"{kind}{pid(ix, iy)}",
                        "points": [pid(ix + dx0, iy + dy0), pid(ix + dx1, iy + dy1)],
                        "function": law,
                    }
                )
    rotational_springs = []
    if rotational:
        for iy in range(ny):
            for ix in range(nx - 2):
                rotational_springs.append(
                    {"springs": [f"h{pid(ix, iy)}", f"h{pid(ix + 1, iy)}"], "function": "bending"}
                )
        for iy in range(ny - 2):
            for ix in range(nx):
                rotational_springs.append(
                    {"springs": [f"v{pid(ix, iy)}", f"v{pid(ix, iy + 1)}"], "function": "bending"}
                )
    data = {
        "name": f"lattice-{nx}x{ny}",
        "functions": {
            "axis": {"type": "linear", "k": 100.0},
            "diagonal": {"type": "linear", "k": 50.0},
            "bending": {"type": "linear", "k": 10.0},
        },
        "points": points,
        "springs": springs,
        "rotational_springs": rotational_springs,
        "solver": {"method": "rk4", "step": step, "end_time": end_time},
        "output": {"every": max(1, round(end_time / step)), "variables": ["position", "velocity"]},
    }
    if damping:
        data["damping"] = {"c": 0.01}
    return data
