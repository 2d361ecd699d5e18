#!/usr/bin/env python3
"""The include graph of the library has no upward arrow, the front ends hold no domain
logic, and core math opens no file.

1. Every header under include/rotsync/ and source under src/ belongs to a module (its folder;
   the files directly in include/rotsync/ are the core). A module may include its own headers
   and those of modules in lower layers only.
2. The front ends (cli/, python/src/) only parse, call the library and print: they include
   the library's public headers ("rotsync/...", files of include/rotsync/), their own files,
   the standard library, and their toolkit (<CLI/...>, <fmt/...>; python/src also
   <pybind11/...> and <nlohmann/...> to hand the report's records to Python). No private
   src/ header, no <fstream> (files are read and written by the library), no JSON of
   their own in cli/ (records are the report module's), except the files in FRONT_ALLOW.
3. Core math does no I/O: no file under src/ includes <fstream> or calls fopen, except in
   report/, run/ and the readers in IO_ALLOW.
Exit 1, listing every violation as file:line, if one exists.
Usage: check_layers.py SOURCE_DIR [--graph]   (--graph prints the module graph as edges).
"""
import re
import sys
from collections import Counter
from pathlib import Path

# Lower to higher; modules in one tuple are peers and may not include each other.
LAYERS = [
    ("core",),
    ("io",),
    ("kinematics",),
    ("testpiece", "nc"),
    ("interp",),
    ("smoothing",),
    ("servo",),
    ("sim",),
    ("analysis",),
    ("report",),
    ("run",),
]
RANK = {m: i for i, group in enumerate(LAYERS) for m in group}
INCLUDE = re.compile(r'^\s*#\s*include\s*"rotsync/([^"]+)"', re.M)
ANY_INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)

# Front-end files that still do what the library should (each to move, with the reason).
FRONT_ALLOW = {
    "cli/commands/report.cpp": "its summary reading moves with the report kinds (issue 26 item 4)",
    "cli/commands/simulate_linuxcnc.cpp": "the LinuxCNC model's record, rewritten by its owner this session",
}
FRONT_TOOLKIT = {"cli": ("CLI/", "fmt/"), "python/src": ("pybind11/", "fmt/", "nlohmann/")}
FRONT_FORBIDDEN_STD = {"fstream"}
# Readers outside report/ and run/ that open their own files (named, with what they read).
IO_ALLOW = {
    "src/nc/reader.cpp": "read_program_file: NC programs",
    "src/nc/linuxcnc_ini.cpp": "read_linuxcnc_ini: LinuxCNC INI files",
    "src/nc/linuxcnc_program.cpp": "the LinuxCNC program and tool table of an INI",
}
# Opening a file: the standard library's ways and the library's own input primitive (io/).
FILE_IO = re.compile(r"<fstream>|\bfopen\s*\(|\bstd::[io]?fstream\b|\bio::read_\w+\s*\(")


def line_of(text: str, pos: int) -> int:
    return text[:pos].count("\n") + 1


def front_end_violations(root: Path) -> list:
    """Rule 2 over cli/ and python/src/."""
    bad = []
    public = root / "include" / "rotsync"
    for front, toolkit in FRONT_TOOLKIT.items():
        base = root / front
        for f in sorted(base.rglob("*")) if base.is_dir() else []:
            if f.suffix not in (".hpp", ".cpp", ".h"):
                continue
            rel = f.relative_to(root).as_posix()
            text = f.read_text(encoding="utf-8", errors="replace")
            for m in ANY_INCLUDE.finditer(text):
                kind, name = m.groups()
                where = f"{rel}:{line_of(text, m.start())}"
                if kind == '"':
                    if name.startswith("rotsync/"):
                        header = public / name[len("rotsync/"):]
                        generated = root / "cmake" / (Path(name).name + ".in")  # version.hpp
                        ok = header.is_file() or generated.is_file()
                    else:
                        ok = (f.parent / name).is_file() or (base / name).is_file()
                    if not ok:
                        bad.append(f"{where}: front end includes \"{name}\", which is neither a "
                                   f"public header (include/rotsync/) nor a file of {front}/")
                    continue
                std = "/" not in name
                allowed_here = rel in FRONT_ALLOW
                if std and name in FRONT_FORBIDDEN_STD and not allowed_here:
                    bad.append(f"{where}: front end includes <{name}>: files are read and written "
                               f"by the library (run/, report/)")
                elif not std and not name.startswith(toolkit) and not allowed_here:
                    bad.append(f"{where}: front end includes <{name}>: {front}/ may use only "
                               f"{', '.join(t.rstrip('/') for t in toolkit)} besides the library")
    return bad


def file_io_violations(root: Path) -> list:
    """Rule 3 over src/."""
    bad = []
    src = root / "src"
    for f in sorted(src.rglob("*")):
        if f.suffix not in (".hpp", ".cpp", ".h"):
            continue
        rel = f.relative_to(root).as_posix()
        if f.relative_to(src).parts[0] in ("report", "run") or rel in IO_ALLOW:
            continue
        text = f.read_text(encoding="utf-8", errors="replace")
        for m in FILE_IO.finditer(text):
            bad.append(f"{rel}:{line_of(text, m.start())}: '{m.group(0)}' in core math: only "
                       f"report/, run/ and the readers of IO_ALLOW open files")
    return bad


def module_of(rel: Path) -> str:
    """Module of a path relative to include/rotsync/ or src/ ('core' for top-level files)."""
    return rel.parts[0] if len(rel.parts) > 1 else "core"


def main() -> int:
    root = Path(sys.argv[1])
    edges: Counter = Counter()
    bad = []
    unknown = set()
    for base in (root / "include" / "rotsync", root / "src"):
        for f in sorted(base.rglob("*")):
            if f.suffix not in (".hpp", ".cpp", ".h", ".in"):
                continue
            src_mod = module_of(f.relative_to(base))
            for m in INCLUDE.finditer(f.read_text(encoding="utf-8", errors="replace")):
                dst_mod = module_of(Path(m.group(1)))
                if src_mod == dst_mod:
                    continue
                edges[(src_mod, dst_mod)] += 1
                for mod in (src_mod, dst_mod):
                    if mod not in RANK:
                        unknown.add(mod)
                if src_mod in RANK and dst_mod in RANK and RANK[dst_mod] >= RANK[src_mod]:
                    line = f.read_text(errors="replace")[: m.start()].count("\n") + 1
                    bad.append(f"{f.relative_to(root)}:{line}: module '{src_mod}' includes "
                               f"'rotsync/{m.group(1)}' of module '{dst_mod}', which is not below it")
    if "--graph" in sys.argv:
        for (a, b), n in sorted(edges.items(), key=lambda e: (RANK.get(e[0][0], 99), e[0])):
            print(f"{a} -> {b} ({n})")
    for mod in sorted(unknown):
        bad.append(f"module '{mod}' has no layer: add it to LAYERS in {Path(__file__).name}")
    bad += front_end_violations(root)
    bad += file_io_violations(root)
    for b in bad:
        print(b, file=sys.stderr)
    if not edges:
        print("no includes found: wrong source directory?", file=sys.stderr)
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
