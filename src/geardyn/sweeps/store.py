"""The result store of a sweep: a folder of NetCDF shards and a manifest.

Layout of ``OUT/``::

    manifest.json      the spec, its fingerprint, the dimensions, counts (written atomically)
    shard-000001.nc    a batch of finished tasks (written atomically, never changed)
    ...
    results.nc         the assembled Dataset, written when the sweep completes

A shard holds two tables: ``result`` (one row per computed key: every response, ``error``,
``wall_time_s``) and ``row`` (one row per task: its index in the spec's task order, its
key and its coordinates). Shards appear by an atomic rename, so after a crash (even SIGKILL)
every shard present is whole; leftover temporaries (``.shard-*``) are removed when the
sweep is resumed. A resumed sweep skips every task whose row is stored and computes no key
whose result is stored.

:func:`load_results` joins the shards into one labelled Dataset: for a grid sweep a
dimension per swept parameter (``set_index`` + ``unstack``), otherwise the ``task`` index.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from geardyn.errors import ConfigError
from geardyn.sweeps.tasks import Outcome, Task

__all__ = ["MANIFEST", "SweepStore", "load_results"]

MANIFEST = "manifest.json"
_FORMAT = "geardyn.sweep/1"


def _write_json(path: Path, obj: Mapping[str, Any]) -> None:
    from geardyn.io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=1, sort_keys=True, allow_nan=True))


class SweepStore:
    """Incremental, resumable storage of a sweep's outcomes in a folder.

    Parameters
    ----------
    folder
        Output folder (created if missing).
    manifest
        What the sweep is: at least ``spec_fingerprint``, ``dims`` (swept parameter names),
        ``n_tasks``; stored as ``manifest.json``.
    resume
        Continue a sweep already in ``folder`` (its spec fingerprint must match); without it
        a folder that holds a sweep is refused.
    flush_every
        Tasks per shard.
    flush_seconds
        A shard is also written when this much time passed since the last one, s.

    Raises
    ------
    ConfigError
        A folder that holds another sweep (or any sweep, without ``resume``), or one that
        cannot be written.
    """

    def __init__(self, folder, manifest: Mapping[str, Any], *, resume: bool = False, flush_every: int = 256,
                 flush_seconds: float = 30.0):
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ConfigError(f"--out {str(self.folder)!r} is a file, not a folder")
        self.folder.mkdir(parents=True, exist_ok=True)
        self.flush_every = int(flush_every)
        self.flush_seconds = float(flush_seconds)
        path = self.folder / MANIFEST
        self.done_rows: set[int] = set()
        self.done_keys: set[str] = set()
        self._next_shard = 1
        if path.exists():
            old = json.loads(path.read_text())
            if not resume:
                raise ConfigError(f"{str(self.folder)!r} already holds a sweep; pass --resume to continue it "
                                  "or choose another --out folder")
            if old.get("spec_fingerprint") != manifest.get("spec_fingerprint"):
                raise ConfigError(f"{str(self.folder)!r} holds a different sweep (its spec changed); "
                                  "use a new --out folder")
            for tmp in self.folder.glob(".shard-*"):  # temporaries of an interrupted write
                tmp.unlink()
            for shard in self.shards():
                rows, keys = _read_index(shard)
                self.done_rows.update(rows)
                self.done_keys.update(keys)
                self._next_shard = max(self._next_shard, int(shard.stem.split("-")[1]) + 1)
        elif any(self.folder.iterdir()) and not resume:
            raise ConfigError(f"--out folder {str(self.folder)!r} is not empty and holds no sweep")
        self.manifest = {"format": _FORMAT, **manifest}
        _write_json(path, self.manifest)
        self._rows: list[tuple[int, Task, str]] = []
        self._results: dict[str, Outcome] = {}
        self._last = time.monotonic()
        self.n_resumed = len(self.done_rows)

    def shards(self) -> list[Path]:
        """The finished shard files, in order."""
        return sorted(self.folder.glob("shard-*.nc"))

    def add(self, index: int, task: Task, outcome: Outcome) -> None:
        """Record the outcome of task number ``index`` (written with the next shard).

        Parameters
        ----------
        index
            The task's position in the spec's task order.
        task
            The task.
        outcome
            Its outcome.
        """
        self._rows.append((index, task, outcome.key))
        if outcome.key not in self.done_keys:
            self._results[outcome.key] = outcome
        if len(self._rows) >= self.flush_every or time.monotonic() - self._last >= self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        """Write the recorded outcomes as one new shard (atomically)."""
        if not self._rows:
            return
        import xarray as xr

        from geardyn.io import atomic_path

        results = list(self._results.values())
        names = sorted({k for r in results for k in r.values})
        data: dict[str, Any] = {
            "result_key": ("result", np.array([r.key for r in results], dtype=object)),
            "error": ("result", np.array([r.error or "" for r in results], dtype=object)),
            "wall_time_s": ("result", np.array([r.wall_time for r in results], dtype=float), {"units": "s"}),
            "row_index": ("row", np.array([i for i, _, _ in self._rows], dtype=np.int64)),
            "row_key": ("row", np.array([k for _, _, k in self._rows], dtype=object)),
            "row_coords": ("row", np.array([json.dumps(t.coords, sort_keys=True) for _, t, _ in self._rows],
                                           dtype=object)),
        }
        for name in names:
            data[f"r_{name}"] = ("result", np.array([r.values.get(name, np.nan) for r in results], dtype=float))
        ds = xr.Dataset(data)
        path = self.folder / f"shard-{self._next_shard:06d}.nc"
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
        self._next_shard += 1
        self.done_rows.update(i for i, _, _ in self._rows)
        self.done_keys.update(self._results)
        self._rows, self._results = [], {}
        self._last = time.monotonic()

    def finish(self, summary: Mapping[str, Any]) -> Path:
        """Flush, assemble ``results.nc`` and add ``summary`` to the manifest.

        Parameters
        ----------
        summary
            Counts and times of the run (JSON values).
        """
        from geardyn.io import atomic_path

        self.flush()
        ds = load_results(self.folder)
        path = self.folder / "results.nc"
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
        self.manifest = {**self.manifest, "summary": dict(summary)}
        _write_json(self.folder / MANIFEST, self.manifest)
        return path


def _read_index(shard: Path) -> tuple[list[int], list[str]]:
    import xarray as xr

    with xr.open_dataset(shard, engine="h5netcdf") as ds:
        return [int(i) for i in ds["row_index"].values], [str(k) for k in ds["result_key"].values]


def _tables(folder: Path):
    import xarray as xr

    results: dict[str, dict[str, Any]] = {}
    rows: dict[int, tuple[str, dict]] = {}
    for shard in sorted(folder.glob("shard-*.nc")):
        with xr.open_dataset(shard, engine="h5netcdf") as ds:
            ds = ds.load()
        names = [v for v in ds.data_vars if v.startswith("r_")]
        for j, key in enumerate(ds["result_key"].values):
            rec = {n[2:]: float(ds[n].values[j]) for n in names}
            rec["error"] = str(ds["error"].values[j])
            rec["wall_time_s"] = float(ds["wall_time_s"].values[j])
            results.setdefault(str(key), rec)
        for i, key, coords in zip(ds["row_index"].values, ds["row_key"].values, ds["row_coords"].values):
            rows[int(i)] = (str(key), json.loads(str(coords)))
    return results, rows


def load_results(folder, *, dims: Iterable[str] | None = None):
    """The sweep in ``folder`` as one labelled :class:`xarray.Dataset`.

    Parameters
    ----------
    folder
        A sweep's output folder.
    dims
        Swept parameters to make dimensions of (default: the manifest's ``dims`` when the
        sweep is a grid, else none: a ``task`` dimension with the parameters as coordinates).

    Returns
    -------
    xarray.Dataset
        Every response as a float variable (NaN where a task failed), ``error`` (empty
        string when it did not), ``wall_time_s``, ``key``; attrs: the manifest.

    Raises
    ------
    ConfigError
        A folder without a sweep manifest.
    """
    import xarray as xr

    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise ConfigError(f"{str(folder)!r} holds no sweep ({MANIFEST} missing)")
    manifest = json.loads(path.read_text())
    results, rows = _tables(folder)
    order = sorted(rows)
    names = sorted({k for r in results.values() for k in r if k not in ("error", "wall_time_s")})
    coord_names = sorted({k for i in order for k in rows[i][1]})
    data: dict[str, Any] = {}
    for n in names:
        data[n] = ("task", np.array([results[rows[i][0]].get(n, np.nan) for i in order], dtype=float))
    data["error"] = ("task", np.array([results[rows[i][0]]["error"] for i in order], dtype=object))
    data["wall_time_s"] = ("task", np.array([results[rows[i][0]]["wall_time_s"] for i in order]), {"units": "s"})
    coords: dict[str, Any] = {"task": ("task", np.array(order, dtype=np.int64)),
                              "key": ("task", np.array([rows[i][0] for i in order], dtype=object))}
    for c in coord_names:
        vals = [rows[i][1].get(c) for i in order]
        coords[c] = ("task", np.array(vals, dtype=object if any(isinstance(v, str) for v in vals) else float))
    attrs = {"manifest_json": json.dumps(manifest, sort_keys=True)}
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    for name, unit in manifest.get("units", {}).items():
        if name in ds:
            ds[name].attrs["units"] = unit
    want = list(manifest.get("dims", []) if dims is None and manifest.get("grid") else (dims or []))
    complete = len(order) == manifest.get("n_tasks")
    if len(want) == 1 and complete:
        ds = ds.drop_vars(["task"]).swap_dims(task=want[0])
    elif want and complete:
        ds = ds.drop_vars(["task"]).set_index(task=want).unstack("task")
        for name in want:  # unstack sorts labels: back to the spec's order
            axis = manifest.get("axes", {}).get(name)
            if axis and len(axis) == 1:
                ds = ds.reindex({name: next(iter(axis.values()))})
    return ds
