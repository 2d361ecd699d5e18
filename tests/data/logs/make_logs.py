#!/usr/bin/env python3
"""Write the example traces of this folder from the LinuxCNC log in ../linuxcnc/.

The source, ../linuxcnc/c_reversal.csv, is a real LinuxCNC 2.9 sampler recording of the
reversal test (see ../linuxcnc/README.md). Each file below holds the same commanded joints
(columns X Y Z B C, mm and deg, one row per 1 ms servo cycle), re-written in the layout of
another kind of trace, so that every file must give the same contour error:

  encoder_preamble.csv   a generic encoder export: UTF-8 byte-order mark, four preamble
                         lines before the header, ';' separators, decimal commas, time in ms
  xyc_only.csv           a three-axis trace (t, X, Y, C; Z and B were not logged), as a
                         Servo Guide recording of the paper's test
  halsampler.txt         LinuxCNC halsampler output (`halsampler -t`): no header, no time
                         column, a sample number then X Y Z B C and the program line,
                         space-separated

Run from this folder:  python3 make_logs.py [path/to/c_reversal.csv]
"""
import csv
import sys


def main() -> None:
    src = sys.argv[1] if len(sys.argv) > 1 else "../linuxcnc/c_reversal.csv"
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    axes = ["X", "Y", "Z", "B", "C"]

    with open("encoder_preamble.csv", "w", encoding="utf-8-sig", newline="\n") as f:
        f.write("Trace: Session 1\n")
        f.write("Source: LinuxCNC 2.9 sampler (see README.md)\n")
        f.write("Sampling: 1 ms\n")
        f.write("\n")
        f.write("time_ms;X;Y;Z;B;C\n")
        for r in rows:
            vals = [f"{float(r['t']) * 1000.0:.3f}"] + [r[a] for a in axes]
            f.write(";".join(v.replace(".", ",") for v in vals) + "\n")

    with open("xyc_only.csv", "w", newline="\n") as f:
        f.write("t,X,Y,C\n")
        for r in rows:
            f.write(",".join([r["t"], r["X"], r["Y"], r["C"]]) + "\n")

    with open("halsampler.txt", "w", newline="\n") as f:
        for i, r in enumerate(rows):
            f.write(" ".join([str(i)] + [r[a] for a in axes] + [r["line"]]) + " \n")


if __name__ == "__main__":
    main()
