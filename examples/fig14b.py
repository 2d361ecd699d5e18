#!/usr/bin/env python3
"""Fig. 14b of the paper: simulated contour error along the WCS tool path of the C reversal
test at F9180, 7120 and 3060 mm/min, under acc/dec smoothing in the MCS (conventional) and in
the WCS (proposed).

Notebook-style: each step is a few lines of the `rotsync` Python module.

    PYTHONPATH=build/release/python python3 examples/fig14b.py --out fig14b.png

The contour error is ΔwX = wX* - X0 (Eq. 16), drawn against the tool tip's wY position, so the
reference line (wX = X0 = 121.286 mm) is the zero line, as in the paper's figure.
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # headless: CI has no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rotsync  # noqa: E402

FEEDS_MM_MIN = [9180.0, 7120.0, 3060.0]


def simulate_test(machine, feed_mm_min, scheme):
    """The reversal test at one feed: (tip wY, ΔwX) of every cycle while the tool moves."""
    test = rotsync.ReversalConfig(feed_mm_min=feed_mm_min)  # the paper's C test (defaults)
    sim = rotsync.reversal_sim_config(test, rotsync.SimConfig(scheme=scheme))  # error along +X
    res = rotsync.simulate(rotsync.reversal_path(test, machine), machine, sim)
    inside = (res.tip[:, 1] >= test.y_start_mm) & (res.tip[:, 1] <= test.y_start_mm + test.length_mm)
    return res.tip[inside, 1], res.error[inside], res.stats


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="fig14b.png", help="PNG file to write")
    ap.add_argument("--dpi", type=int, default=120)
    args = ap.parse_args()

    machine = rotsync.paper_machine()  # Fig. 2: B-C table-table
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colours = dict(zip(FEEDS_MM_MIN, ["tab:red", "tab:blue", "tab:green"]))
    for feed in FEEDS_MM_MIN:
        for scheme, style in ((rotsync.Scheme.Mcs, "-"), (rotsync.Scheme.Wcs, "--")):
            y, err, stats = simulate_test(machine, feed, scheme)
            label = f"F{feed:.0f}, {rotsync.to_string(scheme).upper()} smoothing"
            ax.plot(y, err, style, color=colours[feed], lw=1.4, label=label)
            print(f"{label:28s} max |ΔwX| = {stats.max_abs_error_mm:.4f} mm")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("tool tip wY (mm)")
    ax.set_ylabel("contour error ΔwX (mm)")
    ax.set_title("Fig. 14b: simulated contour error of the C reversal test\n"
                 "(FIR T1 = 0.1 s, T2 = 0.064 s; X0 = 121.286 mm shown as 0)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(args.out, dpi=args.dpi)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
