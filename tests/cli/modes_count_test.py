#!/usr/bin/env python3
"""eqtune modes --count N for N beyond the modes the solver can reach.

`--help` promises up to --count 1000; the solver works up to kappa*L = 300 (about 42 kHz for the
paper's body, some 100 modes). Asking for more must give the modes that exist below that limit,
exit 0 and say on stderr how many were found. The high modes must be the exact roots, not the
finite-element brackets (which are ~3 % high at mode 100, the old fallback): at high frequency
the modes are the body's bending modes, whose spacing grows linearly with the mode and matches
the bare free-free beam's; the FE values do not (their spacing is ~3 % too wide).

usage: modes_count_test.py EQTUNE SOURCE_DIR
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402

eqtune, src = sys.argv[1], sys.argv[2]


def modes(count, problem="problems/paper.cfg"):
    r = subprocess.run([eqtune, "modes", f"{src}/{problem}", "--count", str(count), "--format",
                        "json", "--quiet"], capture_output=True, text=True, timeout=120)
    f = json.loads(r.stdout)["frequencies_Hz"] if r.returncode == 0 and r.stdout else None
    return r.returncode, f, r.stderr


for count in (200, 1000):
    rc, f, err = modes(count)
    check(rc == 0, f"--count {count}: exit {rc}, stderr {err.strip()!r}")
    if rc != 0:
        continue
    n = len(f)
    check(90 <= n < count, f"--count {count}: {n} modes, expected about 100")
    check(f"found {n} modes" in err and str(count) in err,
          f"--count {count}: stderr should say how many were found: {err.strip()!r}")
    check(all(b > a for a, b in zip(f, f[1:])), f"--count {count}: not strictly ascending")
    # the same list as asking for exactly what exists, and its first 10 as the default (the
    # FE brackets depend on the count, so the roots may differ in the last digits)
    def same(a, b):
        return a is not None and len(a) == len(b) and all(abs(x - y) <= 1e-10 * y
                                                          for x, y in zip(a, b))
    rc2, f2, err2 = modes(n)
    check(rc2 == 0 and same(f2, f) and err2.strip() == "",
          f"--count {n}: expected the same {n} modes and no note, got {rc2} {err2.strip()!r}")
    rc3, f10, _ = modes(10)
    check(rc3 == 0 and same(f10, f[:10]), "--count 10: the first 10 of the long list")
    # high modes are bending modes: the spacing grows with the mode
    gaps = [b - a for a, b in zip(f[40:], f[41:])]
    check(all(b > a for a, b in zip(gaps, gaps[1:])), "spacing of the high modes not increasing")
    # the free-free beam, f = (beta L)^2 c with c = sqrt(EI/rho) / (2 pi L^2) and
    # beta L = (j + 1/2) pi: consecutive bending modes differ by ~ 2 pi (beta L) c
    L, m, EI = 25.0, 30000.0, 3.96e9
    c = (EI / (m / L)) ** 0.5 / (2 * 3.141592653589793 * L * L)
    for k in range(50, n - 1, 10):
        beta_l = (f[k] / c) ** 0.5
        expect = 2 * 3.141592653589793 * beta_l * c
        check(0.9 < (f[k + 1] - f[k]) / expect < 1.1,
              f"mode {k + 1}: spacing {f[k + 1] - f[k]:.1f} Hz, beam estimate {expect:.1f} Hz")

# a --max-Hz below the count: fewer modes, exit 0, a note
rc = subprocess.run([eqtune, "modes", f"{src}/problems/paper.cfg", "--count", "50", "--max-Hz",
                     "100", "--format", "csv"], capture_output=True, text=True, timeout=60)
check(rc.returncode == 0 and "fewer than the 50 asked for" in rc.stderr,
      f"--max-Hz 100 --count 50: exit {rc.returncode}, {rc.stderr.strip()!r}")

sys.exit(finish())
