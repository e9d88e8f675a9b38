"""``run_sweep``: a spec's tasks through an executor into a store (or into memory)."""

from __future__ import annotations

from typing import Any

from geardyn.sweeps.executors import run_tasks
from geardyn.sweeps.spec import SweepSpec
from geardyn.sweeps.store import SweepStore, load_results

__all__ = ["SweepResult", "run_sweep"]


class SweepResult:
    """What :func:`run_sweep` returns.

    Parameters
    ----------
    dataset
        The labelled results (:func:`geardyn.sweeps.store.load_results`).
    summary
        Counts and times (JSON keys with units): ``n_tasks``, ``n_computed``, ``n_resumed``,
        ``n_failed``, ``n_duplicates``, ``wall_time_s``, ``executor``, ``out``.
    """

    def __init__(self, dataset, summary: dict[str, Any]):
        self.dataset = dataset
        self.summary = summary


def _memory_dataset(spec: SweepSpec, rows: dict):
    """The results of an in-memory run, in the store's layout (through a temporary folder)."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="geardyn-sweep-") as tmp:
        store = SweepStore(tmp, spec.manifest(), flush_every=max(1, len(rows)))
        for i in sorted(rows):
            task, out = rows[i]
            store.add(i, task, out)
        store.flush()
        ds = load_results(tmp).load()
    return ds


def run_sweep(spec: SweepSpec, *, out=None, executor: str = "processes", workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, progress: bool = False,
              batch_size: int | None = None) -> SweepResult:
    """Run every task of ``spec``; with ``out`` into a resumable store folder.

    Parameters
    ----------
    spec
        The sweep.
    out
        Output folder (:class:`~geardyn.sweeps.store.SweepStore`); None keeps the results
        in memory only.
    executor, workers, scheduler
        See :func:`geardyn.sweeps.executors.run_tasks`.
    resume
        Continue the sweep in ``out``: finished tasks are skipped, never recomputed.
    progress
        A progress bar on stderr.
    batch_size
        Tasks per submission (default the spec's).

    Returns
    -------
    SweepResult

    Raises
    ------
    ConfigError
        An ``out`` folder that holds another sweep (or one, without ``resume``).
    ParameterError
        Bad executor options.
    """
    store = SweepStore(out, spec.manifest(), resume=resume, flush_every=spec.flush_every) if out is not None else None
    rows: dict[int, tuple] = {}
    index_of: dict[int, int] = {}  # id(task) -> index, for the callback

    def todo():
        for i, task in spec.tasks():
            if store is not None and i in store.done_rows:
                continue
            index_of[id(task)] = i
            yield task

    def on_outcome(task, outcome):
        i = index_of.pop(id(task))
        if store is not None:
            store.add(i, task, outcome)
        else:
            rows[i] = (task, outcome)

    if executor == "processes":  # warm the evaluator before the pool forks (see its prepare)
        from geardyn.sweeps.tasks import resolve_evaluator

        prepare = getattr(resolve_evaluator(spec.kind), "prepare", None)
        if prepare is not None:
            prepare()
    remaining = spec.n_tasks - (store.n_resumed if store else 0)
    stats = run_tasks(todo(), on_outcome, executor=executor, workers=workers, scheduler=scheduler,
                      batch_size=batch_size or spec.batch_size, progress=progress, total=remaining)
    summary = {
        "n_tasks": spec.n_tasks, "n_computed": stats.n_computed, "n_resumed": store.n_resumed if store else 0,
        "n_failed": stats.n_failed, "n_duplicates": stats.n_duplicates, "wall_time_s": stats.wall_time,
        "executor": executor, "out": None if out is None else str(out),
    }
    if store is not None:
        store.finish(summary)
        ds = load_results(out)
        summary["n_failed_total"] = int((ds["error"] != "").sum())
    else:
        ds = _memory_dataset(spec, rows)
    return SweepResult(ds, summary)
