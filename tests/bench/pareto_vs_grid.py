#!/usr/bin/env python3
"""The hypervolume of `eqtune pareto`'s front against an exhaustive grid's, at several budgets
and seeds (a measurement for docs/search.md, not a test).

usage: pareto_vs_grid.py EQTUNE PROBLEM.cfg OBJ1 OBJ2 --vary T=A:B:S [--vary ...]
                         --budgets 1000,3000 [--seeds 1,2,3,4]

The grid is one `eqtune sweep` over the --vary axes (its feasible rows, the problem's constraints);
its front's reference point, 1.05 x the worst of each objective on the grid front, is used for
every run, so the ratios of one problem are comparable across budgets, seeds and code versions.
The problem's optimize.algorithm (max_evaluations, seed, a named global/local algorithm) is
replaced in a temporary copy: the default search (auto) with the budget and seed asked for.
"""
import argparse
import csv
import io
import json
import os
import re
import subprocess
import tempfile


def front(points):
    out, best = [], float("inf")
    for p in sorted(points):
        if p[1] < best:
            out.append(p)
            best = p[1]
    return out


def hypervolume(points, ref):
    h, prev = 0.0, ref[1]
    for a, b in front([p for p in points if p[0] < ref[0] and p[1] < ref[1]]):
        h += (ref[0] - a) * (prev - b)
        prev = b
    return h


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("eqtune")
    ap.add_argument("problem")
    ap.add_argument("obj1")
    ap.add_argument("obj2")
    ap.add_argument("--vary", action="append", required=True)
    ap.add_argument("--budgets", default="1000,3000")
    ap.add_argument("--seeds", default="1")
    a = ap.parse_args()
    sweep = [a.eqtune, "sweep", a.problem, "--format", "csv", "--quiet", "--threads", "0"]
    for v in a.vary:
        sweep += ["--vary", v]
    rows = list(csv.reader(io.StringIO(subprocess.run(sweep, capture_output=True, text=True, check=True).stdout)))
    head = rows[0]
    col = {k: head.index(k) if k in head else len(head) - 1 for k in (a.obj1, a.obj2)}
    feas = head.index("feasible")
    grid = front([(float(r[col[a.obj1]]), float(r[col[a.obj2]])) for r in rows[1:] if r[feas] == "true"])
    ref = (1.05 * max(p[0] for p in grid), 1.05 * max(p[1] for p in grid))
    hv_grid = hypervolume(grid, ref)
    print("%s: grid %d feasible points, %d on its front; reference (%.6g, %.6g), hypervolume %.6e"
          % (a.problem, sum(r[feas] == "true" for r in rows[1:]), len(grid), ref[0], ref[1], hv_grid))
    text = open(a.problem).read()
    text = re.sub(r'(global|local)\s*=\s*"[^"]*"\s*;', "", text)
    with tempfile.TemporaryDirectory() as tmp:
        for seed in a.seeds.split(","):
            line = []
            for budget in a.budgets.split(","):
                t = re.sub(r"max_evaluations\s*=\s*\d+", "max_evaluations = %s" % budget, text)
                t = re.sub(r"seed\s*=\s*\d+", "seed = %s" % seed, t)
                cfg = os.path.join(tmp, "p.cfg")
                with open(cfg, "w") as f:
                    f.write(t)
                out = subprocess.run([a.eqtune, "pareto", cfg, "--format", "json"], capture_output=True,
                                     text=True, check=True).stdout
                pts = [(p[a.obj1], p[a.obj2]) for p in json.loads(out)["front"]]
                line.append("%s: %.4f" % (budget, hypervolume(pts, ref) / hv_grid))
            print("  seed %s, hypervolume / grid's at budgets %s" % (seed, "  ".join(line)))


if __name__ == "__main__":
    main()
