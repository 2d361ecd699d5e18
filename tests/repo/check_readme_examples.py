#!/usr/bin/env python3
"""The example outputs in README.md are what the commands print (issue 17: they cannot drift).

Every fenced block of README.md whose first line is `$ ./build/release/rotsync ...` is a
session: each `$` line is run (with the built CLI in place of ./build/release/rotsync), in
one scratch directory shared by the whole README in order, and the lines below it up to the
next `$` line must be its standard output (or its standard output followed by its standard
error, for notes such as generate's "wrote FILE" that keep stdout for the program):
  - a line equal to the printed line (trailing blanks ignored) matches it;
  - a line ending in " ..." matches a printed line that starts with what precedes " ...";
  - a line "..." matches any number of printed lines (also none).
A block without a `$` line of its own whose opening line is `<!-- output of: ARGS -->`, just
above the fence, is the output of `rotsync ARGS`, checked the same way.

Usage: check_readme_examples.py README.md path/to/rotsync
Exit 0 if every example matches, 1 with the first mismatch of each block, 77 (skipped) if the
CLI was built without a feature an example needs (PLplot, the HTML chart library).
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile

PREFIX = "./build/release/rotsync"
SKIP = 77


def blocks(text):
    """(line number, command or None, lines) of every fenced block, in order."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i].startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            prev = lines[i - 1] if i > 0 else ""
            m = re.match(r"<!-- output of: (.*) -->$", prev.strip())
            out.append((i + 2, m.group(1) if m else None, lines[i + 1:j]))
            i = j + 1
        else:
            i += 1
    return out


def sessions(text):
    """(line number, argument string, expected lines) of every example command."""
    for first, given, body in blocks(text):
        if given is not None:
            yield first, given, body
            continue
        if not body or not body[0].startswith("$ " + PREFIX):
            continue
        cmd, expected, at = None, [], first
        for k, line in enumerate(body):
            if line.startswith("$ "):
                if cmd is not None:
                    yield at, cmd, expected
                rest = line[2:]
                if not rest.startswith(PREFIX):
                    raise SystemExit(f"README.md:{first + k}: an example runs '{rest}', not {PREFIX}")
                cmd, expected, at = rest[len(PREFIX):].strip(), [], first + k
            else:
                expected.append(line)
        if cmd is not None:
            yield at, cmd, expected


def line_matches(e, p):
    e, p = e.rstrip(), p.rstrip()
    return p.startswith(e[:-4]) if e.endswith(" ...") else e == p


def matches(expected, printed):
    """True if the printed lines match the expected ones (the rules above)."""
    memo = {}

    def go(i, j):
        if (i, j) not in memo:
            if i == len(expected):
                r = j == len(printed)
            elif expected[i].strip() == "...":
                r = any(go(i + 1, k) for k in range(j, len(printed) + 1))
            else:
                r = j < len(printed) and line_matches(expected[i], printed[j]) and go(i + 1, j + 1)
            memo[(i, j)] = r
        return memo[(i, j)]

    return go(0, 0)


def matched_lines(expected, printed):
    """How many leading expected lines match the start of the output (for the message)."""
    best = 0
    for i in range(1, len(expected) + 1):
        if any(matches(expected[:i], printed[:n]) for n in range(len(printed) + 1)):
            best = i
    return best


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    readme, cli = sys.argv[1], os.path.abspath(sys.argv[2])
    text = open(readme, encoding="utf-8").read()
    failed, ran = 0, 0
    with tempfile.TemporaryDirectory(prefix="rotsync_readme_") as work:
        for at, args, expected in sessions(text):
            p = subprocess.run([cli] + shlex.split(args), cwd=work, capture_output=True, text=True,
                               timeout=600)
            ran += 1
            if p.returncode != 0 and "built without" in p.stderr:
                print(f"{readme}:{at}: skipped (rotsync {args}: {p.stderr.strip()})")
                return SKIP
            printed = p.stdout.splitlines()
            if not matches(expected, printed):  # a note on stderr (generate -o: stdout is the program's)
                with_err = printed + p.stderr.splitlines()
                if matches(expected, with_err):
                    printed = with_err
            if p.returncode != 0:
                print(f"{readme}:{at}: rotsync {args} exited {p.returncode}: {p.stderr.strip()}")
                failed += 1
                continue
            if not matches(expected, printed):
                ok = matched_lines(expected, printed)  # where the example and the output part
                where = at + 1 + ok
                shown = expected[ok] if ok < len(expected) else "(end of the example)"
                print(f"{readme}:{where}: the example of 'rotsync {args}' says\n  {shown}\n"
                      f"but the command prints:\n" + "\n".join("  " + l for l in printed))
                failed += 1
    print(f"{ran} README examples run, {failed} differ from their output")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
