#!/usr/bin/env python3
"""The same search, the same bytes, whatever the environment: `eqtune optimize` on a 6-variable
layout problem (problems/metro-6var.cfg, every stage of the auto strategy runs) prints the same
JSON under OMP_NUM_THREADS=1, OPENBLAS_NUM_THREADS=1, OPENBLAS_CORETYPE=Sandybridge and a plain
environment, with one thread and with two. The search's linear algebra is its own and the
solver's small systems are solved in-house, so neither the BLAS the machine provides (reference
or OpenBLAS), nor its CPU kernel, nor its thread count may change a bit; CI runs this test with
OpenBLAS as the system's BLAS too.

usage: determinism_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def main():
    exe, src = sys.argv[1], sys.argv[2]
    problem = os.path.join(src, "problems", "metro-6var.cfg")
    base = {k: v for k, v in os.environ.items()
            if not k.startswith(("OMP_", "OPENBLAS_", "GOTO_", "MKL_"))}
    environments = [
        ("plain", {}),
        ("OMP_NUM_THREADS=1", {"OMP_NUM_THREADS": "1"}),
        ("OPENBLAS_NUM_THREADS=1", {"OPENBLAS_NUM_THREADS": "1"}),
        ("OPENBLAS_CORETYPE=Sandybridge", {"OPENBLAS_CORETYPE": "Sandybridge"}),
    ]
    # A build on the system's shared LAPACK (a shared libeqtune, OpenBLAS when that is the
    # system's BLAS) computes the tuned-absorber estimate ("fixed_point": the first bending mode
    # and its shape, by LAPACK) with OpenBLAS's kernel for the CPU, and OPENBLAS_CORETYPE moves its
    # last bits; the search itself calls no BLAS. There the comparison leaves that entry out and
    # says so; a default build (the reference LAPACK linked in) compares every byte.
    ldd = subprocess.run(["ldd", exe], capture_output=True, text=True).stdout
    shared_lapack = "liblapack.so" in ldd
    if shared_lapack:
        print("note: %s links the system's shared LAPACK: \"fixed_point\" (LAPACK's) is left out of "
              "the comparison" % exe)

    def comparable(out):
        if not shared_lapack:
            return out
        doc = json.loads(out)
        doc.pop("fixed_point", None)
        return json.dumps(doc).encode()

    for threads in ("1", "2"):
        outputs = []
        for name, extra in environments:
            env = dict(base, **extra)
            p = subprocess.run([exe, "optimize", problem, "--format", "json", "--threads", threads, "--quiet"],
                               capture_output=True, env=env, timeout=600)
            check(p.returncode == 0 and p.stdout.startswith(b"{"),
                  "--threads %s, %s: exit 0 with JSON (%d: %s)" % (threads, name, p.returncode, p.stderr[:200]))
            outputs.append((name, comparable(p.stdout) if p.returncode == 0 else p.stdout))
        for name, out in outputs[1:]:
            check(out == outputs[0][1], "--threads %s: %s prints the plain environment's bytes" % (threads, name))
    return finish()


if __name__ == "__main__":
    sys.exit(main())
