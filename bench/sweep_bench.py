#!/usr/bin/env python3
"""`rotsync sweep --jobs 2` against `--jobs 1` at the defaults: wall time and callgrind's chain.

    python3 bench/sweep_bench.py [--rotsync build/release/rotsync] [--baseline OLD_BIN]
        [--rounds 8] [--no-callgrind] [--work build/bench-work/sweep] [-- SWEEP OPTIONS...]

Wall time: fresh processes, interleaved (jobs 1, jobs 2, jobs 1, jobs 2, ...; with
`--baseline`, each binary in turn), the median of the rounds; the load (`os.getloadavg`,
as `uptime`) before and after: on a machine whose second core is busy the second job cannot
gain. Instructions (valgrind's callgrind, independent of the load; every process and thread
apart: `--trace-children=yes --separate-threads=yes`): the total of `--jobs 1`, and for
`--jobs 2` the longest chain on 2 free cores by this model of the sweep:

    chain = serial + max(P1 / 2, longest thread of phase 1) + max(P2 / 2, longest of phase 2)

serial: the main thread outside the heat maps it draws, the tables it writes and the font
warm-up (its start, the spec, the table, the commit); phase 1, while the runs go: the run
threads and the font warm-up (PLplot, cairo and fontconfig loaded, pango's fonts: on the main
thread, or in an older build on a thread of its own; pango's FcInit thread); phase 2, after
the runs: the heat maps this process draws, those of its copies (fork()ed after the runs:
callgrind gives a copy the parent's counts so far, so a copy counts only its own drawing, and
its other threads' files, the parent's, are skipped), the tables (summary.json, sweep.csv)
where a thread of their own writes them after the runs (an older build; this one writes them
on the thread that ran the runs, in phase 1). (An older build's helper, a fresh `draw-heatmaps`
process: its start and fonts in phase 1, its drawing in phase 2.)
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

DRAW = "rotsync::report::write_heatmap(rotsync::report::HeatMap const&"
COPY = "rotsync::run::(anonymous namespace)::fork_share("
SWEEP = "rotsync::run::sweep(rotsync::run::SweepRequest const&"
TABLES = ("rotsync::report::sweep_summary_json", "rotsync::report::sweep_csv")
# The libraries and fonts loaded by the main thread while the runs go (this build; an older
# one loads them on a thread of their own, which counts in phase 1 as any other thread).
WARM = ("rotsync::report::warm_up_plots", "rotsync::report::plots_available")


def wall_once(argv: list[str], out: Path) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    subprocess.run(argv + ["--quiet", "--out", str(out)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def inclusive(ann: str, needle: str) -> int:
    """The largest inclusive count of a function whose name holds `needle` (0: none)."""
    best = 0
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+) \(", line)
        if m and needle in line:
            best = max(best, int(m.group(1).replace(",", "")))
    return best


def threads(exe: str, jobs: int, extra: list[str], work: Path) -> list[dict]:
    """callgrind of one sweep: per process and thread, its total and what the model needs."""
    cg = work / "callgrind"
    shutil.rmtree(cg, ignore_errors=True)
    cg.mkdir(parents=True)
    subprocess.run(["valgrind", "--tool=callgrind", "--trace-children=yes",
                    "--separate-threads=yes", f"--callgrind-out-file={cg}/cg.%p", exe, "sweep",
                    "--jobs", str(jobs), "--quiet", "--out", str(work / "out"), *extra],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = []
    for f in sorted(cg.iterdir()):
        text = f.read_text(errors="replace")
        if not re.search(r"^(summary|totals):", text, re.M):
            continue  # a process's file without costs (its threads have their own)
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(f)],
                             check=True, capture_output=True, text=True).stdout
        m = re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", ann)
        pid, _, thread = f.name[3:].partition("-")
        out.append(dict(pid=pid, thread=int(thread or 1), total=int(m.group(1).replace(",", "")) if m else 0,
                        # a copy draws inside fork_share (the parent only forks there)
                        copy=inclusive(ann, COPY) > inclusive(ann, DRAW) / 2 > 0,
                        sweep=inclusive(ann, SWEEP) > 0,
                        draw=inclusive(ann, DRAW), tables=sum(inclusive(ann, t) for t in TABLES),
                        warm=sum(inclusive(ann, t) for t in WARM),
                        runs=inclusive(ann, "rotsync::run::run_sweep(")))
    shutil.rmtree(cg, ignore_errors=True)
    copies = {t["pid"] for t in out if t["copy"]}  # a copy's every file, by its main thread's
    sweeps = {t["pid"] for t in out if t["sweep"]} - copies
    for t in out:
        t["copy"] = t["pid"] in copies
        # a process that neither runs the sweep nor is a copy: an older build's exec'd helper
        t["helper"] = t["pid"] not in copies and t["pid"] not in sweeps
    return out


def chain(ts: list[dict]) -> dict:
    """The model of the module's docstring over one `--jobs 2` sweep's threads."""
    main = [t for t in ts if not t["copy"] and not t["helper"]]
    helper = [t for t in ts if t["helper"]]
    # A copy's own work: what its main thread drew after the fork (its other files repeat
    # the parent's threads).
    copies = [t for t in ts if t["copy"] and t["thread"] == 1]
    t1 = next(t for t in main if t["thread"] == 1)
    # The tables' own thread; callgrind numbers a thread by its slot, which the font warm-up's
    # thread (phase 1, joined before the runs end) may have left to it: only its tables are
    # phase 2.
    # (This build writes them on the thread that started the runs, once they are done: phase 1.)
    writer = [t for t in main if t["tables"] > 0 and t is not t1 and t["runs"] == 0]
    serial = t1["total"] - t1["draw"] - t1["tables"] - t1["warm"]
    p1 = [t1["warm"]] + [t["total"] - (t in writer) * t["tables"] for t in main if t is not t1]
    p1 += [t["total"] - t["draw"] for t in helper]
    p2 = [t1["draw"] + t1["tables"]] + [t["draw"] for t in copies + helper]
    p2 += [t["tables"] for t in writer]
    phase1 = max(sum(p1) / 2, max(p1, default=0))
    phase2 = max(sum(p2) / 2, max(p2, default=0))
    return dict(serial=serial, phase1_work=sum(p1), phase1=phase1, phase2_work=sum(p2),
                phase2=phase2, chain=serial + phase1 + phase2,
                total=sum(t["total"] for t in main + helper) + sum(t["draw"] for t in copies))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rotsync", default="build/release/rotsync")
    ap.add_argument("--baseline", help="a second binary, interleaved (before/after)")
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--no-callgrind", dest="callgrind", action="store_false")
    ap.add_argument("--work", default="build/bench-work/sweep")
    ap.add_argument("extra", nargs="*", help="more sweep options (after --)")
    a = ap.parse_args()
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    bins = {"new": str(Path(a.rotsync).resolve())}
    if a.baseline:
        bins["old"] = str(Path(a.baseline).resolve())
    load0 = os.getloadavg()
    walls = {(b, j): [] for b in bins for j in (1, 2)}
    for rnd in range(a.rounds):
        order = list(bins.items()) if rnd % 2 == 0 else list(reversed(bins.items()))
        for b, exe in order:
            for j in (1, 2):
                walls[(b, j)].append(wall_once([exe, "sweep", "--jobs", str(j), *a.extra],
                                               work / "out"))
    load1 = os.getloadavg()
    res = dict(load_before=load0[0], load_after=load1[0], cores=os.cpu_count(), rounds=a.rounds)
    for b, exe in bins.items():
        w1, w2 = statistics.median(walls[(b, 1)]), statistics.median(walls[(b, 2)])
        r = dict(wall_jobs1_s=w1, wall_jobs2_s=w2, wall_speedup=w1 / w2)
        if a.callgrind and shutil.which("valgrind"):
            one = sum(t["total"] for t in threads(exe, 1, a.extra, work))
            c = chain(threads(exe, 2, a.extra, work))
            r.update(instr_jobs1=one, jobs2=c, chain_speedup=one / c["chain"])
        res[b] = r
    print(json.dumps(res, indent=1))
    for b in bins:
        r = res[b]
        line = (f"{b}: wall --jobs 1 {r['wall_jobs1_s']:.3f} s, --jobs 2 {r['wall_jobs2_s']:.3f} s"
                f" ({r['wall_speedup']:.2f}×, median of {a.rounds}, load {load0[0]:.1f} → "
                f"{load1[0]:.1f} on {os.cpu_count()} cores)")
        if "chain_speedup" in r:
            c = r["jobs2"]
            line += (f"; callgrind: --jobs 1 {r['instr_jobs1'] / 1e6:.0f} M, --jobs 2 "
                     f"{c['total'] / 1e6:.0f} M in all, chain {c['serial'] / 1e6:.0f} + "
                     f"{c['phase1'] / 1e6:.0f} + {c['phase2'] / 1e6:.0f} = "
                     f"{c['chain'] / 1e6:.0f} M ({r['chain_speedup']:.2f}×)")
        print(line, file=sys.stderr)


if __name__ == "__main__":
    main()
