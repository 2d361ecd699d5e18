#!/usr/bin/python3
"""Writes the generated programs of tests/linuxcnc/programs/: the long blended chains
(chain_*.ngc) and the arc-arc junctions LinuxCNC refuses or blends otherwise
(arc_blend_arc_arc_refused.ngc). Their LinuxCNC logs are in tests/data/linuxcnc-harness/.

usage: make_programs.py   (rewrites the files; the same output on every Python 3)
"""
import math
import os

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "programs")
CREDIT = "made by tests/linuxcnc/make_programs.py"


def write(name, lines):
    with open(os.path.join(HERE, name + ".ngc"), "w") as f:
        f.write("\n".join(lines + ["M2"]) + "\n")


def head(title):
    return ["( %s )" % t for t in title] + ["G21 G90 G94 G17 G40 G49 G61", "G0 X0 Y0 Z5 B0 C0"]


def chains():
    lines = head(["A long blended chain: 28 segments of 1 mm along an S curve, G64: arc blends",
                  CREDIT]) + ["G64", "G1 X1 Y0 F3000"]
    for k in range(1, 29):
        lines.append("G1 X%.4f Y%.4f" % (1 + k * 1.0, 3 * math.sin(k * math.pi / 14)))
    write("chain_28", lines + ["G61", "G1 X31 Y0"])

    lines = head(["A long blended chain: 300 segments of 0.5 mm along a sine, G64 P0.01: arc blends",
                  CREDIT]) + ["G64 P0.01", "G1 X1 Y0 F2400"]
    for k in range(1, 301):
        x = 1 + k * 0.5
        lines.append("G1 X%.4f Y%.4f" % (x, 5 * math.sin(x / 5.0) - 5 * math.sin(0.2)))
    write("chain_300_g64p", lines + ["G61", "G1 X%.4f" % (x + 1)])

    lines = head(["A long blended chain: 1200 segments of 0.25 mm along a spiral, G64: arc blends",
                  CREDIT]) + ["G64", "G1 X20 Y0 F1800"]
    th = 0.0
    for _ in range(1200):
        th += 0.25 / (20 - th * 0.8)
        r = 20 - th * 0.8
        lines.append("G1 X%.4f Y%.4f" % (r * math.cos(th), r * math.sin(th)))
    write("chain_1200", lines + ["G61", "G1 X0 Y0"])

    lines = head(["A long blended chain: 3600 segments of 0.2 mm, a sine on a circle, G64 P0.005: arc blends",
                  CREDIT]) + ["G64 P0.005", "G1 X30 Y0 F2400"]
    for k in range(1, 3601):
        th = k * 0.2 / 30.0
        r = 30 + 1.5 * math.sin(th * 24)
        lines.append("G1 X%.4f Y%.4f" % (r * math.cos(th), r * math.sin(th)))
    write("chain_3600", lines + ["G61", "G1 X0 Y0"])

    for n, step, amp, wave, dc, mode, feed in ((300, 0.5, 2.0, 4.0, 0.3, "G64 P0.005", 1200),
                                               (2400, 0.15, 3.0, 6.0, 0.05, "G64", 1500)):
        lines = head(["A long blended chain: %d segments of %g mm turning C, %s: parabolic blends"
                      % (n, step, mode), CREDIT]) + [mode, "G1 X1 Y0 F%d" % feed]
        for k in range(1, n + 1):
            x = 1 + k * step
            y = amp * math.sin(x / wave) - amp * math.sin(1.0 / wave)
            lines.append("G1 X%.4f Y%.4f C%.3f" % (x, y, dc * k))
        write("chain_%d_rotary" % n, lines + ["G61", "G1 X%.4f" % (x + 1)])


def arc_junctions():
    pos = {"X": 10.0, "Y": 0.0, "Z": 5.0}
    out = head(["G64 junctions between two arcs in one plane where LinuxCNC's arc-arc blend is refused or",
                "loses to another blend: a 160 degree kink, CAM-like chains of 4 degree arcs of radius 50 with",
                "8 degree kinks, radius 3 at F3000, G64 P0.001, G18; " + CREDIT])
    out += ["G64", "G1 X10 Y0 F3000"]

    def arc(plane, ccw, r, sweep_deg, tan_deg):
        """An arc from the current point along tan_deg; returns its end tangent (deg)."""
        a, b, ca, cb = {"17": ("X", "Y", "I", "J"), "18": ("Z", "X", "K", "I")}[plane]
        t = math.radians(tan_deg)
        nx, ny = (-math.sin(t), math.cos(t)) if ccw else (math.sin(t), -math.cos(t))
        cx, cy = pos[a] + r * nx, pos[b] + r * ny
        sw = math.radians(sweep_deg) * (1 if ccw else -1)
        rx, ry = pos[a] - cx, pos[b] - cy
        ex = cx + rx * math.cos(sw) - ry * math.sin(sw)
        ey = cy + rx * math.sin(sw) + ry * math.cos(sw)
        out.append("G%d %s%.4f %s%.4f %s%.4f %s%.4f" % (3 if ccw else 2, a, ex, b, ey, ca, cx - pos[a],
                                                     cb, cy - pos[b]))
        pos[a], pos[b] = round(ex, 4), round(ey, 4)
        return tan_deg + (sweep_deg if ccw else -sweep_deg)

    def line(axis, d):
        pos[axis] += d
        out.append("G1 %s%.4f" % (axis, pos[axis]))

    e = arc("17", True, 5, 90, 0)
    e = arc("17", False, 5, 90, e + 160)
    e = arc("17", False, 50, 4, e - 8)
    for k in range(6):
        e = arc("17", False, 50, 4, e + 8 if k % 2 else e - 8)
    e = arc("17", True, 3, 120, e + 30)
    e = arc("17", True, 3, 120, e + 30)
    e = arc("17", False, 3, 90, e - 30)
    out.append("G64 P0.001")
    e = arc("17", True, 10, 60, e + 40)
    e = arc("17", True, 8, 60, e + 90)
    e = arc("17", False, 8, 60, e + 40)
    out.append("G64")
    line("X", 5)
    out.append("G18")
    e = arc("18", True, 10, 60, 0)
    e = arc("18", False, 10, 60, e + 60)
    e = arc("18", True, 20, 30, e - 45)
    out.append("G17 G61")
    line("X", 5)
    write("arc_blend_arc_arc_refused", out)


if __name__ == "__main__":
    chains()
    arc_junctions()
