#!/usr/bin/env python3
"""Speed as a user sees it: the `rotsync` CLI as a fresh process on inputs written to disk first.

Every case runs as its own process, interleaved with its reference case (A B A B ...), and its
CPU time (user + system, from wait4) and wall time are taken; where valgrind is installed,
callgrind adds the instruction count of one run of each case (independent of the load).
`--baseline BIN` interleaves a second binary on the same cases (before/after a change).

    python3 bench/process_bench.py [--rotsync build/release/rotsync] [--work build/bench-work]
        [--baseline OLD_BIN] [--repeat 3] [--no-callgrind] [--cases REGEX] [--markdown OUT.md]
        [--update-doc docs/benchmarks.md] [--quick] [--dry-run]

The cases (issue 25, docs/benchmarks.md "Process-level figures"): reversal lines of 90 m at
5400 mm/min and 9 m at 540 mm/min (10^6 interpolation cycles of 1 ms each) on the paper's B-C
machine with X and Y travel widened to ±100 m (`bench-bc.toml`, written here; otherwise the
same machine); the same lines as 1 and 0.1 mm blocks (90 m) and 0.01 mm blocks (9 m), as
paths and as NC programs in every dialect; the planned scheme on 45 mm blocks against WCS;
every series format on the 90 m line; `--control linuxcnc` on a 60 s program; `sweep` at its
defaults on 1 and 2 jobs (wall time: the point of a second job); the NC reader on a ~55 MB
five-axis program (MB/s); and, as the floor under the series formats' ratios, dd writing as
many bytes as the line's CSV and npz files (nothing formatted). `--quick`: every case at a tenth of its size, one round, no
callgrind (a smoke run); `--dry-run`: list the cases and their commands, run nothing.
"""

import argparse
import json
import math
import os
import platform
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

CYCLES = 1_000_000
DIALECTS = ("fanuc", "siemens", "heidenhain", "linuxcnc")
# Lines of 10^6 cycles of 1 ms: (length mm, feed mm/min). A path has at most 10^6 points, so
# the 0.01 mm blocks take the short line; both lines run about 1.1 cycles per 0.1 mm or
# 0.01 mm block.
LONG = (90000.0, 5400.0)
SHORT = (9000.0, 540.0)
# block length mm -> (which line, blocks per half)
BLOCKS = {"1": ("long", 45000), "0.1": ("long", 450000), "0.01": ("short", 450000)}
READER_BLOCKS = 999_990  # a path holds at most 10^6 points: the start and the G0 take two
LCNC_SECONDS = 60.0  # the LinuxCNC program's motion time (the default 183.6 mm line)
LCNC_LENGTH_MM = 183.6
CALLGRIND_CASES = r"^(?!blocks .* \(NC, (siemens|heidenhain|linuxcnc)\))"
DOC_BEGIN = "<!-- process_bench.py: begin (generated; do not edit by hand) -->"
DOC_END = "<!-- process_bench.py: end -->"


def machine_file(repo: Path, work: Path) -> Path:
    """paper-bc with X and Y travel widened, so that the 90 m line stays within the limits."""
    text = (repo / "machines" / "paper-bc.toml").read_text()
    text = text.replace('name = "paper-bc"', 'name = "bench-bc"')
    text = re.sub(r"min_mm = -3[05]0\n", "min_mm = -100000\n", text)
    text = re.sub(r"max_mm = 3[05]0\n", "max_mm = 100000\n", text)
    out = work / "bench-bc.toml"
    out.write_text(text)
    return out


def five_axis_program(path: Path, blocks: int) -> None:
    """A CAM-like five-axis program (bench/bench_nc.cpp's): N words, G1 X Y Z B C with 4
    decimals, a feed every 1000 blocks, steps of about 5 um. Valid for every ISO reader."""
    out = ["%", f"(rotsync bench: {blocks} five-axis blocks)", "G21 G90 G17 G94 G40 G49",
           "G0 X50 Y0 Z0 B0 C0"]
    for i in range(1, blocks + 1):
        u = i * 1e-4
        r = 50.0 + 10.0 * math.sin(7.0 * u)
        words = (f"X{r * math.cos(u):.4f} Y{r * math.sin(u):.4f} Z{5.0 * math.sin(3.0 * u):.4f} "
                 f"B{30.0 * math.sin(u):.4f} C{u * 57.29577951308232:.4f}")
        out.append(f"N{i} G1 {words} F{2000 + i % 7000}" if i % 1000 == 1 else f"N{i} {words}")
    out += ["M2", "%", ""]
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(out))
    tmp.rename(path)


