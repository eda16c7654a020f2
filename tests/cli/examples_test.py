#!/usr/bin/env python3
"""examples/ and docs/cli.md against the command as it is:

  - every examples/*.txt starts with "$ eqtune ARGS" and holds exactly what that command prints
    today (stdout and stderr, as examples/run-examples.sh writes them), byte for byte: the bytes
    of one build, gcc's (CI does not run this test on the clang build, whose last bits differ);
  - examples/run-examples.sh makes every one of them (no example nobody regenerates);
  - every option of every command's --help is in docs/cli.md, and every option of its table of
    common options is in every --help (the man page is checked against the help texts by
    tests/cli/man_test.sh).
To update the examples after an output changed on purpose: examples/run-examples.sh build/eqtune

usage: examples_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import glob
import os
import re
import shlex
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def main():
    exe, src = os.path.abspath(sys.argv[1]), sys.argv[2]
    script = open(os.path.join(src, "examples", "run-examples.sh"), encoding="utf-8").read()
    made = set(re.findall(r"^run (\S+) ", script, re.M))
    files = sorted(glob.glob(os.path.join(src, "examples", "*.txt")))
    check(len(files) >= 10, "examples: at least 10 (%d)" % len(files))
    for path in files:
        name = os.path.basename(path)[:-4]
        text = open(path, encoding="utf-8").read()
        first, _, body = text.partition("\n")
        if not check(first.startswith("$ eqtune "), "%s: starts with the command line (%r)" % (name, first)):
            continue
        check(name in made, "%s: made by examples/run-examples.sh" % name)
        args = shlex.split(first[len("$ eqtune "):])
        p = subprocess.run([exe, *args], cwd=src, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=600)
        if not check(p.stdout == body, "%s: what 'eqtune %s' prints today (examples/run-examples.sh "
                     "build/eqtune to regenerate)" % (name, " ".join(args))):
            a, b = body.splitlines(), p.stdout.splitlines()
            for i in range(max(len(a), len(b))):
                if i >= len(a) or i >= len(b) or a[i] != b[i]:
                    print("  line %d\n  example: %r\n  today:   %r" % (i + 2, a[i] if i < len(a) else None,
                                                                     b[i] if i < len(b) else None))
                    break
    docs = open(os.path.join(src, "docs", "cli.md"), encoding="utf-8").read()
    top = subprocess.run([exe, "--help"], stdout=subprocess.PIPE, text=True).stdout
    commands = re.findall(r"^  (\S+)\s{2,}\S", top.split("commands:", 1)[1], re.M)
    check(len(commands) >= 10, "eqtune --help lists the commands (%s)" % commands)
    for c in commands:
        h = subprocess.run([exe, c, "--help"], stdout=subprocess.PIPE, text=True).stdout
        for opt in re.findall(r"^  (--[A-Za-z][-A-Za-z]*)", h, re.M):
            check(re.search(r"[`\[]" + re.escape(opt) + r"\b", docs),
                  "eqtune %s %s: in docs/cli.md" % (c, opt))
    # and the other way: every option of docs/cli.md's table of common options is in each --help
    table = docs.split("## Options of every command", 1)[1].split("\n## ", 1)[0]
    common = re.findall(r"^\| `(--[A-Za-z][-A-Za-z]*)", table, re.M)
    check(len(common) >= 5, "docs/cli.md: the table of common options (%s)" % common)
    for c in commands:
        h = subprocess.run([exe, c, "--help"], stdout=subprocess.PIPE, text=True).stdout
        for opt in common:
            check(re.search(r"^  " + re.escape(opt) + r"\b", h, re.M), "docs/cli.md's %s: in eqtune %s --help" % (opt, c))
    return finish()


if __name__ == "__main__":
    sys.exit(main())
