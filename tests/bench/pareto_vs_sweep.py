#!/usr/bin/env python3
"""eqtune pareto's front search against the epsilon-constraint sweep it replaced, at
the same budget: hypervolumes against one fixed reference point (test_pareto's), wall-clock
medians. The sweep needs the old binary: the tree before 20c0aca (`git worktree add --detach
/work/oldpareto 20c0aca^` and a Release build of eqtune_cli there; OLD= its path).

usage: [OLD=old/eqtune] [NEW=build/eqtune] [PROB=problems/paper-pareto.cfg] [REF=r1,r2]
       [GRID=hypervolume of the test's grid front] tests/bench/pareto_vs_sweep.py [REPEATS]
docs/performance.md gives the figures and the values for paper-pareto-4var.cfg.
"""
import json, subprocess, time, statistics, sys
import os
REF = tuple(map(float, os.environ.get("REF", "1.0764679203108836,0.24256833332855432").split(",")))
GRID = float(os.environ.get("GRID", "1.466832e-01"))
OLD = os.environ.get("OLD", "/work/oldpareto/build/eqtune")
NEW = os.environ.get("NEW", "build/eqtune")


def hv(front):
    """exact 2-D hypervolume of the points dominating REF"""
    pts = sorted((p['peak1'], p['peak2']) for p in front if p['peak1'] < REF[0] and p['peak2'] < REF[1])
    h, prev2 = 0.0, REF[1]
    for a, b in pts:
        if b < prev2:
            h += (REF[0] - a) * (prev2 - b)
            prev2 = b
    return h


runs = [("old: 15 eps-searches x 200 (3000 in all)", OLD, ["--set", "optimize.pareto.points=15", "--set", "optimize.algorithm.max_evaluations=200"]),
        ("old: 15 eps-searches x 3000 (the issue's default)", OLD, ["--set", "optimize.pareto.points=15", "--set", "optimize.algorithm.max_evaluations=3000"]),
        ("new: one front search of 3000", NEW, ["--set", "optimize.algorithm.max_evaluations=3000", "--threads", "1"]),
        ("new: one front search of 3000, 2 threads", NEW, ["--set", "optimize.algorithm.max_evaluations=3000", "--threads", "2"])]
reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
for name, exe, args in runs:
    ts = []
    for r in range(reps):
        t0 = time.time()
        out = subprocess.run([exe, "pareto", os.environ.get("PROB", "problems/paper-pareto.cfg"), "--format", "json", *args], capture_output=True, text=True).stdout
        ts.append(time.time() - t0)
    d = json.loads(out)
    h = hv(d['front'])
    print("%-50s evaluations %6d  front %5d  HV %.6e  HV/grid %.4f  wall median %.2f s (%s)" % (name, d['evaluations'], len(d['front']), h, h / GRID, statistics.median(ts), " ".join("%.2f" % x for x in ts)))
