"""What `fydik run --view` costs the run it watches (issue 18: a few percent at most).

    python benchmarks/view_cost.py [--size 60] [--end-time 20] [--every 100] [--pairs 3]

The same run (the benchmark lattice, size x size points, RK4 h = 1e-3, a frame every
`--every` steps) alternately without and with `--view`; with `--view` a page in headless
Chromium (Debian's, driven by Playwright) follows the run, as a person watching would.
For each run: the run process's own CPU time (user + system, its threads included, the
viewer's child process and the browser excluded: read from /proc at the moment the run
says it has ended) and its wall time up to that moment. Printed: both, per pair, and the
ratios of the medians (with / without). The wall-time ratio also holds what the viewer
and the browser take from the run's cores (this machine has 2).
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lattice_scenario import lattice_data  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def own_cpu(pid: int) -> float:
    """User + system CPU seconds of the process itself (not of its children)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def plain(scenario: Path, out: Path) -> tuple[float, float]:
    began = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(out), "-q"])
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - began
    assert os.waitstatus_to_exitcode(status) == 0
    return usage.ru_utime + usage.ru_stime, wall


def viewed(scenario: Path, out: Path, browser) -> tuple[float, float, int]:
    began = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "fydik_cli", "run", str(scenario), "-o", str(out), "-q", "--view", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    url = proc.stdout.readline().strip()
    page = browser.new_page()
    page.goto(url)
    for line in proc.stderr:  # the page follows the run meanwhile
        if "the run has ended" in line:
            break
    cpu, wall = own_cpu(proc.pid), time.perf_counter() - began
    page.wait_for_function(
        "fydik.meta && fydik.meta.frames > 0 && fydik.drawnFrame === fydik.meta.frames - 1", timeout=120_000
    )
    seen = page.evaluate("fydik.drawn")
    page.close()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=120)
    return cpu, wall, seen


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=60)
    parser.add_argument("--end-time", type=float, default=20.0)
    parser.add_argument("--every", type=int, default=100)
    parser.add_argument("--pairs", type=int, default=3)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="fydik-view-cost-"))
    data = lattice_data(args.size, args.size, end_time=args.end_time)
    data["output"] = {"every": args.every}
    scenario = folder / "lattice.yaml"
    scenario.write_text(yaml.safe_dump(data))
    springs = len(data["springs"])
    steps = round(args.end_time / 1e-3)
    print(
        f"lattice {args.size}x{args.size}: {len(data['points']):,} points, {springs:,} springs, {steps:,} RK4 steps, "
        f"{steps // args.every + 1:,} frames; headless Chromium (software rendering) following the run"
    )
    os.environ.setdefault("FYDIK_NUMBA_BASE", str(folder / "numba"))
    plain(scenario, folder / "warm.nc")  # compile once, outside the measurements
    rows = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox", "--disable-gpu"]
        )
        for k in range(args.pairs):
            first, second = (plain, viewed) if k % 2 == 0 else (viewed, plain)
            done = {}
            for how in (first, second):
                done[how.__name__] = how(
                    scenario, folder / f"{how.__name__}{k}.nc", *([browser] if how is viewed else [])
                )
            (cpu0, wall0), (cpu1, wall1, seen) = done["plain"], done["viewed"]
            rows.append((cpu0, wall0, cpu1, wall1))
            print(
                f"pair {k + 1}: without --view {cpu0:6.2f} s CPU {wall0:6.2f} s wall; with --view {cpu1:6.2f} s CPU "
                f"{wall1:6.2f} s wall ({seen} frames drawn by the page)"
            )
        browser.close()
    med = [statistics.median(r[i] for r in rows) for i in range(4)]
    print(
        f"medians: without {med[0]:.2f} s CPU, {med[1]:.2f} s wall; with --view {med[2]:.2f} s CPU, {med[3]:.2f} s wall"
    )
    print(
        f"ratio of the medians with/without --view: CPU time of the run {med[2] / med[0]:.3f}, wall time "
        f"{med[3] / med[1]:.3f}"
    )
    cpu = [r[2] / r[0] for r in rows]
    wall = [r[3] / r[1] for r in rows]
    print(
        f"ratios within each pair (the two runs next in time, under the same load): CPU "
        f"{', '.join(f'{q:.3f}' for q in cpu)} (median {statistics.median(cpu):.3f}); wall "
        f"{', '.join(f'{q:.3f}' for q in wall)} (median {statistics.median(wall):.3f})"
    )


if __name__ == "__main__":
    main()
