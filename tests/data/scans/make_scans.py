#!/usr/bin/env python3
"""Writes the example scans of this folder and expected.json (standard library only).

Every surface is known in closed form: z = a + tilt*x + step*H(x - xr) (+ a ripple), plus a
deterministic noise of period 6 per side, (+e, -e, 0, -e, +e, 0), which sums to zero and is
orthogonal to x over each whole period, so the least-squares lines either side of the
transition zone are the noise-free lines exactly. Points removed (invalid markers, NaN,
blanks) sit where the noise is 0, so the fits stay exact. The outlier scan instead carries
seeded uniform noise; its expected step is the least-squares fit of its clean points,
computed here in plain Python.

Run from this folder: python3 make_scans.py
"""
import json
import random

PATTERN = (1, -1, 0, -1, 1, 0)


def fmt(v, nd=4):
    s = f"{v:.{nd}f}"
    return "0.0000" if s in ("-0.0000",) else s


def noisy(xs, base, xr, w, e):
    """Heights and the indices where the noise is 0 (free to drop), per side."""
    z, free = [], []
    sides = {-1: [i for i, x in enumerate(xs) if x < xr - w / 2],
             1: [i for i, x in enumerate(xs) if x > xr + w / 2]}
    noise = [0.0] * len(xs)
    for idx in sides.values():
        whole = len(idx) - len(idx) % 6
        for k, i in enumerate(idx[:whole]):
            noise[i] = PATTERN[k % 6] * e
        free += [i for k, i in enumerate(idx) if k >= whole or PATTERN[k % 6] == 0]
    for i, x in enumerate(xs):
        z.append(round(base(x) + noise[i], 6))
    return z, sorted(free)


def lsq(xs, zs):
    n = len(xs)
    mx, mz = sum(xs) / n, sum(zs) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    a = sum((x - mx) * (z - mz) for x, z in zip(xs, zs)) / sxx
    return a, mz - a * mx


def step_of(xs, zs, xr, w):
    left = [(x, z) for x, z in zip(xs, zs) if x < xr - w / 2]
    right = [(x, z) for x, z in zip(xs, zs) if x > xr + w / 2]
    al, bl = lsq(*zip(*left))
    ar, br = lsq(*zip(*right))
    return (ar * xr + br) - (al * xr + bl)


expected = {}

# 1. Keyence SI-F-like export: header lines, x,z in mm and um, invalid markers, blanks, NaN.
xs = [round(-50 + 0.1 * k, 1) for k in range(1001)]
tilt_um, step_um = 2.0, 8.75
z, free = noisy(xs, lambda x: 12.5 + tilt_um * x + (step_um if x > 0 else 0.0), 0.0, 2.0, 0.25)
rnd = random.Random(18)
drop = rnd.sample(free, 40)
lines = ['"SI-F series export (synthetic, made by make_scans.py)"', "Date,2026/12/16 07:30:00",
         "Sampling cycle,1000,us", "Measurement speed,100,mm/s", "X(mm),OUT1(um)"]
n_marker = n_blank = 0
for i, x in enumerate(xs):
    if i in drop[:24]:
        lines.append(f"{x:.1f},-99999.9999")
        n_marker += 1
    elif i in drop[24:32]:
        lines.append(f"{x:.1f},")
        n_blank += 1
    elif i in drop[32:]:
        lines.append(f"{x:.1f},NaN")
        n_blank += 1
    else:
        lines.append(f"{x:.1f},{fmt(z[i])}")
open("keyence_xz.csv", "w", newline="\r\n").write("\n".join(lines) + "\n")
expected["keyence_xz.csv"] = {
    "args": "--z-unit um --transition 2", "header_lines": 5, "layout": "xz", "points": 1001 - 40,
    "invalid_points": n_marker, "blank_points": n_blank,
    "profiles": [{"y_mm": 0.0, "step_mm": step_um * 1e-3, "slope": tilt_um * 1e-3}]}

