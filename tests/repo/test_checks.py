#!/usr/bin/env python3
"""The repository checks fail where they must: an upward include, an outside path and a library
string naming a CLI flag, planted in a scratch copy of a minimal tree, are each reported (exit
1); so are a front end including a private src/ header, <fstream> or JSON of its own, core math
opening a file, and a function of 151 lines; the clean tree passes (with a function of 150
lines, and file I/O in report/); a README
example that differs from its command's output is reported, one that matches passes."""
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run(script: str, root: Path) -> int:
    return subprocess.run([sys.executable, str(HERE / script), str(root)],
                          capture_output=True).returncode


def tree(tmp: Path, kin_include: str, doc: str) -> Path:
    (tmp / "include/rotsync/kinematics").mkdir(parents=True)
    (tmp / "include/rotsync/analysis").mkdir(parents=True)
    (tmp / "src").mkdir()
    (tmp / "include/rotsync/analysis/a.hpp").write_text('#include "rotsync/kinematics/k.hpp"\n')
    (tmp / "include/rotsync/kinematics/k.hpp").write_text(f'#include "{kin_include}"\n')
    (tmp / "README.md").write_text(doc)
    # Flags in comments and decrements are not messages; the library's words name fields.
    (tmp / "src/k.cpp").write_text('// as the CLI\'s --feed\nint f(int n) { return --n; }\n'
                                   'const char* m = "feed_mm_min must be > 0";\n')
    # The front ends: public headers, their own files, the standard library, their toolkit.
    (tmp / "src/report").mkdir()
    (tmp / "src/report/private.hpp").write_text("#pragma once\n")
    (tmp / "src/report/io.cpp").write_text("#include <fstream>\nvoid w() { std::ofstream o(\"f\"); }\n")
    (tmp / "cli/commands").mkdir(parents=True)
    (tmp / "cli/commands/own.hpp").write_text("#pragma once\n")
    (tmp / "cli/main.cpp").write_text('#include <CLI/CLI.hpp>\n#include <cstdio>\n#include <fmt/format.h>\n'
                                      '#include "commands/own.hpp"\n#include "rotsync/kinematics/k.hpp"\n')
    (tmp / "python/src").mkdir(parents=True)
    (tmp / "python/src/m.cpp").write_text('#include <pybind11/pybind11.h>\n#include <nlohmann/json.hpp>\n'
                                          '#include "rotsync/analysis/a.hpp"\n')
    body = "\n".join(f"  x += {i};" for i in range(147))  # with return and braces: 150 lines
    (tmp / "src/long.cpp").write_text(f"int g(int x) {{\n{body}\n  return x;\n}}\n")
    return tmp


def planted(root: Path, rel: str, text: str) -> int:
    """check_layers.py's exit with `text` planted as `rel` (removed again after)."""
    f = root / rel
    f.write_text(text)
    try:
        return run("check_layers.py", root)
    finally:
        f.unlink()


def main() -> int:
    failures = []
    outside = "see ../" + "shared/paper.md\n"
    with tempfile.TemporaryDirectory() as d:
        good = tree(Path(d), "rotsync/error.hpp", "clean\n")
        if run("check_layers.py", good) != 0:
            failures.append("layers: a clean tree fails")
        if run("check_self_contained.py", good) != 0:
            failures.append("self_contained: a clean tree fails")
        if run("check_library_words.py", good) != 0:
            failures.append("library_words: a clean tree fails")
        if run("check_function_length.py", good) != 0:
            failures.append("function_length: a clean tree (a function of 150 lines) fails")
        for rel, text, what in (
                ("cli/bad.cpp", '#include "report/private.hpp"\n', "a private src/ header in cli/"),
                ("python/src/bad.cpp", '#include "report/private.hpp"\n', "a private src/ header in python/"),
                ("cli/io.cpp", "#include <fstream>\n", "<fstream> in cli/"),
                ("cli/json.cpp", "#include <nlohmann/json.hpp>\n", "JSON of its own in cli/"),
                ("cli/gone.cpp", '#include "rotsync/no_such.hpp"\n', "a header that is not public"),
                ("src/kinematics_io.cpp", 'void r() { auto* f = fopen("m", "r"); }\n', "fopen in core math"),
                ("src/fs.cpp", "#include <fstream>\n", "<fstream> in core math"),
                ("src/analysis_log.cpp", 'auto t = io::read_regular_file(f, n, "log ");\n',
                 "io::read_regular_file in core math")):
            if planted(good, rel, text) != 1:
                failures.append(f"layers: {what} is not reported")
        (good / "src/long.cpp").write_text("int g(int x) {\n" + "  x += 1;\n" * 150 + "  return x;\n}\n")
        if run("check_function_length.py", good) != 1:
            failures.append("function_length: a function of 153 lines is not reported")
        (good / "src/flag.cpp").write_text('const char* m =\n    "use --lenient to ignore it";\n')
        if run("check_library_words.py", good) != 1:
            failures.append("library_words: a library string naming --lenient is not reported")
    with tempfile.TemporaryDirectory() as d:
        bad = tree(Path(d), "rotsync/analysis/a.hpp", outside)
        if run("check_layers.py", bad) != 1:
            failures.append("layers: kinematics including analysis is not reported")
        if run("check_self_contained.py", bad) != 1:
            failures.append("self_contained: a path outside the repository is not reported")
    # The README examples: a stand-in CLI that prints three lines, and examples of it.
    with tempfile.TemporaryDirectory() as d:
        cli = Path(d) / "fake-rotsync"
        cli.write_text("#!/bin/sh\necho 'table row 1'\necho 'row 2 with a long tail'\necho 'wrote out'\n")
        cli.chmod(0o755)
        fence = "`" * 3
        cases = {
            "exact": ("table row 1\nrow 2 with a long tail\nwrote out\n", 0),
            "elided": ("table row 1\n...\nwrote out\n", 0),
            "prefix": ("table row 1\nrow 2 with ...\nwrote out\n", 0),
            "drifted": ("table row 1\nrow 2 with a short tail\nwrote out\n", 1),
            "missing line": ("table row 1\nwrote out\n", 1),
            "extra line": ("table row 1\n...\nwrote out\nand more\n", 1),
        }
        for name, (out, want) in cases.items():
            readme = Path(d) / f"{name}.md"
            readme.write_text(f"{fence}\n$ ./build/release/rotsync reversal\n{out}{fence}\n")
            got = subprocess.run([sys.executable, str(HERE / "check_readme_examples.py"), str(readme),
                                  str(cli)], capture_output=True).returncode
            if got != want:
                failures.append(f"readme_examples: '{name}' example gives exit {got}, not {want}")
    for f in failures:
        print(f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
