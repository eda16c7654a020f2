#!/usr/bin/env python3
"""The module order (docs/architecture.md), checked by includes and by calls.

    error < util < model < solver, fe < modes < envelope < track, comfort < objective
      < optimizer, pareto < sweep < config < cli

A module may use only modules of a LOWER rank: a peer of the same rank (solver and fe, track
and comfort, optimizer and pareto) is as forbidden as a module above.

  includes  every #include "..." of src/MODULE/*.[ch]: "eqtune/NAME.h" belongs to module NAME
            (eqtune.h, the umbrella header, to cli; version.h to error), "DIR/file.h" to DIR;
  calls     every undefined eqtune_*/eqt_* symbol of an object file of the library or the command
            (nm on CMakeFiles/<target>.dir/src/MODULE/*.o) must be defined by an object of a
            lower module (or of the same module).

usage: module_order.py SOURCE_DIR BUILD_DIR      (a ctest)
       module_order.py --self-test              (shows that a violation is caught)
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import glob
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402

RANK = {"error": -1, "util": 0, "model": 1, "solver": 2, "fe": 2, "modes": 3, "envelope": 4,
        "track": 5, "comfort": 5, "objective": 6, "optimizer": 7, "pareto": 7, "sweep": 8,
        "config": 9, "cli": 10}
HEADER_MODULE = {"eqtune": "cli", "version": "error", "robust": "objective",  # robust.h: src/objective/robust.c
                 "design": "optimizer", "constraints": "optimizer", "pareto": "optimizer"}  # the optimiser's headers


def header_module(inc):
    """The module an include belongs to, or None for a header outside the module tree."""
    if inc.startswith("eqtune/"):
        name = inc[len("eqtune/"):]
        name = name[:-2] if name.endswith(".h") else name
        return HEADER_MODULE.get(name, name)
    if "/" in inc:
        return inc.split("/", 1)[0]
    return None


def allowed(user, used):
    return used == user or RANK[used] < RANK[user]


def include_violations(src_dir):
    """[(file, include, module, used module)] of includes against the order."""
    found = []
    for path in sorted(glob.glob(os.path.join(src_dir, "*", "*.[ch]"))):
        module = os.path.basename(os.path.dirname(path))
        check(module in RANK, "%s: module %s is in the module order" % (path, module))
        if module not in RANK:
            continue
        for line in open(path, encoding="utf-8", errors="replace"):
            m = re.match(r'\s*#\s*include\s*"([^"]+)"', line)
            if not m:
                continue
            used = header_module(m.group(1))
            if used is None:
                continue
            check(used in RANK, "%s: #include \"%s\" belongs to a known module" % (path, m.group(1)))
            if used in RANK and not allowed(module, used):
                found.append((path, m.group(1), module, used))
    return found


def nm(path):
    out = subprocess.run(["nm", path], capture_output=True, text=True, check=True).stdout
    defined, undefined = set(), set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == "U":
            undefined.add(parts[1])
        elif len(parts) == 3 and parts[1] in "TDBRC":
            defined.add(parts[2])
    return defined, undefined


def call_violations(objects):
    """objects: [(module, path)]. Returns [(path, symbol, module, defining module)]."""
    owner = {}
    uses = []
    for module, path in objects:
        defined, undefined = nm(path)
        for sym in defined:
            owner[sym] = module
        uses.append((module, path, undefined))
    found = []
    for module, path, undefined in uses:
        for sym in sorted(undefined):
            if not sym.startswith(("eqtune_", "eqt_")) or sym not in owner:
                continue
            if not allowed(module, owner[sym]):
                found.append((path, sym, module, owner[sym]))
    return found


def objects_of(src_dir, build_dir):
    """The objects of the library and the command whose source still exists (a build tree
    keeps the objects of moved or deleted sources)."""
    objs = []
    for target in ("eqtune", "eqtune_cli"):
        base = os.path.join(build_dir, "CMakeFiles", target + ".dir", "src")
        for path in sorted(glob.glob(os.path.join(base, "*", "*.c.o"))):
            module = os.path.basename(os.path.dirname(path))
            if os.path.exists(os.path.join(src_dir, module, os.path.basename(path)[:-2])):
                objs.append((module, path))
    return objs


def self_test():
    """A tree with one upward include and one upward call must give one finding each."""
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "src")
        for m in ("solver", "fe", "envelope"):
            os.makedirs(os.path.join(src, m))
        os.makedirs(os.path.join(d, "include", "eqtune"))
        for h in ("fe", "model", "solver"):
            open(os.path.join(d, "include", "eqtune", h + ".h"), "w").close()
        open(os.path.join(src, "solver", "a.c"), "w").write(
            '#include "eqtune/fe.h"\nint eqtune_fe_thing(void);\n'
            'int eqtune_solver_thing(void) { return eqtune_fe_thing(); }\n')
        open(os.path.join(src, "fe", "b.c"), "w").write(
            '#include "eqtune/model.h"\nint eqtune_fe_thing(void) { return 1; }\n')
        open(os.path.join(src, "envelope", "c.c"), "w").write(
            '#include "eqtune/solver.h"\nint eqtune_solver_thing(void);\n'
            'int eqtune_envelope_thing(void) { return eqtune_solver_thing(); }\n')
        inc = include_violations(src)
        check(len(inc) == 1 and inc[0][2:] == ("solver", "fe"),
              "self-test: the solver's include of fe.h is found (%s)" % inc)
        objs = []
        for m, f in (("solver", "a"), ("fe", "b"), ("envelope", "c")):
            o = os.path.join(d, f + ".o")
            subprocess.run(["cc", "-I", os.path.join(d, "include"), "-c", os.path.join(src, m, f + ".c"),
                            "-o", o], check=True)
            objs.append((m, o))
        calls = call_violations(objs)
        check(len(calls) == 1 and calls[0][1:] == ("eqtune_fe_thing", "solver", "fe"),
              "self-test: the solver's call into fe is found (%s)" % calls)


def main():
    if len(sys.argv) == 2 and sys.argv[1] == "--self-test":
        self_test()
    elif len(sys.argv) == 3:
        src_dir, build_dir = os.path.join(sys.argv[1], "src"), sys.argv[2]
        self_test()
        for path, inc, m, used in include_violations(src_dir):
            check(False, "%s (module %s) includes \"%s\" (module %s, not below it)" % (path, m, inc, used))
        check(True, "includes follow the module order")
        objs = objects_of(src_dir, build_dir)
        check(len(objs) > 20, "object files found under %s (%d)" % (build_dir, len(objs)))
        for path, sym, m, owner in call_violations(objs):
            check(False, "%s (module %s) calls %s of module %s, not below it" % (path, m, sym, owner))
        check(True, "calls follow the module order")
    else:
        print(__doc__)
        return 2
    return finish()


if __name__ == "__main__":
    sys.exit(main())
