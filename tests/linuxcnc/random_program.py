#!/usr/bin/python3
"""A random valid LinuxCNC program for the differential test of rotsync's LinuxCNC model.

usage: random_program.py SEED > program.ngc

The same seed gives the same program on every Python 3 (only random.Random.random() is
used). The program has 5 to 10 moves (a few seconds of motion) within the harness machine's travel (tests/linuxcnc/
xyzbc-trt.ini): rapids, feed moves with B and C, rotary-only moves, the modes G61, G61.1,
G64 and G64 P, feed changes, G2/G3 arcs (G17, G18, G19; I J K relative to the start, written
in G91 so that they need no knowledge of the position; helices, P turns, with B and C), spindle and coolant words, dwells, work
offsets (G10 L2, G54/G55, G92) and tool length offsets (T M6 G43 H, G49, with B at 0: a tilted
tool change is tests/linuxcnc/programs/tool_length_tilted.ngc).

Seeds below 300: consecutive moves without rotary motion are kept apart by a stop. From seed
300 on, LinuxCNC's arc blends and tangent segments are exercised (the harness INI has
ARC_BLEND_ENABLE = 1): moves without rotary motion follow each other without a stop, mostly
under G64 / G64 P, with chains of 3-8 short moves (0.3-3 mm, in G91) turning by 0-25 degrees
at each junction; below seed 400 an arc next to a move without rotary motion is still kept
apart by a stop, from 400 on it is not (line-arc, arc-line and arc-arc blends). From seed 500
on, an arc without rotary motion is followed, more often than not, by 1-3 arcs in its plane
starting along its end tangent turned by 0-60 degrees (arc-arc blends, tangent arcs, S curves).
"""
import math
import random
import sys


def arc(rng, uniform, pick, rotary_words, end=None):
    """A G2/G3 block in G91: radius 2-8 mm, from a random angle on the circle through the
    start, sweeping 20-340 degrees (or full turns with P), sometimes a helix. `end` (a dict)
    receives the plane, the end tangent's angle in it and whether it is a helix or has P."""
    plane = pick(["G17", "G17", "G17", "G18", "G19"])
    a1, a2, a3 = {"G17": ("X", "Y", "Z"), "G18": ("Z", "X", "Y"), "G19": ("Y", "Z", "X")}[plane]
    ijk = {"X": "I", "Y": "J", "Z": "K"}
    r = uniform(2.0, 8.0)
    phi0 = uniform(0.0, 2.0 * math.pi)
    ccw = rng.random() < 0.5
    sweep = math.radians(uniform(20.0, 340.0)) * (1 if ccw else -1)
    c1, c2 = -r * math.cos(phi0), -r * math.sin(phi0)  # the centre from the start
    e1 = round(c1 + r * math.cos(phi0 + sweep), 3)
    e2 = round(c2 + r * math.sin(phi0 + sweep), 3)
    words = [plane + " G91 " + ("G3" if ccw else "G2"),
             "%s%.3f" % (a1, e1), "%s%.3f" % (a2, e2),
             "%s%.3f" % (ijk[a1], round(c1, 3)), "%s%.3f" % (ijk[a2], round(c2, 3))]
    helix = rng.random() < 0.3
    if helix:
        words.append("%s%.3f" % (a3, uniform(-3.0, 3.0)))  # a helix
    turns = rng.random() < 0.15
    if turns:
        words.append("P2")
    if end is not None:
        end.update(plane=plane, tangent=phi0 + sweep + (math.pi / 2 if ccw else -math.pi / 2),
                   plain=not helix and not turns)
    return " ".join(words + rotary_words)


def arc_after(rng, uniform, plane, tangent):
    """A G91 G2/G3 block in `plane` starting where an arc ended, its start tangent `tangent`
    turned by 0 (a third of them: tangent arcs, S curves) to 60 degrees: radius 1.5-8 mm (a
    fifth 20-40 mm), sweeping 20-200 degrees, a tenth of them helices; {block, end tangent}."""
    a1, a2, a3 = {"G17": ("X", "Y", "Z"), "G18": ("Z", "X", "Y"), "G19": ("Y", "Z", "X")}[plane]
    ijk = {"X": "I", "Y": "J", "Z": "K"}
    kink = 0.0 if rng.random() < 0.33 else math.radians(uniform(-60.0, 60.0))
    ccw = rng.random() < 0.5
    r = uniform(20.0, 40.0) if rng.random() < 0.2 else uniform(1.5, 8.0)
    start_tan = tangent + kink
    phi0 = start_tan - (math.pi / 2 if ccw else -math.pi / 2)  # the start's angle on the circle
    sweep = math.radians(uniform(20.0, 200.0)) * (1 if ccw else -1)
    c1, c2 = -r * math.cos(phi0), -r * math.sin(phi0)
    e1 = round(c1 + r * math.cos(phi0 + sweep), 3)
    e2 = round(c2 + r * math.sin(phi0 + sweep), 3)
    words = [plane + " G91 " + ("G3" if ccw else "G2"), "%s%.3f" % (a1, e1), "%s%.3f" % (a2, e2),
             "%s%.3f" % (ijk[a1], round(c1, 3)), "%s%.3f" % (ijk[a2], round(c2, 3))]
    if rng.random() < 0.1:
        words.append("%s%.3f" % (a3, uniform(-2.0, 2.0)))
    return " ".join(words), phi0 + sweep + (math.pi / 2 if ccw else -math.pi / 2)


