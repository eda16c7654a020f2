#!/usr/bin/env python3
"""Work estimates against the work: for every problem in problems/ and every command that checks
its work before computing (optimize, tune, pareto, sweep, whatif --optimize; and the single
evaluation every command guards), the estimate printed when the work is refused (exit 2,
"found work of about E s on one core") against the CPU time the same command then takes on one
thread; and a million evaluations of the layout problem, accepted with the default limit and
refused with one they do not fit. The claim (docs/performance.md) is a factor 2 on an idle machine; the test allows a
factor 4, for a machine busy with other work.

usage: work_estimate_test.py EQTUNE_BINARY SOURCE_DIR [--table]   Prints "N passed, N failed";
--table prints every estimate, measurement and ratio (the figures of docs/performance.md).
"""
import glob
import os
import re
import resource
import signal
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402

TOLERANCE = 4.0


def estimate(exe, args, max_work):
    """The estimate of the refusal message at --max-work max_work, or None when not refused."""
    p = subprocess.run([exe, *args, "--max-work", repr(max_work), "--quiet"], capture_output=True, text=True,
                       timeout=600)
    m = re.search(r"found work of about ([0-9.e+-]+) s on one core", p.stderr)
    return (float(m.group(1)) if m else None), p


def raw_cpu(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), p


START = None


def cpu_of(exe, args):
    """CPU seconds (user + system) of the command run to its end, less the process start (the
    least of three `eqtune --version`: loading the libraries, and OpenBLAS's own start when a
    shared build runs on it), which the estimate of the work leaves out; and its exit status."""
    global START
    if START is None:
        START = min(raw_cpu([exe, "--version"])[0] for _ in range(3))
    cpu, p = raw_cpu([exe, *args, "--quiet"])
    return max(cpu - START, 1e-6), p


def has(path, text):
    return text in open(path).read()


def main():
    exe, src = sys.argv[1], sys.argv[2]
    table = "--table" in sys.argv
    rows = []
    for path in sorted(glob.glob(os.path.join(src, "problems", "*.cfg"))):
        name = os.path.basename(path)
        comfort = has(path, "sperling_max") or has(path, "wb_rms_max") or has(path, "wk_rms_max")
        budget = "40" if comfort else "400"
        cases = []
        variables = has(path, "target =")
        if variables:
            cases.append(("optimize", ["optimize", path, "--set", "optimize.algorithm.max_evaluations=" + budget]))
            if not comfort:  # the file's own budget before the change: 3000 comfort evaluations are a minute
                cases.append(("whatif --optimize", ["whatif", path, "--optimize", "--set",
                                                    "optimize.algorithm.max_evaluations=" + budget]))
        if has(path, "pareto"):
            cases.append(("pareto", ["pareto", path, "--set", "optimize.algorithm.max_evaluations=" + budget]))
        if has(path, 'mount = "elastic"'):
            cases.append(("tune", ["tune", path, "--set", "optimize.algorithm.max_evaluations=" + budget]))
            cases.append(("sweep", ["sweep", path, "--vary", "*.frequency_Hz=4:14:%s" % ("1" if comfort else "0.1")]))
        if has(path, "scatter = {"):  # (samples + 1) x cases evaluations
            cases.append(("robust", ["robust", path]))
        # the single evaluation every command guards: `peaks`, repeated to measure
        single, p = estimate(exe, ["peaks", path], 1e-12)
        check(single is not None and p.returncode == 2,
              "%s: a single evaluation's estimate is printed when refused (%s)" % (name, p.stderr.strip()[:200]))
        if single is None:
            continue
        for what, args in cases:
            args = args + (["--format", "json"] if what.startswith("whatif") else ["--threads", "1", "--format", "json"])
            est, p = estimate(exe, args, 10.0 * single)
            check(est is not None and p.returncode == 2,
                  "%s %s: refused at --max-work 10 x one evaluation, with the estimate (%d: %s)"
                  % (name, what, p.returncode, p.stderr.strip()[:200]))
            if est is None:
                continue
            cpu, p = cpu_of(exe, args)
            check(p.returncode in (0, 3), "%s %s: runs (%d: %s)" % (name, what, p.returncode, p.stderr.strip()[:200]))
            if p.returncode == 3 and re.search(r'"evaluations": [01][,}]', p.stdout):
                continue  # refused by the constraints' precheck before any work: nothing to compare
            ratio = est / cpu if cpu > 0 else float("inf")
            rows.append((name, what, est, cpu, ratio))
            check(1.0 / TOLERANCE <= ratio <= TOLERANCE,
                  "%s %s: estimate %.3g s, measured %.3g s CPU: ratio %.2f, expected within a factor %g"
                  % (name, what, est, cpu, ratio, TOLERANCE))
    # a million evaluations of the layout problem (~0.6 ms each: ten minutes) fit the default
    # limit of 1800 s: accepted (it runs until Ctrl-C, which stops it with the best so far) ...
    layout = os.path.join(src, "problems", "emu-trailer-layout.cfg")
    million = ["optimize", layout, "--set", "optimize.algorithm.max_evaluations=1000000", "--threads", "1",
               "--format", "json"]
    # (a build several times slower, under the sanitizers, really needs more than the default
    # limit: then the limit that the estimate fits is three times the estimate)
    single, p = estimate(exe, ["peaks", layout], 1e-12)
    first, p = estimate(exe, million, 10.0 * single if single else 1e-3)
    limit = [] if first is not None and first < 1200 else ["--max-work", repr(3.0 * first if first else 1e6)]
    p = subprocess.Popen([exe, *million, *limit], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        p.wait(timeout=5)
        started = False
    except subprocess.TimeoutExpired:
        started = True
        p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    m = re.search(r"about ([0-9.e+-]+) s of work on one core", err)
    check(started and p.returncode == 1 and '"interrupted": true' in out and m is not None
          and float(m.group(1)) < (1800 if not limit else float(limit[1])),
          "1e6 evaluations of %s: accepted with %s, the estimate said once, stopped by Ctrl-C with the "
          "best so far and exit 1 (%s, %s)" % (os.path.basename(layout), "the default limit" if not limit else
                                               "--max-work " + limit[1], p.returncode, err.strip()[:300]))
    # ... and refused, at once, with a limit it does not fit
    cut = 60.0 if not limit else float(limit[1]) / 30.0
    est, p = estimate(exe, million, cut)
    check(p.returncode == 2 and est is not None and est > cut and "optimize.algorithm.max_evaluations" in p.stderr,
          "1e6 evaluations refused with --max-work %g (%s)" % (cut, p.stderr.strip()[:300]))
    within2 = sum(1 for r in rows if 0.5 <= r[4] <= 2.0)
    print("%d of %d estimates within a factor 2 of the measured CPU time (worst ratio %.2f, best %.2f)"
          % (within2, len(rows), max(r[4] for r in rows) if rows else float("nan"),
             min(r[4] for r in rows) if rows else float("nan")))
    if table:
        print("| problem | command | estimate (s) | measured CPU (s) | ratio |")
        print("|---|---|---|---|---|")
        for r in rows:
            print("| %s | %s | %.3g | %.3g | %.2f |" % r)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
