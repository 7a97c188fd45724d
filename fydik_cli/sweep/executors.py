"""Where cases run: in this process, in a local pool of worker processes, or on Dask.

Every executor runs the same `worker.run_case` on the same tasks, so results do not
depend on the executor (the files are bit for bit the same but for their `history`
time stamp). Each yields a record per task as tasks finish, in any order; a worker that
dies yields an `error` record for the case it held, and the sweep goes on.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterator

from ..errors import SweepError
from .cases import Template
from .manifest import CaseRecord
from .worker import CaseTask, lost, run_case, warm

Started = Callable[[CaseTask], None]


def share_cores():
    """In a worker process, before its first parallel region: a case run with the parallel
    engine must not spin its OpenMP threads while they wait (they would take the cores of
    the other workers). The driver and `--workers 1` keep OpenMP's default."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


ALLOCATIONS = (("SLURM_CPUS_PER_TASK", "SLURM"), ("PBS_NUM_PPN", "PBS/Torque"), ("NCPUS", "PBS Pro"), ("NSLOTS", "SGE"))
"""Environment variables in which batch systems give a job's CPU count."""


def default_workers() -> tuple[int, str]:
    """How many worker processes to start when not told, and why: the fewest of the CPUs a
    batch system allocated (SLURM, PBS, SGE) and the CPUs this process may run on (its
    affinity mask, which a cgroup or `taskset` narrows; else the machine's core count)."""
    try:
        cores, where = len(os.sched_getaffinity(0)), "the CPU affinity mask"
    except AttributeError:  # not Linux
        cores, where = os.cpu_count() or 1, "the core count"
    count, why = max(1, cores), f"{where}: {cores}"
    for variable, system in ALLOCATIONS:
        text = os.environ.get(variable, "").strip()
        if text.isdigit() and int(text) >= 1 and int(text) < count:
            count, why = int(text), f"{variable}={text} ({system})"
    return count, why


def core_count() -> int:
    """Cores this process may use (default_workers, without the why)."""
    return default_workers()[0]


class Serial:
    """Cases one after another in this process (--workers 1)."""

    name = "serial"
    workers = 1

    def run(self, template: Template, tasks: list[CaseTask], started: Started | None = None) -> Iterator[CaseRecord]:
        if tasks:
            warm(template, tasks[0])
        for task in tasks:
            if started:
                started(task)
            yield run_case(template, task)


class ProcessPool:
    """A local pool of worker processes, one case at a time each.

    The driver knows which case every worker holds, so a worker killed mid-case costs that
    case only (recorded as an error, rerun on resume) and is replaced. Workers come from a
    fork server (POSIX) that has imported the engine, or are spawned; each loads the engine
    from the disk cache that the driver warmed before starting them. Workers ignore Ctrl-C:
    the driver stops them.
    """

    name = "process pool"

    def __init__(self, workers: int):
        self.workers = max(1, workers)
        self.startup: list[float] = []
        """Seconds from starting each worker process to its being ready for its first case
        (measured: its first record's arrival less the time that case took)."""

    def run(self, template: Template, tasks: list[CaseTask], started: Started | None = None) -> Iterator[CaseRecord]:
        import multiprocessing as mp
        import time
        from multiprocessing.connection import wait

        if not tasks:
            return
        warm(template, tasks[0])  # compile once here, before any worker starts
        methods = mp.get_all_start_methods()
        context = mp.get_context("forkserver" if "forkserver" in methods else "spawn")
        if context.get_start_method() == "forkserver":
            context.set_forkserver_preload(["fydik_cli.sweep.worker", "fydik_cli.runner", "netCDF4"])
        pending = deque(tasks)
        busy: dict[object, list] = {}  # connection -> [process, task, start time]
        retired = []
        born: dict[object, float] = {}  # connection -> when its worker was started, until its first record

        def start_worker():
            here, there = context.Pipe()
            process = context.Process(
                target=_serve, args=(there, template, tasks[0]), daemon=True, name="fydik-sweep-worker"
            )
            born[here] = time.perf_counter()
            process.start()
            there.close()
            return here, process

        def give(connection, process):
            task = pending.popleft()
            busy[connection] = [process, task, time.time()]
            try:
                connection.send(task)
            except OSError:  # it died already: its sentinel reports it
                pass
            if started:
                started(task)

        try:
            for _ in range(min(self.workers, len(pending))):
                give(*start_worker())
            while busy:
                ready = wait([*busy, *(entry[0].sentinel for entry in busy.values())])
                for connection in [c for c in busy if c in ready or busy[c][0].sentinel in ready]:
                    process, task, since = busy.pop(connection)
                    try:
                        record = connection.recv()
                    except (EOFError, OSError):
                        process.join(5)
                        code = process.exitcode
                        why = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
                        yield lost(task, f"the worker process died ({why}) while running this case", since)
                        connection.close()
                        if pending:
                            give(*start_worker())
                        continue
                    if connection in born:
                        self.startup.append(time.perf_counter() - born.pop(connection) - record.wall_time)
                    yield record
                    if pending:
                        give(connection, process)
                    else:
                        connection.send(None)
                        connection.close()
                        retired.append(process)
        finally:
            for process in retired:
                process.join(5)
            for process, _, _ in busy.values():
                process.terminate()
            for connection, (process, _, _) in busy.items():
                process.join(5)
                if process.is_alive():
                    process.kill()
                connection.close()


