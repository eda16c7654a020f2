#!/usr/bin/python3
"""eqtune robust --report DIR against an independent computation:

- band.csv's p05, p50 and p95 at every frequency recomputed here with NumPy's linear quantiles
  from `eqtune envelope PROBLEM --set ...` of every sample (its case's "set" and its "values"
  from the JSON), and its nominal column from the case's set alone, to 1e-9 relative;
- result.json is the command's --format json document; index.html shows band.svg and ecdf.svg;
  ecdf.svg has one staircase per case whose top is every sample;
- without scatter: exit 2, a message naming the file and scatter, no DIR; a DIR that cannot be
  written: exit 2, nothing on stdout, nothing created.

    robust_report_test.py EQTUNE SOURCE_DIR     (needs /usr/bin/python3 with python3-numpy)
"""
import csv
import io
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from eqtest import check, run, tempdir, finish  # noqa: E402

EQTUNE, SRC = sys.argv[1], sys.argv[2]
PROBLEM = os.path.join(SRC, "problems", "paper-robust.cfg")
# few samples and a coarse grid: every sample's envelope is recomputed below
SMALL = ["--set", "scatter.samples=7", "--set", "analysis.step_Hz=0.5", "--quiet"]


def envelope_of(sets):
    args = ["envelope", PROBLEM, "--format", "json", "--quiet", "--set", "analysis.step_Hz=0.5"]
    for s in sets:
        args += ["--set", s]
    rc, out, err = run(EQTUNE, *args)
    if rc != 0:
        print(err)
        return None
    d = json.loads(out)
    return np.array(d["frequency_Hz"]), np.array(d["value"])


def close(a, b):
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)


def test_band():
    rep = os.path.join(tempdir("robust-report"), "rep")
    rc, out, err = run(EQTUNE, "robust", PROBLEM, "--report", rep, *SMALL)
    check(rc == 0 and out.startswith("# "), "robust --report: exit 0 and the table on stdout")
    if rc != 0:
        print(err)
        return
    check(sorted(os.listdir(rep)) == ["band.csv", "band.svg", "ecdf.svg", "index.html", "result.json"],
          "robust --report: the five files, nothing else")
    rc, js, _ = run(EQTUNE, "robust", PROBLEM, "--format", "json", *SMALL)
    with open(os.path.join(rep, "result.json")) as f:
        check(rc == 0 and f.read() == js, "result.json is the --format json document")
    doc = json.loads(js)
    with open(os.path.join(rep, "band.csv")) as f:
        rows = list(csv.DictReader(f))
    names = [c["name"] for c in doc["cases"]]
    for c in doc["cases"]:
        mine = [r for r in rows if r["case"] == c["name"]]
        nominal = envelope_of(c["set"])
        samples = [envelope_of(list(c["set"]) + [f"{k}={v!r}" for k, v in s["values"].items()])
                   for s in c["samples"]]
        if nominal is None or any(s is None for s in samples):
            check(False, f"case {c['name']}: eqtune envelope of the nominal and every sample")
            continue
        freq = nominal[0]
        check(len(mine) == len(freq) and all(float(r["frequency_Hz"]) == f for r, f in zip(mine, freq)),
              f"case {c['name']}: band.csv has the analysis grid ({len(freq)} frequencies)")
        env = np.array([s[1] for s in samples])
        want = {"p05": np.quantile(env, 0.05, axis=0), "p50": np.quantile(env, 0.5, axis=0),
                "p95": np.quantile(env, 0.95, axis=0), "nominal": nominal[1]}
        bad = [(j, k, float(r[k]), want[k][j]) for j, r in enumerate(mine) for k in want
               if not close(float(r[k]), want[k][j])]
        check(not bad, f"case {c['name']}: p05, p50, p95 and nominal at every frequency = NumPy over "
              f"eqtune envelope --set of the {len(samples)} samples (1e-9 relative)")
        for b in bad[:3]:
            print("  ", b)
        spread = float(np.max(want["p95"] - want["p05"]))
        check(spread > 0, f"case {c['name']}: the band has a width (max p95 - p05 = {spread:.3g})")
    check([r["case"] for r in rows] == [n for n in names for _ in range(len(rows) // len(names))],
          "band.csv: the cases in the file's order, one block each")
    with open(os.path.join(rep, "index.html")) as f:
        html = f.read()
    check('src="band.svg"' in html and 'src="ecdf.svg"' in html and 'href="band.csv"' in html,
          "index.html shows band.svg and ecdf.svg and links band.csv")
    with open(os.path.join(rep, "ecdf.svg")) as f:
        svg = f.read()
    n = doc["samples"]
    stairs = [p for p in re.findall(r'<polyline[^>]*points="([^"]*)"', svg) if len(p.split()) == 2 * n + 2]
    check(len(stairs) == len(names), f"ecdf.svg: one staircase of {2 * n + 2} points per case")
    with open(os.path.join(rep, "band.svg")) as f:
        check(f.read().count("<polyline") == 4 * len(names), "band.svg: four curves per case")


def test_bad_input():
    d = tempdir("robust-report-bad")
    rep = os.path.join(d, "rep")
    rc, out, err = run(EQTUNE, "robust", os.path.join(SRC, "problems", "paper.cfg"), "--report", rep, "--quiet")
    check(rc == 2 and out == "" and "paper.cfg" in err and "scatter" in err and not os.path.exists(rep),
          "--report without scatter: exit 2, the file and scatter named, nothing written")
    print("  ", err.strip())
    afile = os.path.join(d, "afile")
    with open(afile, "w") as f:
        f.write("x\n")
    rc, out, err = run(EQTUNE, "robust", PROBLEM, "--report", os.path.join(afile, "rep"), *SMALL)
    check(rc == 2 and out == "" and "afile" in err and os.listdir(d) == ["afile"],
          "--report under a regular file: exit 2, the path named, nothing written")
    print("  ", err.strip())


test_band()
test_bad_input()
sys.exit(finish())
