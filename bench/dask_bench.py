#!/usr/bin/env python3
"""A sweep on a Dask LocalCluster of 2 worker processes against one job: the CLI's
`sweep --scheduler` and Python's `rotsync.sweep(spec, executor=client)` (docs/scale.md).

    ROTSYNC_PYTHON=/usr/bin/python3 /usr/bin/python3 bench/dask_bench.py \
        [--rotsync build/release/rotsync] [--python-module build/release/python] [--rounds 5] \
        [--slower N] [--work build/bench-work/dask]

Wall time of each way, interleaved in one run (local --jobs 1, --jobs 2, --scheduler, ...;
then Python local with spec.threads = 1, spec.threads = 2, executor=client, ...), the median
of the rounds, with the load (`os.getloadavg`, as `uptime`) before and after. The cluster
(scheduler and 2 workers, one thread each) is started once, before the timed rounds, as a
user's would be; the CLI's time includes its Python driver connecting to it. The sweep is the
CLI's default (paper-bc, feeds 1500 .. 9180 mm/min, three FIR pairs, MCS and WCS: 30 runs;
the CLI draws its 4 heat maps too); `--slower N` divides every feed by N (each run N times
as long: 10^5 cycles and more) to show where scaling out pays. Needs Python with `distributed` and the rotsync
module (`cmake --build build/release --target rotsync_python`).
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

FEEDS = (1500.0, 3060.0, 5000.0, 7120.0, 9180.0)
FIRS = ((0.1, 0.064), (0.05, 0.032), (0.02, 0.008))


def cli_once(argv: list[str], out: Path, env: dict) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    r = subprocess.run(argv + ["--quiet", "--out", str(out)], stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True, env=env, timeout=1800)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(argv)}\n{r.stderr}")
    return time.perf_counter() - t0


def spec(rotsync, slower: float, threads: int):
    m = rotsync.paper_machine()
    filters = [rotsync.FilterConfig([rotsync.Stage(rotsync.StageKind.MovingAverage, t)
                                     for t in pair], 0.001) for pair in FIRS]
    tests = [[rotsync.ReversalConfig(feed_mm_min=f / slower) for f in FEEDS]]
    s = rotsync.SweepSpec([m], filters, tests, [rotsync.Scheme.Mcs, rotsync.Scheme.Wcs])
    s.threads = threads
    return s


def python_once(fn) -> tuple[float, list]:
    t0 = time.perf_counter()
    rows = fn()
    return time.perf_counter() - t0, rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rotsync", default="build/release/rotsync")
    ap.add_argument("--python-module", default="build/release/python")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--slower", type=float, default=1.0, help="every feed divided by this")
    ap.add_argument("--work", default="build/bench-work/dask")
    a = ap.parse_args()
    sys.path.insert(0, str(Path(a.python_module).resolve()))
    import distributed  # noqa: E402  (Debian: python3-distributed)
    import rotsync  # noqa: E402

    exe = str(Path(a.rotsync).resolve())
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.setdefault("ROTSYNC_PYTHON", sys.executable)
    extra = ["--feed", ",".join(f"{f / a.slower:g}" for f in FEEDS)]
    load0 = os.getloadavg()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        client.run(lambda: sys.path.insert(0, str(Path(a.python_module).resolve())))
        ways = {"cli --jobs 1": [exe, "sweep", "--jobs", "1", *extra],
                "cli --jobs 2": [exe, "sweep", "--jobs", "2", *extra],
                "cli --scheduler": [exe, "sweep", "--scheduler", cluster.scheduler_address,
                                    *extra]}
        py = {"python threads=1": lambda: rotsync.sweep(spec(rotsync, a.slower, 1)),
              "python threads=2": lambda: rotsync.sweep(spec(rotsync, a.slower, 2)),
              "python executor=client": lambda: rotsync.sweep(spec(rotsync, a.slower, 1),
                                                              executor=client)}
        walls = {k: [] for k in [*ways, *py]}
        reference = None
        for _ in range(a.rounds):
            for k, argv in ways.items():
                walls[k].append(cli_once(argv, work / "out", env))
            for k, fn in py.items():
                w, rows = python_once(fn)
                walls[k].append(w)
                reference = reference or rows
                if rows != reference:
                    sys.exit(f"{k}: its rows differ from the local run's")
    load1 = os.getloadavg()
    med = {k: statistics.median(v) for k, v in walls.items()}
    res = dict(load_before=load0[0], load_after=load1[0], cores=os.cpu_count(), rounds=a.rounds,
               slower=a.slower, runs=len(reference), wall_s=med,
               speedup_vs_one_job={k: (med["cli --jobs 1"] if k.startswith("cli") else
                                       med["python threads=1"]) / v for k, v in med.items()})
    print(json.dumps(res, indent=1))
    for k, v in med.items():
        print(f"{k}: {v:.3f} s ({res['speedup_vs_one_job'][k]:.2f}× one job)", file=sys.stderr)
    print(f"{len(reference)} runs, median of {a.rounds}, load {load0[0]:.1f} → {load1[0]:.1f} "
          f"on {os.cpu_count()} cores", file=sys.stderr)


if __name__ == "__main__":
    main()
