"""`rotsync sweep/tradeoff --scheduler ADDRESS`: the CLI sends its jobs to a running Dask scheduler
(a LocalCluster of 2 worker processes here) and writes the tables the local run writes, row
by row and byte for byte; an unreachable scheduler is a clear error (exit 2, the address)."""
import os
import subprocess
import sys

import pytest

distributed = pytest.importorskip("distributed")

ARGS = ["sweep", "--feed", "3060,9180", "--firs", "0.1,0.064;0.02,0.008", "--scheme", "both",
        "--quiet", "--no-plots"]


def _env():
    env = dict(os.environ)
    env["ROTSYNC_PYTHON"] = sys.executable  # the Python that has distributed
    return env


def test_a_local_cluster_writes_the_local_tables(cli, tmp_path):
    local = subprocess.run([cli, *ARGS, "--out", str(tmp_path / "local")], capture_output=True, text=True)
    assert local.returncode == 0, local.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        got = subprocess.run([cli, *ARGS, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")],
                             capture_output=True, text=True, env=_env())
        workers = client.run(lambda: 1)
        assert got.returncode == 0, got.stderr
        assert "8 runs on the Dask cluster at " + cluster.scheduler_address in got.stdout
        # The cluster the jobs went to has its 2 worker processes.
        assert len(workers) == 2
    for name in ("sweep.csv", "summary.json"):
        a = (tmp_path / "local" / name).read_text().splitlines()
        b = (tmp_path / "dask" / name).read_text().splitlines()
        assert len(a) == len(b) > 8
        for ra, rb in zip(a, b):
            assert ra == rb


def test_an_unreachable_scheduler_is_an_error_naming_it(cli, tmp_path):
    got = subprocess.run([cli, *ARGS, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True, env=_env(), timeout=120)
    assert got.returncode == 2
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in got.stderr
    assert not (tmp_path / "x").exists()


def test_a_python_without_distributed_is_an_error_saying_so(cli, tmp_path):
    env = _env()
    env["ROTSYNC_PYTHON"] = str(tmp_path / "no-python")
    got = subprocess.run([cli, *ARGS, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True, env=env)
    assert got.returncode == 2
    assert "a Python with Dask's python3-distributed is needed" in got.stderr


def test_tradeoff_on_a_local_cluster_writes_the_local_tables(cli, tmp_path):
    args = ["tradeoff", "--fir-scales", "0.5,1", "--tolerances", "0.1", "--rotary-tolerances", "1",
            "--quiet", "--no-plots"]
    local = subprocess.run([cli, *args, "--out", str(tmp_path / "local")], capture_output=True, text=True)
    assert local.returncode == 0, local.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        got = subprocess.run([cli, *args, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")],
                             capture_output=True, text=True, env=_env())
    assert got.returncode == 0, got.stderr
    assert got.stdout == local.stdout.replace(str(tmp_path / "local"), str(tmp_path / "dask"))
    for name in ("tradeoff.csv", "tradeoff.json"):
        a = (tmp_path / "local" / name).read_text().splitlines()
        b = (tmp_path / "dask" / name).read_text().splitlines()
        assert len(a) == len(b) > 4
        for ra, rb in zip(a, b):
            assert ra == rb
