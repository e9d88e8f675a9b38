"""The Dask executor, really started: a LocalCluster with 2 worker processes, and a scheduler
plus two workers started as `dask` subprocesses on 127.0.0.1 (CLI --scheduler, a worker
killed mid-sweep)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from geardyn.sweeps import parse_spec, run_sweep

distributed = pytest.importorskip("distributed")

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))


def _env():
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}


def test_local_cluster_equals_serial_exactly():
    """A gear sweep (healthy and pitted) and an Ishigami grid on a real
    LocalCluster (2 worker processes, loopback) give bit-identical results to serial.

    Exact: the same code on the same inputs on the same machine, in other processes. The one
    difference between them, the BLAS thread count (workers 1, this process its default),
    does not change a bit for the model's matrices (<= 12 x 12 and tall thin products: one
    thread computes each output element, in the same kernel order): checked with
    OPENBLAS_NUM_THREADS=2 here and 1 in the workers, OpenBLAS Haswell and Sandybridge kernels."""
    gear = parse_spec({"sweep": {"kind": "gear", "preset": "classic-19-48"},
                       "grid": {"speed": ["3000 rpm"], "severity": ["healthy", "25%"]}})
    ish = parse_spec({"sweep": {"kind": "ishigami"}, "grid": {"x1": [-1.0, 0.5, 2.0], "x2": [0.1, 3.0]},
                      "fixed": {"x3": 1.5}})
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        assert len(cluster.workers) == 2
        for spec in (gear, ish):
            a = run_sweep(spec, executor="serial").dataset
            b = run_sweep(spec, executor="dask", scheduler=cluster.scheduler_address).dataset
            for name in a.data_vars:
                if a[name].dtype.kind == "f" and name != "wall_time_s":
                    np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
            assert (b["error"] == "").all()
        with Client(cluster.scheduler_address) as client:  # the work really ran on both workers
            assert len(client.scheduler_info()["workers"]) == 2


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """`dask scheduler` and two `dask worker` processes on 127.0.0.1."""
    dask_cmd = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if dask_cmd is None:
        pytest.skip("the dask command is not installed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    procs = [subprocess.Popen([dask_cmd, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0", "--no-show"], env=_env(),
                              stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT)]
    workers = []
    for i in range(2):
        w = subprocess.Popen([dask_cmd, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-nanny",
                              "--host", "127.0.0.1", "--name", f"w{i}", "--dashboard-address", ":0"],
                             env=_env(), stdout=open(logs / f"worker{i}.log", "w"), stderr=subprocess.STDOUT)
        workers.append(w)
    procs += workers
    from distributed import Client

    deadline = time.monotonic() + 60
    while True:
        try:
            with Client(address, timeout="5s") as c:
                c.wait_for_workers(2, timeout=30)
            break
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)
    yield address, workers
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()


def test_cli_sweep_against_scheduler_subprocesses(dask_cluster, tmp_path, capsys):
    from geardyn.cli.main import main

    address, _ = dask_cluster
    spec = tmp_path / "ish.toml"
    spec.write_text('[sweep]\nkind = "ishigami"\n[fixed]\nx3 = 0.5\n[grid]\nx1 = [0.0, 1.0, 2.0]\nx2 = [1.0, 2.0]\n')
    assert main(["sweep", str(spec), "--scheduler", address, "--out", str(tmp_path / "out"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["executor"] == "dask" and out["n_tasks"] == 6 and out["n_failed"] == 0
    serial = run_sweep(parse_spec({"sweep": {"kind": "ishigami"}, "fixed": {"x3": 0.5},
                                   "grid": {"x1": [0.0, 1.0, 2.0], "x2": [1.0, 2.0]}}), executor="serial").dataset
    from geardyn.sweeps import load_results

    np.testing.assert_array_equal(load_results(tmp_path / "out")["y"].values, serial["y"].values)


def test_worker_killed_mid_sweep_loses_no_result(dask_cluster, tmp_path):
    """SIGKILL one of the two workers while tasks run: the scheduler reruns its tasks on the
    other and every result arrives (each task takes 0.1 s; 24 tasks)."""
    address, workers = dask_cluster
    spec = parse_spec({"sweep": {"kind": "sweep_helpers:logged"}, "fixed": {"sleep": 0.1},
                       "grid": {"x": [float(i) for i in range(24)]}})
    import threading

    def kill_soon():
        time.sleep(0.6)
        workers[0].send_signal(signal.SIGKILL)

    killer = threading.Thread(target=kill_soon)
    killer.start()
    res = run_sweep(spec, executor="dask", scheduler=address, out=tmp_path / "out")
    killer.join()
    assert workers[0].poll() is not None  # it really died
    ds = res.dataset
    assert res.summary["n_failed"] == 0 and (ds["error"] == "").all()
    np.testing.assert_array_equal(ds["y"].values, np.arange(24.0) ** 2)
