"""Cost of what a checkpoint vouches for (fydik_cli/digest.py): the CRC-32s of the partial
file kept while the run writes, the read-back of what the file was created with (once, at
the first checkpoint), the sync a checkpoint does before it is written, and the read-back
a resume does to verify the file. The 316×316 lattice with a frame every step, all
variables: the most output per step a run can write.

    python benchmarks/checksum_cost.py 60 crc      # steps; with the checksums
    python benchmarks/checksum_cost.py 60 none     # the same with the checksums' CRC-32 skipped
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main(steps: int, mode: str, nx: int = 316):
    import netCDF4
    from lattice_scenario import lattice_data

    from fydik_cli import checkpoint as ck
    from fydik_cli import digest as dg
    from fydik_cli.runner import run
    from fydik_cli.scenario.loader import LoadedScenario
    from fydik_cli.scenario.models import Scenario
    from fydik_cli.scenario.topology import resolve

    data = lattice_data(nx, nx, end_time=steps * 1e-3)
    data["output"] = {"every": 1}
    scenario = Scenario.model_validate(data)
    topology, _ = resolve(scenario)
    loaded = LoadedScenario(scenario, topology, {}, "")
    spent = {"crc": 0.0, "static": 0.0, "sync": 0.0, "saves": 0}
    add, static, save = dg.Digest.add, dg.Digest.add_created, ck.Checkpointer.save

    def timed_add(self, name, values):
        tick = time.perf_counter()
        add(self, name, values)
        spent["crc"] += time.perf_counter() - tick

    def timed_static(self, ds):
        tick = time.perf_counter()
        static(self, ds)
        spent["static"] += time.perf_counter() - tick

    def timed_save(self, integrator, writer, step, last):
        tick = time.perf_counter()  # the block loop has synced: this is the checkpoint's own sync
        writer.sync()
        spent["sync"] += time.perf_counter() - tick
        spent["saves"] += 1
        return save(self, integrator, writer, step, last)

    dg.Digest.add = timed_add if mode == "crc" else (lambda self, name, values: None)
    dg.Digest.add_created = timed_static
    ck.Checkpointer.save = timed_save
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "lattice.nc"
        settings = ck.Settings(ck.default_path(target), every_steps=max(1, steps // 4), every_seconds=None)
        result = run(loaded, target, checkpoint=settings)
        size = result.path.stat().st_size
        tick = time.perf_counter()
        with netCDF4.Dataset(result.path) as ds:
            ds.set_auto_mask(False)
            names = [n for n, v in ds.variables.items() if v.dimensions and v.dimensions[0] == "time"]
            dg.read_back(ds, [*names, *(dg.CREATED + n for n in ds.variables)], result.frames, 0)
        verify = time.perf_counter() - tick
    print(
        f"{mode}: {steps} steps, {result.frames} frames ({size / 1e6:.0f} MB): {1e3 * result.wall_time / steps:.1f} "
        f"ms per step, of which CRC-32 {1e3 * spent['crc'] / steps:.1f} ms; read-back of the file as created "
        f"{spent['static']:.2f} s (once); the checkpoint's sync {1e3 * spent['sync'] / max(1, spent['saves']):.2f} ms "
        f"({spent['saves']} checkpoints); a resume's verification {verify:.1f} s ({size / 1e6 / verify:.0f} MB/s)"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 60, sys.argv[2] if len(sys.argv) > 2 else "crc")
