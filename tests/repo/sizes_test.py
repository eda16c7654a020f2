#!/usr/bin/env python3
"""Files and functions sized to concepts (docs/architecture.md, "Sizes"): no file of src/ over
900 lines, no function over 120 lines except the single algorithms the architecture names.

    sizes_test.py SOURCE_DIR            the check (exit 1 naming what is over)
    sizes_test.py SOURCE_DIR --list N   every function over N lines, longest first

A function is found by its definition at the start of a line (a return type, the name and its
opening parenthesis, the signature possibly over several lines, then "{") and ends at the first
"}" at the start of a line, as the project's clang-format style writes them.
"""
import glob
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from eqtest import check, finish  # noqa: E402

MAX_FILE_LINES = 900
MAX_FUNCTION_LINES = 120
# one algorithm whose loop is one idea each (docs/architecture.md, "Sizes")
NAMED = {"es_cma11", "es_cma_race", "es_de"}
DEFINITION = re.compile(r"^(static\s+|inline\s+)*[A-Za-z_][A-Za-z_0-9 \*]*\s\**([A-Za-z_0-9]+)\(")


def functions(path):
    """(name, first line, line count) of every function defined in the file."""
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        m = DEFINITION.match(lines[i])
        if m and not lines[i].rstrip().endswith(";"):
            k = i
            while k < len(lines) and not lines[k].rstrip().endswith(("{", ";")):
                k += 1
            if k < len(lines) and lines[k].rstrip().endswith("{"):
                j = k
                while j < len(lines) and not lines[j].startswith("}"):
                    j += 1
                yield m.group(2), i + 1, j - i + 1
                i = j
        i += 1


def main():
    src = os.path.join(sys.argv[1], "src")
    files = sorted(glob.glob(os.path.join(src, "**", "*.c"), recursive=True))
    check(len(files) > 50, "the sources are found (%d files under %s)" % (len(files), src))
    rows = [(n, os.path.relpath(f, sys.argv[1]), line, name) for f in files for name, line, n in functions(f)]
    if len(sys.argv) > 3 and sys.argv[2] == "--list":
        for r in sorted(rows, reverse=True):
            if r[0] > int(sys.argv[3]):
                print("%4d %s:%d %s" % r)
        return 0
    check(len(rows) > 500, "the functions are found (%d)" % len(rows))
    for f in files:
        n = open(f, encoding="utf-8").read().count("\n")
        check(n <= MAX_FILE_LINES, "%s: %d lines, at most %d" % (os.path.relpath(f, sys.argv[1]), n, MAX_FILE_LINES))
    for n, path, line, name in rows:
        check(n <= MAX_FUNCTION_LINES or name in NAMED,
              "%s:%d: %s is %d lines, at most %d (or a single algorithm named in docs/architecture.md)"
              % (path, line, name, n, MAX_FUNCTION_LINES))
    found = {name for _, _, _, name in rows}
    for name in sorted(NAMED):
        check(name in found, "%s, named as a long single algorithm, exists" % name)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