def _serve(connection, template: Template, first: CaseTask):
    """A pool worker: cases in, records out, until told to stop or the driver is gone."""
    import signal

    share_cores()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm(template, first)
    while True:
        try:
            task = connection.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        record = run_case(template, task)
        try:
            connection.send(record)
        except (BrokenPipeError, OSError):
            return


class Dask:
    """Dask distributed: an existing scheduler (`tcp://host:port`, e.g. one started by
    dask-jobqueue on SLURM/PBS/SGE), or a LocalCluster of `workers` single-threaded
    processes. Dask resubmits the case of a lost worker (up to its allowed failures)."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        self.scheduler, self.workers = scheduler, workers or core_count()
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise SweepError("Dask is not installed: pip install 'fydik[sweep]' (or 'dask[distributed]')") from None

    def run(self, template: Template, tasks: list[CaseTask], started: Started | None = None) -> Iterator[CaseRecord]:
        import time

        from distributed import Client, LocalCluster, as_completed

        if not tasks:
            return
        warm(template, tasks[0])  # populate the disk cache once, before the workers start
        cluster = None
        if self.scheduler is None:
            cluster = LocalCluster(
                n_workers=self.workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
            )
            client = Client(cluster)
        else:
            try:
                client = Client(self.scheduler, timeout=30)
            except OSError as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {self.scheduler}: {exc}") from None
        try:
            self.workers = len(client.scheduler_info().get("workers", {})) or self.workers
            client.run(share_cores)
            client.run(warm, template, tasks[0])
            shared = client.scatter(template, broadcast=True)
            since = time.time()
            futures = {client.submit(run_case, shared, task, pure=False): task for task in tasks}
            for future in as_completed(futures):
                task = futures.pop(future)
                try:
                    record = future.result()
                except Exception as exc:  # noqa: BLE001 - a lost worker, beyond Dask's retries
                    record = lost(task, f"Dask could not run this case: {type(exc).__name__}: {exc}", since)
                future.release()
                yield record
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def make_executor(workers: int | None = None, dask: str | None = None, scheduler: str | None = None):
    """The executor the options ask for: --dask local / --scheduler ADDRESS, else a process
    pool of --workers (default: the core count), in-process for one worker."""
    if dask is not None and dask != "local":
        raise SweepError(
            f"--dask takes 'local' (a LocalCluster), not '{dask}'; for a running cluster "
            "give --scheduler tcp://host:port"
        )
    if dask is not None and scheduler is not None:
        raise SweepError("give --dask local or --scheduler, not both")
    if workers is not None and workers < 1:
        raise SweepError(f"--workers must be at least 1, got {workers}")
    if dask is not None or scheduler is not None:
        return Dask(scheduler, workers)
    workers = workers or core_count()
    return Serial() if workers == 1 else ProcessPool(workers)
