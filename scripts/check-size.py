#!/usr/bin/env python3
"""The layout's size rules: no C++ source file over 600 lines, no function over 120.

Usage: scripts/check-size.py [FILE ...] (default: every .h and .cpp git tracks outside scenes/).
Prints each file or function over its limit, one line each, and exits 1 when there is one.
Functions are found by their braces (a brace that opens after a parameter list, outside another
function); a lambda counts toward the function it is written in.
"""
import re
import subprocess
import sys

FILE_LIMIT, FUNCTION_LIMIT = 600, 120
CONTROL = re.compile(r"^\s*(if|for|while|switch|else|do|catch|try|return)\b")
RECORD = re.compile(r"\b(namespace|struct|class|union|enum)\b[^;()]*$")


def strip(line):
    """The line without comments, strings and character literals (their braces do not count)."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//")[0]


def functions(lines):
    """(first line, last line, signature) of each function body."""
    stack, found, pending = [], [], ""
    for number, raw in enumerate(lines, 1):
        line = strip(raw)
        for ch in line:
            if ch == "{":
                head = (pending + " " + line.split("{")[0]).strip()
                in_function = any(kind == "function" for kind, _, _ in stack)
                if in_function:
                    kind = "block"
                elif RECORD.search(head) and "(" not in head.split("=")[0][-1:]:
                    kind = "record"
                elif ")" in head and not CONTROL.match(head) and not re.search(r"=\s*\[", head):
                    kind = "function"
                else:
                    kind = "block"
                stack.append((kind, number, head[-80:]))
            elif ch == "}" and stack:
                kind, start, head = stack.pop()
                if kind == "function":
                    found.append((start, number, head))
        pending = "" if line.rstrip().endswith((";", "{", "}")) else (pending + " " + line)[-400:]
    return found


def main(paths):
    if not paths:
        out = subprocess.run(["git", "ls-files", "*.cpp", "*.h"], capture_output=True, text=True, check=True)
        paths = [p for p in out.stdout.split() if not p.startswith("scenes/")]
    bad = 0
    for path in paths:
        lines = open(path, encoding="utf-8").read().split("\n")
        if len(lines) - 1 > FILE_LIMIT:
            print(f"check-size: {path}: {len(lines) - 1} lines (limit {FILE_LIMIT})")
            bad += 1
        for start, end, head in functions(lines):
            if end - start + 1 > FUNCTION_LIMIT:
                print(f"check-size: {path}:{start}: a function of {end - start + 1} lines (limit {FUNCTION_LIMIT}): {head}")
                bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
