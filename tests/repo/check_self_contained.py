#!/usr/bin/env python3
"""The repository names no path outside itself.

Fails (exit 1, listing file:line) if any tracked text file contains a reference to the
developers' shared folder beside the checkout, or an absolute path of a developer's machine.
Usage: check_self_contained.py SOURCE_DIR
"""
import re
import subprocess
import sys
from pathlib import Path

# Built by concatenation so that this file does not match itself.
PATTERNS = [
    re.compile(re.escape("../" + "shared")),
    re.compile(r"(?<![\w.])/" + r"(work|home|Users|root)/[\w.-]+"),
]
SKIP_DIRS = {".git", "build", "node_modules", "out", "__pycache__"}


def files(root: Path):
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True,
                             check=True).stdout.decode()
        names = [n for n in out.split("\0") if n]
        if names:
            return [root / n for n in names]
    except (OSError, subprocess.CalledProcessError):
        pass
    return [p for p in root.rglob("*")
            if p.is_file() and not SKIP_DIRS.intersection(p.relative_to(root).parts)]


def main() -> int:
    root = Path(sys.argv[1]).resolve()
    bad = []
    for f in files(root):
        if not f.is_file():
            continue
        data = f.read_bytes()
        if b"\0" in data[:8192]:
            continue  # binary
        for n, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
            for p in PATTERNS:
                m = p.search(line)
                if m:
                    bad.append(f"{f.relative_to(root)}:{n}: names a path outside the repository: "
                               f"'{m.group(0)}'")
    for b in bad:
        print(b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