def chain(rng, uniform, feed):
    """3-8 short G91 lines in the XY plane (0.3-3 mm), turning by up to 25 degrees each."""
    heading = uniform(0.0, 2.0 * math.pi)
    lines = []
    for _ in range(3 + int(rng.random() * 6)):
        heading += math.radians(uniform(-25.0, 25.0))
        step = uniform(0.3, 3.0)
        lines.append("G91 G1 X%.4f Y%.4f%s" % (step * math.cos(heading), step * math.sin(heading), feed))
        feed = ""
    return lines + ["G90"]


def main():
    seed = int(sys.argv[1])
    rng = random.Random(seed)
    blends = seed >= 300  # moves without rotary motion not kept apart: arc blends
    prev_arc = False

    def uniform(lo, hi):
        return lo + (hi - lo) * rng.random()

    def pick(options):
        return options[min(int(rng.random() * len(options)), len(options) - 1)]

    out = ["( rotsync differential test, seed %d: tests/linuxcnc/random_program.py )" % seed,
           "G21 G90 G94 G17 G40 G49 " + pick(["G61", "G61.1", "G64", "G64 P0.02"])]
    b = c = 0.0
    xyz_only_prev = False  # the previous move had no rotary motion (and no stop after it)
    for _ in range(5 + int(rng.random() * 6)):
        r = rng.random()
        if r < 0.10:
            out.append(pick(["G61", "G61.1", "G64", "G64 P%.3f" % uniform(0.005, 0.1)]))
        elif r < 0.16:
            out.append(pick(["M3 S%d" % (1000 + int(uniform(0, 9)) * 500), "S%d" % (800 + int(uniform(0, 9)) * 100), "M5"]))
            xyz_only_prev = False
        elif r < 0.19:
            out.append(pick(["M8", "M9", "M7"]))
            xyz_only_prev = False
        elif r < 0.22:
            out.append("G4 P%.3f" % uniform(0.01, 0.2))
            xyz_only_prev = False
        elif r < 0.26:
            out.append("G10 L2 P%d X%.3f Y%.3f" % (pick([1, 2]), uniform(-5, 5), uniform(-5, 5)))
            out.append(pick(["G54", "G55"]))
            xyz_only_prev = False
        elif r < 0.29:
            out.append(pick(["G92 X%.3f Y%.3f" % (uniform(-5, 5), uniform(-5, 5)), "G92.1"]))
            xyz_only_prev = False
        elif r < 0.32 and b == 0.0:
            out.append(pick(["T1 M6 G43 H1", "G49", "T2 M6 G43"]))
            xyz_only_prev = False
        kind = rng.random()  # rotary only, XYZ only, or both
        rotary = kind < 0.12 or kind >= (0.7 if blends else 0.27)
        rapid = rng.random() < 0.2
        words = []
        if kind >= 0.12:
            words += ["X%.3f" % uniform(-15, 15), "Y%.3f" % uniform(-15, 15)]
            if rng.random() < 0.3:
                words.append("Z%.3f" % uniform(-5, 5))
        b_before, c_before = b, c
        if rotary:
            if rng.random() < 0.5:
                b = round(uniform(-20, 20), 3)
                words.append("B%.3f" % b)
            c = round(uniform(-60, 60), 3)
            words.append("C%.3f" % c)
        feed = "" if rapid else " F%d" % (600 + int(uniform(0, 25)) * 100)
        is_arc = not rapid and kind >= 0.12 and rng.random() < 0.35
        if xyz_only_prev and not rotary and (not blends or ((is_arc or prev_arc) and seed < 400)):
            out.append("G4 P0.01")  # a stop between moves without rotary motion
        if is_arc:
            increments = ["%s%.3f" % (w[0], round(float(w[1:]) - (b_before if w[0] == "B" else c_before), 3))
                          for w in words if w[0] in "BC"]  # G91: B and C as increments
            end = {}
            out.append(arc(rng, uniform, pick, increments, end) + feed)
            if seed >= 500 and not rotary and end["plain"] and rng.random() < 0.6:
                tangent = end["tangent"]  # 1-3 arcs more in the plane: arc-arc junctions
                for _ in range(1 + int(rng.random() * 3)):
                    block, tangent = arc_after(rng, uniform, end["plane"], tangent)
                    out.append(block)
            out.append("G90 G17")
        else:
            out.append(("G0 " if rapid else "G1 ") + " ".join(words) + feed)
            if blends and not rapid and not rotary and rng.random() < 0.4:
                out += chain(rng, uniform, feed)
        xyz_only_prev = not rotary
        prev_arc = is_arc
    if b != 0.0 or c != 0.0:
        out.append("G0 B0 C0")
    out.append("M5 M9")
    out.append("M2")
    print("\n".join(out))


if __name__ == "__main__":
    main()
