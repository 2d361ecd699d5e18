#!/usr/bin/env python3
"""The repository checks fail where they must: an upward include and an outside path, planted
in a scratch copy of a minimal tree, are each reported (exit 1); the clean tree passes."""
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
    return tmp


def main() -> int:
    failures = []
    outside = "see ../" + "shared/paper.md\n"
    with tempfile.TemporaryDirectory() as d:
        good = tree(Path(d), "rotsync/error.hpp", "clean\n")
        if run("check_layers.py", good) != 0:
            failures.append("layers: a clean tree fails")
        if run("check_self_contained.py", good) != 0:
            failures.append("self_contained: a clean tree fails")
    with tempfile.TemporaryDirectory() as d:
        bad = tree(Path(d), "rotsync/analysis/a.hpp", outside)
        if run("check_layers.py", bad) != 1:
            failures.append("layers: kinematics including analysis is not reported")
        if run("check_self_contained.py", bad) != 1:
            failures.append("self_contained: a path outside the repository is not reported")
    for f in failures:
        print(f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
