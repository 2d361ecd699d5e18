#!/usr/bin/env python3
"""No function in src/ or cli/ is longer than 150 lines (its body, from the line of its
opening brace to the line of its closing brace).

A function is a brace block at namespace or class scope whose header (the text since the
previous ';', '{' or '}' at that scope) ends in a parameter list, possibly with qualifiers,
a trailing return type or a constructor's initializer list; lambdas and blocks inside a
function count as part of it. Comments, string and character literals are blanked first.
Exit 1, listing every function over the limit as file:line: name (N lines), if one exists.
Usage: check_function_length.py SOURCE_DIR [--list N]   (--list N prints every function of
N lines or more, longest first).
"""
import fnmatch
import re
import sys
from pathlib import Path

LIMIT = 150
DIRS = ("src", "cli")
SUFFIXES = (".cpp", ".hpp", ".h")
# Files allowed over the limit, as fnmatch patterns, each with the reason (a function over the
# limit there is listed but does not fail the check). None is: every function in src/ and cli/
# is within the limit.
ALLOW: dict[str, str] = {}
SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^()]*$|\bextern\s+\"C\"\s*$|=\s*$")
FUNC_TAIL = re.compile(
    r"\)\s*(const|noexcept(\([^()]*\))?|override|final|mutable|&|&&|\s)*"
    r"(->\s*[\w:<>,\s*&\[\]]+)?\s*$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else)\b\s*(\(.*)?$", re.S)
NAME = re.compile(r"([~\w:<>]+(?:operator\s*\S+)?)\s*\(")


def blank(text: str) -> str:
    """Comments, string and character literals (raw strings too) replaced by spaces; newlines kept."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(text: str):
    """(name, line of '{', body lines) of every function defined in `text`."""
    src = blank(text)
    found = []
    header_start = 0
    # Stack of open blocks: "scope" (namespace, class), "init" (brace initializer at scope
    # level) or ("func", name, line).
    stack = []
    i, n = 0, len(src)
    while i < n:
        c = src[i]
        in_func = any(isinstance(b, tuple) for b in stack)
        if c == "{":
            if in_func:
                stack.append("block")
            else:
                header = src[header_start:i].strip()
                line = src.count("\n", 0, i) + 1
                if SCOPE.search(header) or not header:
                    stack.append("scope")
                    header_start = i + 1
                elif FUNC_TAIL.search(header) and not CONTROL.match(header.split()[0] if header else ""):
                    m = None
                    for m in NAME.finditer(header.split(") :")[0] if ") :" in header else header):
                        break
                    stack.append(("func", m.group(1) if m else "?", line))
                elif re.search(r"[\w>\]]\s*$", header) and "(" in header and re.search(r"\)\s*:", header):
                    stack.append("init")  # a member's brace initializer in a constructor's list
                else:
                    stack.append("init")  # a variable's or a default member initializer
            i += 1
            continue
        if c == "}":
            top = stack.pop() if stack else "scope"
            if isinstance(top, tuple):
                start = top[2]
                end = src.count("\n", 0, i) + 1
                found.append((top[1], start, end - start + 1))
                header_start = i + 1
            elif top == "scope":
                header_start = i + 1
            # after an initializer the header goes on (a constructor's body may follow)
            i += 1
            continue
        if c == ";" and not in_func and (not stack or stack[-1] == "scope"):
            header_start = i + 1
        i += 1
    return found


def main() -> int:
    root = Path(sys.argv[1])
    listing = int(sys.argv[sys.argv.index("--list") + 1]) if "--list" in sys.argv else None
    bad, allowed, every = [], [], []
    for d in DIRS:
        for f in sorted((root / d).rglob("*")):
            if f.suffix not in SUFFIXES:
                continue
            rel = f.relative_to(root).as_posix()
            for name, line, length in functions(f.read_text(encoding="utf-8", errors="replace")):
                every.append((length, f"{rel}:{line}: {name} ({length} lines)"))
                if length <= LIMIT:
                    continue
                msg = f"{rel}:{line}: {name} is {length} lines, over {LIMIT}"
                why = next((r for p, r in ALLOW.items() if fnmatch.fnmatch(rel, p)), None)
                (allowed if why else bad).append((msg, why))
    if listing is not None:
        for length, text in sorted(every, reverse=True):
            if length >= listing:
                print(text)
    for msg, why in allowed:
        print(f"allowed ({why}): {msg}")
    for msg, _ in bad:
        print(msg, file=sys.stderr)
    if not every:
        print("no functions found: wrong source directory?", file=sys.stderr)
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
