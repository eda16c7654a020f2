#!/usr/bin/env python3
"""Hostile inputs, through the command line: impossible work is refused up front
(exit 2 in under a second, the keys and the estimate named, --max-work to raise the limit), a
budget near 2^63 does not overflow, user strings are escaped in messages, and the algorithm
names are checked with their line.

usage: limits_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def run(exe, *args):
    t0 = time.time()
    p = subprocess.run([exe, *args, "--quiet"], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr, time.time() - t0


def main():
    exe, src = sys.argv[1], sys.argv[2]
    paper = os.path.join(src, "problems", "paper.cfg")
    layout = os.path.join(src, "problems", "paper-layout.cfg")
    pareto = os.path.join(src, "problems", "paper-pareto.cfg")
    cases = [
        ("a grid of 1e7 frequencies x 1e5 points", ["peaks", paper, "--set", "analysis.scan=\"grid\"",
                                                    "--set", "analysis.step_Hz=2.2e-6",
                                                    "--set", "analysis.response_step_m=2.5e-4"], "analysis.step_Hz"),
        ("max_evaluations = 2^63 - 1", ["optimize", layout, "--set",
                                        "optimize.algorithm.max_evaluations=9223372036854775807"],
         "optimize.algorithm.max_evaluations"),
        ("a pareto budget of 1e12", ["pareto", pareto, "--set", "optimize.algorithm.max_evaluations=1000000000000"],
         "optimize.algorithm.max_evaluations"),
        ("a sweep of 1e8 points", ["sweep", paper, "--vary", "eq1.position_m=13:20:0.0007",
                                   "--vary", "*.frequency_Hz=5:12:0.0007"], "--vary"),
        # the adaptive scan resolves the wheelbase filter, whose peaks come every 1/delay Hz:
        # at 0.0005 km/h more than its 4e6 samples (was: exit 1 after the model was built)
        ("an adaptive scan beyond its sample cap", ["peaks", paper, "--set", "excitation.coherent=false",
                                                    "--set", "excitation.speed_kmh=0.0005"], "analysis.scan"),
        # ... and at 0.05 km/h an objective of seconds: 3000 of them are refused up front
        ("a search over a slow train's many peaks", ["optimize", layout, "--set", "excitation.coherent=false",
                                                     "--set", "excitation.speed_kmh=0.05",
                                                     "--set", "optimize.algorithm.max_evaluations=3000"],
         "optimize.algorithm.max_evaluations"),
    ]
    for what, args, key in cases:
        rc, out, err, dt = run(exe, *args)
        check(rc == 2 and out == "" and dt < 1.0 and key in err,
              "%s: refused at once, exit 2, %s named (%d, %.2f s: %s)" % (what, key, rc, dt, err.strip()[:200]))
    rc, out, err, dt = run(exe, "peaks", paper, "--set", "analysis.step_Hz=2.2e-5",
                           "--set", "analysis.response_step_m=2.5e-4", "--max-work", "1e9", "--help")
    check(rc == 0, "--max-work is an option of every command")
    rc, out, err, dt = run(exe, "peaks", paper, "--max-work", "-1")
    check(rc == 2 and "--max-work" in err, "--max-work must be > 0")
    with tempfile.TemporaryDirectory() as d:
        # a target holding a newline and an escape sequence: echoed escaped
        bad = os.path.join(d, "bad-target.cfg")
        vehicle = open(paper).read()
        open(bad, "w").write(vehicle + 'optimize = { variables = ( { target = "eq1\\n\\x1b[2J.mass_kg"; '
                             'min = 1.0; max = 2.0; } ); };\n')
        rc, out, err, dt = run(exe, "optimize", bad)
        check(rc == 2 and "\x1b" not in err and "\n" not in err.strip(),
              "a target with a newline and ESC[2J is echoed escaped (%r)" % err)
        # an unknown algorithm: named with its line
        alg = os.path.join(d, "bad-algorithm.cfg")
        open(alg, "w").write(vehicle + 'optimize = {\n  variables = ( { target = "eq1.position_m"; min = 14.0; max = 16.0; } );\n'
                             '  algorithm = { global = "GN_NOPE"; };\n};\n')
        line = len(vehicle.splitlines()) + 3
        rc, out, err, dt = run(exe, "optimize", alg)
        check(rc == 2 and ("%s:%d: optimize.algorithm.global" % (alg, line)) in err,
              "an unknown algorithm is reported at its line (%r)" % err.strip())
        # 1001 units: the hard bound, the key named
        units = os.path.join(d, "units.cfg")
        body = vehicle[:vehicle.index("equipment = (")]
        rest = vehicle[vehicle.index("excitation ="):]
        eq = ",\n".join('{ name = "u%d"; mass_kg = 10.0; position_m = %g; }' % (i, 1 + (i % 20)) for i in range(1001))
        open(units, "w").write(body + "equipment = (\n" + eq + "\n);\n" + rest)
        rc, out, err, dt = run(exe, "peaks", units)
        check(rc == 2 and "at most 1000 units" in err, "1001 units refused with the bound named (%s)" % err.strip()[:200])
    return finish()


if __name__ == "__main__":
    sys.exit(main())
