"""Sweeps: many cases of one scenario, run anywhere, resumable, collected in one dataset.

declare.py    the sweep section or options -> the list of cases (values per path)
cases.py      each case as overrides on the parsed file: validated, hashed (the plan)
worker.py     one case: load, run (which measures the metrics), move into place
executors.py  where cases run: in process, a local process pool, Dask
manifest.py   the append-only record of finished cases
snapshot.py   sweep.json: the plan kept in the folder, and the check that it is still the one
lock.py       one driver per set of cases: locks in the folder that name their holder
run.py        resume logic and the loop that feeds an executor and the manifest
collect.py    every case's file (or summary) into one dataset with a `case` dimension
"""

from .cases import Plan, PlannedCase, case_id, make_plan
from .declare import expand, from_options
from .executors import make_executor
from .run import Outcome, run_sweep, select

__all__ = [
    "Plan",
    "PlannedCase",
    "case_id",
    "make_plan",
    "expand",
    "from_options",
    "make_executor",
    "Outcome",
    "run_sweep",
    "select",
]
