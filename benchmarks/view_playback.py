"""Playback frame rate of `fydik view` for a large structure (issue 18: >= 30 frames/s
for 10^5 springs).

    python benchmarks/view_playback.py [--size 160] [--frames 61] [--renderer auto]

Runs the benchmark lattice (size x size points: 160 gives 101,442 springs) for a few
frames, serves it with `fydik view`, and plays frames in headless Chromium (Debian's,
driven by Playwright: no GPU here, so WebGL is software, SwiftShader, and the page picks
its Raster renderer). The page's own `fydik.measure(n)` loads the frames first (through
the server, as binary blocks), then draws one new frame per animation frame and reports
frames/s and the drawing time per frame. The browser's animation frames are paced at
60/s, so 60 is the ceiling.
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import fydik_cli as fydik

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lattice_scenario import lattice_data  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=160)
    parser.add_argument("--frames", type=int, default=61)
    parser.add_argument("--renderer", default="auto", choices=["auto", "raster", "webgl", "2d"])
    parser.add_argument("--result", type=Path, help="an existing result file to play instead")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="fydik-view-playback-"))
    result = args.result
    if result is None:
        data = lattice_data(args.size, args.size, end_time=(args.frames - 1) * 5e-3)
        data["output"] = {"every": 5, "variables": ["position", "spring_force"]}
        result = fydik.run(fydik.load_data(data), folder / "big.nc").path  # (too large for a YAML file)
    server = subprocess.Popen(
        [sys.executable, "-m", "fydik_cli", "view", str(result), "--no-browser", "-q"],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        url = server.stdout.readline().strip()
        if args.renderer != "auto":
            url += f"?renderer={args.renderer}"
        with sync_playwright() as p:
            browser = p.chromium.launch(
                executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox", "--disable-gpu"]
            )
            page = browser.new_page(viewport={"width": 1280, "height": 760})
            page.goto(url)
            page.wait_for_function("window.fydik && fydik.ready && fydik.drawn > 0", timeout=600_000)
            page.evaluate("fydik.measure(5)")  # warm up
            got = page.evaluate(f"fydik.measure({args.frames})")
            browser.close()
    finally:
        server.send_signal(signal.SIGINT)
        server.wait(timeout=120)
    print(
        f"{got['springs']:,} springs, {got['frames']} frames on a {got['canvas'][0]}x{got['canvas'][1]} canvas, "
        f"renderer {got['renderer']} (headless Chromium, software rendering): {got['fps']:.1f} frames/s, "
        f"{got['draw_ms']:.1f} ms drawing per frame"
    )


if __name__ == "__main__":
    main()