# 2. One column of heights (mm) at a pitch, with markers: positions must not shift.
#    z = 0.004 x + 0.003 cos(2 pi x / 10) on [-100, 100] (pitch 0.5, x0 -100); markers
#    at mirror pairs away from the ripple's extremes: LS = MZ = 0.006 mm, step 0.
import math
xs = [-100 + 0.5 * k for k in range(401)]
zc = [0.004 * x + 0.003 * math.cos(2 * math.pi * x / 10) for x in xs]
pairs = [k for k in range(3, 200, 17) if (k % 10) not in (0, 5)]
lines = ["Height [mm]"]
n_marker = 0
for k, x in enumerate(xs):
    if k in pairs or (400 - k) in pairs:
        lines.append("-99999.9999")
        n_marker += 1
    else:
        lines.append(f"{zc[k]:.12f}")
open("column_pitch.txt", "w").write("\n".join(lines) + "\n")
expected["column_pitch.txt"] = {
    "args": "--pitch 0.5 --x0 -100 --transition 0", "header_lines": 1, "layout": "column",
    "points": 401 - n_marker, "invalid_points": n_marker, "blank_points": 0,
    "profiles": [{"y_mm": 0.0, "step_mm": 0.0, "straightness_mm": 0.006}]}

# 3. Points x y z, tab-separated, rows shuffled, y jittered by up to 3 um, NaN rows.
rnd = random.Random(7)
rows, profs, n_blank = [], [], 0
for y0, st in ((0.0, 0.012), (5.0, -0.035), (10.0, 0.0)):
    xs = [-30 + 0.5 * k for k in range(121)]
    z, free = noisy(xs, lambda x: 0.3 + 0.002 * x + (st if x > 0 else 0.0), 0.0, 5.0, 0.0005)
    nan_at = set(rnd.sample(free, 5))
    ys = []
    for i, x in enumerate(xs):
        y = round(y0 + rnd.uniform(-0.003, 0.003), 6)
        if i in nan_at:
            rows.append(f"{x:.1f}\t{y:.6f}\tnan")
            n_blank += 1
        else:
            rows.append(f"{x:.1f}\t{y:.6f}\t{z[i]:.6f}")
            ys.append(y)
    profs.append({"y_mm": sum(ys) / len(ys), "step_mm": st, "slope": 0.002})
rnd.shuffle(rows)
open("points_shuffled.tsv", "w").write("x_mm\ty_mm\tz_mm\n" + "\n".join(rows) + "\n")
expected["points_shuffled.tsv"] = {
    "args": "--transition 5", "header_lines": 1, "layout": "points", "points": 363 - n_blank,
    "invalid_points": 0, "blank_points": n_blank, "profiles": profs}

# 4. x;z with a decimal comma, seeded uniform noise +-0.5 um and 4 outliers of +40..55 um just
#    right of the transition zone. With uniform noise 1.4826*MAD ~ 0.37 um, so mad:3.5 keeps
#    every clean point and drops exactly the outliers.
rnd = random.Random(4)
xs = [round(-40 + 0.2 * k, 1) for k in range(401)]
zs = [0.010 + 0.0015 * x + (0.020 if x > 0 else 0.0) + rnd.uniform(-0.0005, 0.0005) for x in xs]
zs = [round(v, 7) for v in zs]
out_at = [xs.index(v) for v in (1.6, 2.2, 3.0, 3.8)]
zo = list(zs)
for k, i in enumerate(out_at):
    zo[i] = round(zs[i] + 0.040 + 0.005 * k, 7)
lines = ["Profile;exported with a decimal comma", "X [mm];Z [mm]"]
lines += [f"{x:.1f};{v:.7f}".replace(".", ",") for x, v in zip(xs, zo)]
open("outliers_semicolon.csv", "w").write("\n".join(lines) + "\n")
clean = [(x, v) for i, (x, v) in enumerate(zip(xs, zs)) if i not in out_at]
expected["outliers_semicolon.csv"] = {
    "args": "--transition 2 --outliers mad:3.5", "header_lines": 2, "layout": "xz", "points": 401 - 4,
    "invalid_points": 0, "blank_points": 0, "outlier_x_mm": [xs[i] for i in out_at],
    "profiles": [{"y_mm": 0.0, "step_mm": step_of(*zip(*clean), 0.0, 2.0),
                  "step_without_rejection_mm": step_of(xs, zo, 0.0, 2.0)}]}

with open("expected.json", "w") as f:
    json.dump(expected, f, indent=2)
    f.write("\n")
