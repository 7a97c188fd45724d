"""Sweeps on a real SLURM cluster: a job array of `--shard` tasks, and Dask workers started
by dask-jobqueue's SLURMCluster; both collected and compared with a local run.

Needs a running SLURM (root: `scripts/slurm/up.sh` brings up a single-node one; CI runs
it where it can); skipped otherwise.
"""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest
import xarray as xr

import fydik_cli as fydik
from fydik_cli.sweep import make_executor, make_plan, run_sweep
from fydik_cli.sweep.collect import collect
from fydik_cli.sweep.executors import Dask
from fydik_cli.sweep.manifest import read_manifest


def _slurm_up() -> bool:
    if shutil.which("sbatch") is None or shutil.which("sinfo") is None:
        return False
    try:
        states = subprocess.run(["sinfo", "-h", "-o", "%t"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.TimeoutExpired):
        return False
    return any(s.strip().rstrip("*") in ("idle", "mix", "alloc") for s in states.split())


pytestmark = pytest.mark.skipif(not _slurm_up(), reason="no running SLURM (sudo scripts/slurm/up.sh)")

SWEEP = """
metrics:
  - {name: x_end, variable: x, at: mass, reduce: final}
sweep:
  grid:
    parameters.k: {type: linspace, start: 50, stop: 150, num: 5}
    parameters.m: [1, 2]
"""


@pytest.fixture
def scenario(tmp_path, oscillator_text):
    path = tmp_path / "osc.yaml"
    path.write_text(oscillator_text + SWEEP)
    return path


def _comparable(path):
    ds = fydik.open_result(path)
    return ds.drop_vars(["wall_time", "compute_time"]).load()


def test_job_array_of_shards_covers_the_sweep(scenario, tmp_path):
    folder = tmp_path / "array"
    command = f"{sys.executable} -m fydik_cli sweep {scenario} -o {folder} --shard $SLURM_ARRAY_TASK_ID/3 -w 1 -q"
    done = subprocess.run(
        [
            "sbatch",
            "--wait",
            "--array=0-2",
            "--cpus-per-task=1",
            f"--chdir={tmp_path}",
            f"--output={tmp_path}/slurm-%A_%a.out",
            "--wrap",
            command,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    logs = "".join(p.read_text() for p in tmp_path.glob("slurm-*.out"))
    assert done.returncode == 0, done.stderr + logs
    assert sorted(p.name for p in folder.glob("manifest*")) == [f"manifest.shard-{k}-of-3.jsonl" for k in range(3)]
    assert len(read_manifest(folder)) == 10
    local = tmp_path / "local"
    run_sweep(make_plan(scenario), local, make_executor(1))
    collect(folder, tmp_path / "array.nc")
    collect(local, tmp_path / "local.nc")
    xr.testing.assert_identical(_comparable(tmp_path / "array.nc"), _comparable(tmp_path / "local.nc"))


def test_dask_workers_from_slurmcluster(scenario, tmp_path):
    jobqueue = pytest.importorskip("dask_jobqueue")
    folder = tmp_path / "dask"
    with jobqueue.SLURMCluster(
        cores=1,
        processes=1,
        memory="1GB",
        walltime="00:10:00",
        python=sys.executable,
        log_directory=str(tmp_path / "logs"),
        local_directory=str(tmp_path),
        scheduler_options={"dashboard_address": None},
    ) as cluster:
        cluster.scale(jobs=2)
        outcome = run_sweep(make_plan(scenario), folder, Dask(scheduler=cluster.scheduler_address))
    assert outcome.complete and len(outcome.records) == 10
    local = tmp_path / "local"
    run_sweep(make_plan(scenario), local, make_executor(1))
    collect(folder, tmp_path / "dask.nc")
    collect(local, tmp_path / "local.nc")
    xr.testing.assert_identical(_comparable(tmp_path / "dask.nc"), _comparable(tmp_path / "local.nc"))


def test_shards_of_a_one_cpu_array_plan_once_and_run_in_their_driver(scenario, tmp_path):
    """No -w: inside a 1-CPU task the default is one worker (SLURM_CPUS_PER_TASK), in the
    driver's process; the tasks start together and keep one plan (sweep.json)."""
    folder = tmp_path / "array"
    command = f"{sys.executable} -m fydik_cli sweep {scenario} -o {folder} --shard $SLURM_ARRAY_TASK_ID/3 -q"
    done = subprocess.run(
        [
            "sbatch",
            "--wait",
            "--array=0-2",
            "--cpus-per-task=1",
            f"--chdir={tmp_path}",
            f"--output={tmp_path}/slurm-%A_%a.out",
            "--wrap",
            command,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    logs = "".join(p.read_text() for p in tmp_path.glob("slurm-*.out"))
    assert done.returncode == 0, done.stderr + logs
    records = read_manifest(folder)
    assert len(records) == 10
    drivers = {}
    for shard in range(3):
        lines = (folder / f"manifest.shard-{shard}-of-3.jsonl").read_text().splitlines()
        drivers[shard] = {__import__("json").loads(line)["worker"] for line in lines}
    assert all(len(workers) == 1 for workers in drivers.values()), drivers  # each shard: its driver alone
    snapshot = __import__("json").loads((folder / "sweep.json").read_text())
    assert [c["id"] for c in snapshot["cases"]] == [c.id for c in make_plan(scenario).cases]


def test_scancel_stops_a_sweep_as_ctrl_c_does(scenario, tmp_path, oscillator_text):
    import time

    slow = tmp_path / "slow.yaml"
    slow.write_text(
        oscillator_text.replace("end_time: 1", "end_time: 600").replace("every: 10", "every: 50000") + SWEEP
    )
    folder = tmp_path / "out"
    log = tmp_path / "job.out"
    submitted = subprocess.run(
        [
            "sbatch",
            "--parsable",
            "--cpus-per-task=2",
            f"--chdir={tmp_path}",
            f"--output={log}",
            "--wrap",
            f"exec {sys.executable} -m fydik_cli sweep {slow} -o {folder} -q",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert submitted.returncode == 0, submitted.stderr
    job = submitted.stdout.strip().split(";")[0]
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and not (folder / "manifest.jsonl").is_file():
            time.sleep(0.5)
        assert (folder / "manifest.jsonl").is_file(), log.read_text() if log.exists() else "the job did not start"
        subprocess.run(["scancel", job], check=True, timeout=60)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and "resume" not in (log.read_text() if log.exists() else ""):
            time.sleep(0.5)
    finally:
        subprocess.run(["scancel", job], timeout=60)
    text = log.read_text()
    assert "interrupted by SIGTERM" in text and "run the same command to resume" in text, text
    assert "Traceback" not in text