def generated(path: Path, argv: list[str]):
    """An input made by a rotsync command (once: kept in the work directory)."""
    def make():
        if not path.exists():
            subprocess.run(argv + ["-o", str(path)], check=True, stdout=subprocess.DEVNULL)
    return make


def series_bytes(case: dict, argv: list[str], out: Path):
    """Sets `case`'s dd command to write as many bytes as the series file of a run of `argv`
    (run once into `out`, then removed)."""
    def make():
        if "args" in case:
            return
        run = subprocess.run(argv + ["--out", str(out)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
        sizes = [f.stat().st_size for f in out.iterdir() if f.suffix in (".csv", ".npz")] \
            if run.returncode == 0 else []
        if not sizes:
            sys.exit(f"{case['name']}: no series file from {shlex.join(argv)} "
                     f"(exit {run.returncode})\n{run.stderr}")
        size = max(sizes)
        shutil.rmtree(out)
        case["bytes"] = size
        # (GNU dd: count in bytes with iflag=count_bytes.)
        case["args"] = ["dd", "if=/dev/zero", f"of={case['floor']}", "bs=1M", f"count={size}",
                        "iflag=count_bytes", "status=none"]
    return make


class Sizes:
    """The lines, blocks and programs of one set of cases: `feed` times every feed (the same
    inputs in 1/feed of the cycles: callgrind), `div` divides every length and block count
    (--quick)."""

    def __init__(self, feed: int = 1, div: int = 1):
        self.feed, self.div = feed, div
        self.lines = {k: (ln[0] / div, ln[1] * feed) for k, ln in (("long", LONG), ("short", SHORT))}
        self.cycles = CYCLES // (feed * div)

    def tag(self) -> str:
        return f"f{self.feed}d{self.div}"


def line_args(m: Path, line: tuple[float, float], *extra: str) -> list[str]:
    return ["reversal", "--length", f"{line[0]:g}", "--feed", f"{line[1]:g}", "--machine", str(m),
            "--jobs", "1", "--quiet", *extra]


def line_name(line_key: str) -> str:
    return f"line {LONG[0] / 1000:g} m" if line_key == "long" else f"line {SHORT[0] / 1000:g} m"


def block_cases(m: Path, work: Path, rs: str, z: Sizes) -> list[dict]:
    cases = []
    for size, (key, n) in BLOCKS.items():
        ln, n = z.lines[key], n // z.div
        cases.append(dict(name=f"blocks {size} mm (path)",
                          args=line_args(m, ln, "--scheme", "mcs", "--series", "none", "--blocks",
                                         str(n)),
                          ref=line_name(key), cycles=z.cycles))
        for d in DIALECTS:
            prog = work / f"rev_{size}mm_{z.tag()}.{d}.nc"
            gen = [rs, "generate", "reversal", "--dialect", d, "--length", f"{ln[0]:g}", "--feed",
                   f"{ln[1]:g}", "--blocks", str(n), "--machine", str(m)]
            cases.append(dict(name=f"blocks {size} mm (NC, {d})",
                              args=["simulate", str(prog), "--machine", str(m), "--scheme", "mcs",
                                    "--series", "none", "--jobs", "1", "--quiet"],
                              ref=line_name(key), cycles=z.cycles, program=prog, blocks=2 * n + 1,
                              make=generated(prog, gen), gen=gen[1:] + ["-o", str(prog)]))
    return cases


def build_cases(repo: Path, work: Path, rs: str, z: Sizes) -> list[dict]:
    """Every case: name, argv (without the binary), its reference case's name, cycles (None:
    from its summary.json), and how its input is made (`make`, run before the first run)."""
    m = machine_file(repo, work)
    long, short = z.lines["long"], z.lines["short"]
    cases = [dict(name=line_name(k), args=line_args(m, z.lines[k], "--scheme", "mcs", "--series",
                                                    "none"), ref=line_name(k), cycles=z.cycles)
             for k in ("long", "short")]
    cases += block_cases(m, work, rs, z)
    nb = str(1000 // z.div)  # 45 mm blocks
    for scheme in ("wcs", "planned"):
        cases.append(dict(name=f"{scheme}, 45 mm blocks",
                          args=line_args(m, long, "--scheme", scheme, "--series", "none",
                                         "--blocks", nb),
                          ref="wcs, 45 mm blocks", cycles=z.cycles))
    for fmt in ("csv", "npz"):
        cases.append(dict(name=f"{line_name('long')}, --series {fmt}",
                          args=line_args(m, long, "--scheme", "mcs", "--series", fmt),
                          ref=line_name("long"), cycles=z.cycles))
    # The floor under those two ratios: writing as many bytes as the series file has, and no
    # more (dd of zeros to a file in the work directory; the file is removed after each run,
    # outside its time; reading /dev/zero costs dd under 5 ms for 233 MB here).
    for fmt in ("csv", "npz"):
        src = next(c for c in cases if c["name"] == f"{line_name('long')}, --series {fmt}")
        floor = dict(name=f"floor: the {fmt} file's bytes written by dd", ref=line_name("long"),
                     cycles=None, floor=work / f"floor_{fmt}.bin")
        floor["make"] = series_bytes(floor, [rs, *src["args"]], work / f"floor_{fmt}_out")
        cases.append(floor)
    # The LinuxCNC control model: the reversal program for LinuxCNC's xyzbc-trt machine, 60 s
    # of motion (6*10^4 servo cycles of 1 ms), against the same program in mcs.
    lfeed = LCNC_LENGTH_MM / LCNC_SECONDS * 60.0 * z.feed * z.div
    lprog = work / f"lcnc_reversal_{z.tag()}.ngc"
    lgen = ["generate", "reversal", "--dialect", "linuxcnc", "--feed", f"{lfeed:g}", "--machine",
            "linuxcnc-xyzbc-trt"]
    lmake = generated(lprog, [rs, *lgen])
    lgen += ["-o", str(lprog)]
    ini = repo / "tests" / "linuxcnc" / "xyzbc-trt.ini"
    for fmt in ("none", "csv"):
        cases.append(dict(name=f"--control linuxcnc, --series {fmt}",
                          args=["simulate", str(lprog), "--control", "linuxcnc", "--ini", str(ini),
                                "--series", fmt, "--jobs", "1", "--quiet"],
                          ref="mcs, LinuxCNC program", cycles=None, make=lmake, gen=lgen))
    cases.append(dict(name="mcs, LinuxCNC program",
                      args=["simulate", str(lprog), "--machine", "linuxcnc-xyzbc-trt", "--scheme",
                            "mcs", "--series", "none", "--jobs", "1", "--quiet"],
                      ref="mcs, LinuxCNC program", cycles=None, make=lmake, gen=lgen))
    # sweep at its defaults (30 runs, 4 heat maps as PNG and SVG): what a second job gains in
    # wall time; callgrind follows the heat-map helper process too.
    for jobs in (1, 2):
        cases.append(dict(name=f"sweep --jobs {jobs}", args=["sweep", "--jobs", str(jobs),
                                                             "--quiet"],
                          ref="sweep --jobs 1", cycles=None, wall=True, children=True))
    rprog = work / f"reader_5axis_{READER_BLOCKS // z.div}.ngc"
    cases.append(dict(name="reader, five-axis program", ref="reader, five-axis program",
                      args=["simulate", str(rprog), "--machine", str(m), "--scheme", "mcs",
                            "--series", "none", "--jobs", "1", "--quiet", "--worst", "0"],
                      cycles=None, program=rprog, blocks=READER_BLOCKS // z.div, unscaled=True,
                      make=lambda: rprog.exists() or five_axis_program(rprog,
                                                                       READER_BLOCKS // z.div)))
    return cases


def run_case(exe: str, case: dict, out: Path) -> tuple[float, float, float]:
    """run_once of a rotsync case, or of a floor's command as it is (its file removed after)."""
    if "floor" not in case:
        return run_once([exe, *case["args"]], out)
    got = run_once(case["args"], None)
    case["floor"].unlink(missing_ok=True)
    return got


def run_once(argv: list[str], out: Path | None) -> tuple[float, float, float]:
    """CPU seconds (user + system, of the process and its children), wall seconds and the
    system part of the CPU seconds (the kernel's: mostly clearing the fresh pages a run
    first writes, which varies with the host's memory state far more than the user part)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(argv + (["--out", str(out)] if out else []), stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode() if p.stderr else ""
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed ({os.waitstatus_to_exitcode(status)}): {shlex.join(argv)}\n{err}")
    # A sweep's heat-map helpers are its children; wait4 counts them only once reaped, which
    # the sweep does before it exits.
    return ru.ru_utime + ru.ru_stime, wall, ru.ru_stime


def instructions(argv: list[str], out: Path, work: Path, children: bool) -> tuple[int, int | None]:
    """callgrind's instruction count of one run (over every process with `children`), and
    those under nc::read_program."""
    cg_dir = work / "callgrind"
    shutil.rmtree(cg_dir, ignore_errors=True)
    cg_dir.mkdir()
    trace = ["--trace-children=yes"] if children else []
    subprocess.run(["valgrind", "--tool=callgrind", *trace,
                    f"--callgrind-out-file={cg_dir}/callgrind.out.%p", *argv, "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    total, reader = 0, None
    for cg in sorted(cg_dir.iterdir()):
        ann = subprocess.run(["callgrind_annotate", "--inclusive=yes", str(cg)], check=True,
                             capture_output=True, text=True).stdout
        total += int(re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", ann).group(1)
                     .replace(",", ""))
        for line in ann.splitlines():
            if "rotsync::nc::read_program(" in line:
                reader = int(line.split()[0].replace(",", ""))
                break
    shutil.rmtree(cg_dir, ignore_errors=True)
    return total, reader


def summary_cycles(out: Path) -> int | None:
    try:
        s = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    runs = s if isinstance(s, list) else s.get("runs", [s]) if isinstance(s, dict) else []
    for r in runs:
        if isinstance(r, dict) and isinstance(r.get("cycles"), int):
            return r["cycles"]
    return None


def machine_text() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({cpu})"


def command_text(case: dict, work: Path, repo: Path) -> str:
    """The case's command as a user would type it (the work directory as $WORK), after the
    command that made its input."""
    def text(args):
        words = []
        for a in args:
            a = a.replace(str(work.resolve()), "$WORK").replace(str(work), "$WORK")
            words.append(a.replace(str(repo) + "/", ""))
        return "rotsync " + " ".join(words)
    if "floor" in case:
        size = f"{case['bytes']}" if "bytes" in case else "N"
        return (f"dd if=/dev/zero of=$WORK/{case['floor'].name} bs=1M count={size} "
                f"iflag=count_bytes status=none")
    run = text(case["args"]) + " --out $WORK/out"
    if "gen" in case:
        return f"{text(case['gen'])} && {run}"
    if "program" in case:
        return f"{run} (the program written by process_bench.py's five_axis_program)"
    return run


def measure(a, bins: dict, chosen: list[dict], by_name: dict, cg_cases: list[dict],
            work: Path) -> list:
    needed = {c["name"] for c in chosen} | {c["ref"] for c in chosen}
    for n in needed:
        if "make" in by_name[n]:
            by_name[n]["make"]()
    for c in (c for g in cg_cases for c in g.values()):
        if a.callgrind and c["name"] in needed and re.search(a.callgrind_cases, c["name"]) \
                and "make" in c and "floor" not in c:
            c["make"]()
    cpu = {(b, n): [] for b in bins for n in needed}
    wall = {(b, n): [] for b in bins for n in needed}
    system = {(b, n): [] for b in bins for n in needed}
    cycles = {}
    for rnd in range(a.repeat):  # interleaved: every case and binary once per round
        # The binaries' order alternates by round: the first to read an input after the
        # page cache dropped it pays for that.
        order = list(bins.items()) if rnd % 2 == 0 else list(reversed(bins.items()))
        for c in chosen:
            for name in dict.fromkeys([c["ref"], c["name"]]):
                for b, exe in order:
                    out = work / "out"
                    t, w, k = run_case(exe, by_name[name], out)
                    cpu[(b, name)].append(t)
                    wall[(b, name)].append(w)
                    system[(b, name)].append(k)
                    if "floor" not in by_name[name]:
                        cycles.setdefault(name, by_name[name]["cycles"] or summary_cycles(out))
    rows = []
    for c in chosen:
        row = dict(name=c["name"], ref=c["ref"], cycles=cycles.get(c["name"]),
                   wall=bool(c.get("wall")))
        for b in bins:
            t = statistics.median(cpu[(b, c["name"])])
            w = statistics.median(wall[(b, c["name"])])
            key = wall if c.get("wall") else cpu
            r = statistics.median(key[(b, c["ref"])])
            row[b] = dict(cpu_s=t, wall_s=w, ratio=(w if c.get("wall") else t) / r,
                          sys_s=statistics.median(system[(b, c["name"])]))
            if row["cycles"]:
                row[b]["mcycles_s"] = row["cycles"] / t / 1e6
            if "program" in c:
                row[b]["mb_s"] = c["program"].stat().st_size / 1e6 / t
            if a.callgrind and re.search(a.callgrind_cases, c["name"]) and "floor" not in c:
                add_instructions(row[b], c, [g[c["name"]] for g in cg_cases], bins[b], work,
                                 row["cycles"])
        rows.append(row)
    return rows


def add_instructions(x: dict, c: dict, cgs: list[dict], exe: str, work: Path,
                     full_cycles: int | None) -> None:
    """Instructions of the full-size run: measured (a sweep, the reader's program), or, to keep
    callgrind short, extrapolated from the same case at 1/s and 1/2s of its length and blocks
    (`cgs`, the same feeds): its cost per cycle (and its blocks') from their difference, its
    fixed part (the process's start) from the first, linear in the cycles."""
    if c.get("children") or c.get("unscaled"):
        x["instructions"], reader = instructions([exe, *c["args"]], work / "out", work,
                                                 bool(c.get("children")))
        if c.get("children"):
            return
    else:
        runs = []
        for g in cgs:
            ins, rd = instructions([exe, *g["args"]], work / "out", work, False)
            runs.append((ins, rd, g["cycles"] or summary_cycles(work / "out")))
        (i1, r1, c1), (i2, r2, c2) = runs
        if not (c1 and c2 and c1 != c2 and full_cycles):
            return
        x["instructions"] = i1 + (i1 - i2) / (c1 - c2) * (full_cycles - c1)
        reader = r1 + (r1 - r2) / (c1 - c2) * (full_cycles - c1) if r1 and r2 else None
    sim = x["instructions"] - (reader or 0)
    if full_cycles:
        x["instr_per_cycle"] = sim / full_cycles  # the reader's apart
    if reader and "program" in c:
        # The reader's share of the full-size run's instructions, taken as its share of the
        # process's CPU time.
        x["reader_instr_per_block"] = reader / c["blocks"]
        x["reader_mb_s"] = c["program"].stat().st_size / 1e6 / (
            x["cpu_s"] * reader / x["instructions"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rotsync", default="build/release/rotsync")
    ap.add_argument("--baseline", help="a second binary, interleaved (before/after)")
    ap.add_argument("--work", default="build/bench-work")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-callgrind", dest="callgrind", action="store_false",
                    help="no instruction counts (default: callgrind where valgrind is installed)")
    ap.add_argument("--callgrind", action="store_true", help=argparse.SUPPRESS)  # the default
    ap.add_argument("--callgrind-scale", type=int, default=10,
                    help="callgrind on the cases at 1/N and 1/2N of their length and blocks, the "
                    "full run's count extrapolated from the two")
    ap.add_argument("--cases", default=".", help="regular expression on the case names")
    ap.add_argument("--callgrind-cases", default=CALLGRIND_CASES,
                    help="callgrind on these cases only (a regular expression; default: all "
                    "but the NC programs in the dialects other than Fanuc, whose reader's "
                    "count is the same within a few per cent, to keep the run short)")
    ap.add_argument("--markdown", help="write the table here")
    ap.add_argument("--update-doc", help="replace the generated table in this file "
                    "(docs/benchmarks.md, between its process_bench.py markers)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: every case at 1/10 of its size, one round, no callgrind")
    ap.add_argument("--dry-run", action="store_true", help="list the cases, run nothing")
    a = ap.parse_args()
    a.callgrind = a.callgrind and shutil.which("valgrind") is not None and not a.quick
    if a.quick:
        a.repeat = 1
    repo = Path(__file__).resolve().parent.parent
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    rs = str(Path(a.rotsync).resolve())
    bins = {"new": rs}
    if a.baseline:
        bins["old"] = str(Path(a.baseline).resolve())
    div = 10 if a.quick else 1
    cases = build_cases(repo, work, rs, Sizes(1, div))
    chosen = [c for c in cases if re.search(a.cases, c["name"])]
    if not chosen:
        sys.exit(f"no case matches --cases {a.cases!r}")
    if a.dry_run:
        for c in chosen:
            print(f"{c['name']}  [vs {c['ref']}]\n    {command_text(c, work, repo)}")
        return
    # callgrind on shorter lines at the same feeds (a search window or a block's cost per
    # cycle depends on the feed, not on the length): 1/N and 1/2N of every length and block
    # count.
    cg_cases = [{c["name"]: c for c in build_cases(repo, work, rs, Sizes(1, f * div))}
                for f in (a.callgrind_scale, 2 * a.callgrind_scale)]
    by_name = {c["name"]: c for c in cases}
    load = os.getloadavg()
    rows = measure(a, bins, chosen, by_name, cg_cases, work)
    commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    head = (f"{time.strftime('%Y-%m-%d')}, commit {commit}, {machine_text()}, load (1 min) "
            f"{load[0]:.1f} before and {os.getloadavg()[0]:.1f} after; median of {a.repeat} "
            f"interleaved round(s)"
            + (f"; instructions (callgrind) of the full-size runs, extrapolated from 1/"
               f"{a.callgrind_scale} and 1/{2 * a.callgrind_scale} of their length and blocks "
               f"(sweep and reader: measured)"
               if a.callgrind else "; no callgrind")
            + (" (not on the NC programs in dialects other than Fanuc)" if a.callgrind and
               a.callgrind_cases == CALLGRIND_CASES else "")
            + ("; --quick (every case at 1/10 of its size)" if a.quick else ""))
    print(json.dumps(dict(header=head, rows=rows), indent=1))
    text = markdown(head, rows, list(bins), a.callgrind, [by_name[r["name"]] for r in rows],
                    work, repo)
    if a.markdown:
        Path(a.markdown).write_text(text)
    if a.update_doc:
        update_doc(Path(a.update_doc), text)


def update_doc(doc: Path, text: str) -> None:
    old = doc.read_text()
    if DOC_BEGIN not in old or DOC_END not in old:
        sys.exit(f"{doc}: no '{DOC_BEGIN}' ... '{DOC_END}' markers")
    before, rest = old.split(DOC_BEGIN, 1)
    after = rest.split(DOC_END, 1)[1]
    tmp = doc.with_suffix(doc.suffix + ".tmp")
    tmp.write_text(before + DOC_BEGIN + "\n" + text + DOC_END + after)
    tmp.rename(doc)


def cells(x: dict, cg: bool) -> list[str]:
    out = [f"{x['cpu_s']:.3f}", f"{x['sys_s']:.3f}", f"{x['wall_s']:.3f}",
           f"{x['mcycles_s']:.2f}" if "mcycles_s" in x else "", f"{x['ratio']:.2f}×"]
    if cg:
        out.append(f"{x['instr_per_cycle']:.0f}" if "instr_per_cycle" in x else
                   f"{x['instructions'] / 1e6:.0f} M in all" if "instructions" in x else "")
    out.append(f"{x['reader_mb_s']:.0f} ({x['reader_instr_per_block']:.0f} instr/block)"
               if "reader_mb_s" in x else f"≥ {x['mb_s']:.0f} (whole process)" if
               "mb_s" in x else "")
    return out


def markdown(head: str, rows: list[dict], bins: list[str], cg: bool, cases: list[dict],
             work: Path, repo: Path) -> str:
    out = [head, ""]
    cols = ["case", "vs"]
    for b in bins:
        p = f"{b} " if len(bins) > 1 else ""
        cols += [f"{p}CPU s", f"{p}of it system s", f"{p}wall s", f"{p}M cycles/s",
                 f"{p}÷ reference"]
        cols += [f"{p}instr/cycle (without the reader)"] if cg else []
        cols += [f"{p}reader MB/s"]
    out.append("| " + " | ".join(cols) + " |")
    out.append("|" + " --- |" * len(cols))
    for r in rows:
        name = r["name"] + (" (wall)" if r["wall"] else "")
        out.append("| " + " | ".join([name, r["ref"]] + sum((cells(r[b], cg) for b in bins), []))
                   + " |")
    out += ["", "The commands (`$WORK`: the work directory, where the inputs are written):", ""]
    out += [f"- {c['name']}: `{command_text(c, work, repo)}`" for c in cases]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    main()
