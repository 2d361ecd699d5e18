#!/usr/bin/env python3
"""bench/process_bench.py still runs: its --dry-run lists every case issue 25 asks for, and a
--quick run of three of them (a reversal line, `sweep --jobs 2` against `--jobs 1`, and dd
writing the bytes of the line's CSV) writes a table with a row per case and positive, finite
CPU and wall times. No timing is asserted.

    test_process_bench.py ROTSYNC_BINARY WORK_DIR"""
import json
import math
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "bench" / "process_bench.py"
WANTED = ["line 90 m", "blocks 1 mm (path)", "blocks 0.1 mm (path)", "blocks 0.01 mm (path)",
          "planned, 45 mm blocks", "line 90 m, --series csv", "line 90 m, --series npz",
          "--control linuxcnc, --series none", "sweep --jobs 1", "sweep --jobs 2",
          "reader, five-axis program", "floor: the csv file's bytes written by dd",
          "floor: the npz file's bytes written by dd"]
WANTED += [f"blocks {s} mm (NC, {d})" for s in ("1", "0.1", "0.01")
           for d in ("fanuc", "siemens", "heidenhain", "linuxcnc")]


def main() -> int:
    rotsync, work = sys.argv[1], Path(sys.argv[2])
    base = [sys.executable, str(SCRIPT), "--rotsync", rotsync, "--work", str(work)]
    listing = subprocess.run(base + ["--dry-run"], check=True, capture_output=True,
                             text=True).stdout
    names = {line.split("  [vs ")[0] for line in listing.splitlines() if "  [vs " in line}
    missing = [w for w in WANTED if w not in names]
    if missing:
        print(f"--dry-run lists no case {missing}")
        return 1
    md = work / "quick.md"
    out = subprocess.run(base + ["--quick", "--cases",
                                 r"^line 9 m$|^sweep --jobs 2$|^floor: the csv",
                                 "--markdown", str(md)], check=True, capture_output=True,
                         text=True, timeout=600).stdout
    rows = {r["name"]: r for r in json.loads(out)["rows"]}
    if set(rows) != {"line 9 m", "sweep --jobs 2", "floor: the csv file's bytes written by dd"}:
        print(f"--quick measured {sorted(rows)}")
        return 1
    for r in rows.values():
        for k in ("cpu_s", "wall_s", "ratio"):
            if not (math.isfinite(r["new"][k]) and r["new"][k] > 0):
                print(f"{r['name']}: {k} = {r['new'][k]}")
                return 1
    table = md.read_text()
    if "| line 9 m |" not in table or "| sweep --jobs 2 (wall) | sweep --jobs 1 |" not in table \
            or "| floor: the csv file's bytes written by dd | line 90 m |" not in table:
        print(f"the table lacks a row:\n{table}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
