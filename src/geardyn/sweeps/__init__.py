"""Sweeps: a declarative spec → picklable tasks keyed by content → an executor (serial,
processes, Dask) → a resumable store (NetCDF or Zarr shards + manifest) → one labelled Dataset.

See docs/sweeps.md.
"""

from geardyn.sweeps.executors import EXECUTORS, RunStats, run_tasks
from geardyn.sweeps.recompute import recompute_sweep
from geardyn.sweeps.run import SweepResult, run_sweep
from geardyn.sweeps.spec import Axis, SweepPlan, SweepSpec, load_spec, parse_size, parse_spec, plan_sweep, record_size
from geardyn.sweeps.store import SweepStore, load_results
from geardyn.sweeps.tasks import Outcome, Task, evaluate, fingerprint

__all__ = [
    "EXECUTORS", "Axis", "Outcome", "RunStats", "SweepPlan", "SweepResult", "SweepSpec", "SweepStore", "Task",
    "evaluate", "fingerprint", "load_results", "load_spec", "parse_size", "parse_spec", "plan_sweep", "record_size",
    "recompute_sweep", "run_sweep",
    "run_tasks",
]
