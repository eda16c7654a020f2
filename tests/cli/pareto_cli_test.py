#!/usr/bin/env python3
"""eqtune pareto for people, through the command line (problems/paper-pareto.cfg):

  - the table shows at most 25 designs, all distinct at the printed precision, the knee among
    them, numbered as in the whole front; --all prints every design;
  - JSON and CSV keep every point with its shown/knee marks; the knee and the shown points
    are what a brute-force recomputation from the JSON's own numbers gives;
  - the whatif command printed for the knee (or --design N) evaluates that design: its "after"
    peaks equal the front's objectives; --report's "after" is the knee or design N;
  - a flagged peak jump is a real discontinuity: along the straight path between the two
    designs (peaks at 21 designs), the peak's frequency jumps in one step;
  - an impossible problem: exit 3, the reason on stdout and stderr, no front table, no report;
  - --design out of range or malformed, --all/--design on another command: exit 2.

usage: pareto_cli_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import csv
import io
import json
import math
import os
import re
import shlex
import sys
import tempfile
import functools

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


run = functools.partial(eqtest.run, timeout=600)


def table_rows(out):
    """The front table's rows: (number, [cells]) of the lines under the '#' header."""
    lines = out.splitlines()
    start = next(i for i, l in enumerate(lines) if re.match(r"^\s+#\s", l))
    rows = []
    for l in lines[start + 1:]:
        cells = l.split()
        if not cells or not cells[0].isdigit():
            break
        rows.append((int(cells[0]), cells[1:]))
    return lines[start].split(), rows


def knee_brute(points, use):
    """Nearest the ideal point in objectives normalised by their range (Chebyshev)."""
    idx = [i for i in range(len(points)) if use[i]]
    lo = [min(points[i][k] for i in idx) for k in (0, 1)]
    hi = [max(points[i][k] for i in idx) for k in (0, 1)]
    best, knee = None, None
    for i in idx:
        d = max((points[i][k] - lo[k]) / (hi[k] - lo[k]) if hi[k] > lo[k] else 0 for k in (0, 1))
        if best is None or d < best:
            best, knee = d, i
    return knee


def spread_brute(points, use, m):
    idx = [i for i in range(len(points)) if use[i]]
    if len(idx) <= m:
        return set(idx)
    lo = [min(points[i][k] for i in idx) for k in (0, 1)]
    hi = [max(points[i][k] for i in idx) for k in (0, 1)]
    s = [0.0]
    for a, b in zip(idx, idx[1:]):
        s.append(s[-1] + math.hypot((points[b][0] - points[a][0]) / (hi[0] - lo[0]),
                                    (points[b][1] - points[a][1]) / (hi[1] - lo[1])))
    shown = set()
    for j in range(m):
        t = s[-1] * j / (m - 1)
        shown.add(idx[min(range(len(idx)), key=lambda q: abs(s[q] - t))])
    return shown


def main():
    exe, src = sys.argv[1], sys.argv[2]
    par = os.path.join(src, "problems", "paper-pareto.cfg")
    targets = ["eq3.position_m", "*.frequency_Hz"]

    # ---- the table and the JSON of the same run
    rc, table, err = run(exe, "pareto", par)
    check(rc == 0, "pareto: exit 0 (%d: %s)" % (rc, err.strip()))
    rc, out, err = run(exe, "pareto", par, "--format", "json")
    doc = json.loads(out)
    front = doc["front"]
    header, rows = table_rows(table)
    check(header[:3] == ["#", "peak1", "peak2"] and header[3:5] == targets,
          "pareto table: # peak1 peak2 and the targets (%s)" % header)
    check(2 <= len(rows) <= 25, "pareto table: at most 25 designs (%d)" % len(rows))
    designs = [tuple(cells[2:4]) for _, cells in rows]
    check(len(set(designs)) == len(designs), "pareto table: every design distinct as printed")
    knee = [n for n, cells in rows if "knee" in cells[4:]]
    check(len(knee) == 1 and knee[0] == doc["knee"], "pareto table: the knee marked, the JSON's (%s)" % knee)
    check(len(front) > 100, "pareto json: every point of the front kept (%d)" % len(front))
    check(all(p["number"] == i + 1 for i, p in enumerate(front)), "pareto json: points numbered 1..N")
    check(sum(p["knee"] for p in front) == 1 and front[doc["knee"] - 1]["knee"],
          "pareto json: one knee, the top-level knee")
    check([n for n, _ in rows] == [p["number"] for p in front if p["shown"]],
          "pareto json: the shown marks are the table's rows")
    for n, cells in rows:
        p = front[n - 1]
        if not check(abs(float(cells[0]) - p["peak1"]) <= 1e-6 * p["peak1"] and
                     abs(float(cells[1]) - p["peak2"]) <= 1e-6 * p["peak2"],
                     "pareto table row %d: the JSON's point %d" % (n, n)):
            break
    # brute force from the JSON's numbers: merge designs printed alike (%.6g), knee, spread
    text = ["%.6g %.6g" % (p["design"][targets[0]], p["design"][targets[1]]) for p in front]
    # (consecutive duplicates: the front is sorted by peak1, equal designs are neighbours)
    use = [True] + [text[i] != text[i - 1] for i in range(1, len(front))]
    pts = [(p["peak1"], p["peak2"]) for p in front]
    check(doc["distinct"] == sum(use), "pareto json: distinct designs %d (brute force %d)" % (doc["distinct"], sum(use)))
    kb = knee_brute(pts, use)
    check(kb + 1 == doc["knee"], "pareto: knee %d, brute force %d" % (doc["knee"], kb + 1))
    sb = spread_brute(pts, use, 20) | {kb}
    check(sb == {p["number"] - 1 for p in front if p["shown"]},
          "pareto: the shown designs are the brute-force spread (20 by normalised arc length) and the knee")
    for a, b in zip(front, front[1:]):
        if not check(a["peak1"] <= b["peak1"] and a["peak2"] >= b["peak2"], "pareto json: sorted front"):
            break

    # ---- --all, CSV
    rc, out, err = run(exe, "pareto", par, "--all")
    check(rc == 0 and len(table_rows(out)[1]) == len(front), "pareto --all: every design in the table")
    rc, out, err = run(exe, "pareto", par, "--format", "csv")
    recs = list(csv.DictReader(io.StringIO(out)))
    check(len(recs) == len(front) and all(int(r["shown"]) == p["shown"] and int(r["knee"]) == p["knee"]
                                         for r, p in zip(recs, front)),
          "pareto csv: every point with the JSON's shown and knee marks")
    check(len(set(csv.reader(io.StringIO(out)).__next__())) == len(recs[0]) if recs else False,
          "pareto csv: no duplicate column names")

    # ---- the whatif command evaluates the knee; --design N picks another
    line = [l for l in table.splitlines() if " in detail: eqtune whatif " in l]
    check(len(line) == 1 and ("design %d (the knee)" % doc["knee"]) in line[0], "pareto table: the knee's whatif command")
    check(line and doc["whatif"] == line[0].split(" in detail: ", 1)[1], "pareto json: the same whatif command")
    for number in (doc["knee"], 3):
        rc, out, err = run(exe, "pareto", par, "--format", "json", "--design", str(number))
        d2 = json.loads(out) if rc == 0 else {}
        check(rc == 0 and d2.get("chosen") == number and d2.get("knee") == doc["knee"],
              "pareto --design %d: chosen %d, the knee unchanged" % (number, number))
        if rc != 0:
            continue
        args = shlex.split(d2["whatif"])
        check(args[:3] == ["eqtune", "whatif", par], "pareto --design %d: a whatif of the problem (%s)" % (number, args[:3]))
        rc, out, err = run(exe, *args[1:], "--format", "json")
        w = json.loads(out) if rc == 0 else {}
        p = front[number - 1]
        after = w.get("after", {})
        check(rc == 0 and abs(after["peak1"]["value"] - p["peak1"]) <= 1e-12 * p["peak1"]
              and abs(after["peak2"]["value"] - p["peak2"]) <= 1e-12 * p["peak2"],
              "pareto --design %d: its whatif's after peaks are the front's objectives (%s)" % (number, err.strip()))
        with tempfile.TemporaryDirectory() as tmp:
            rep = os.path.join(tmp, "r")
            rc, _, err = run(exe, "pareto", par, "--design", str(number), "--report", rep, "--quiet")
            page = open(os.path.join(rep, "index.html"), encoding="utf-8").read() if rc == 0 else ""
            want = ("the knee of the front, design %d" % number) if number == doc["knee"] else \
                   ("design %d of the front" % number)
            check(want in page, "pareto --design %d --report: after is %r" % (number, want))
            # the equipment table's "after" position of eq3 is the design's
            pos = "%.6g" % p["design"]["eq3.position_m"]
            check(re.search(r"<th>eq3</th>.*?<td class=\"num changed\">%s</td>" % re.escape(pos), page) is not None,
                  "pareto --design %d --report: eq3 after at %s m" % (number, pos))
            rows_html = re.search(r'id="result-front".*?<tbody>(.*?)</tbody>', page, re.S)
            check(rows_html and 2 <= rows_html.group(1).count("<tr>") <= 25,
                  "pareto --report: the front table of index.html has the shown designs only")
    for bad in ("0", "x", "%d" % (len(front) + 1)):
        rc, out, err = run(exe, "pareto", par, "--design", bad)
        check(rc == 2 and "--design" in err and out == "", "pareto --design %s: exit 2, named (%s)" % (bad, err.strip()))
    for opt in (["--all"], ["--design", "2"]):
        rc, out, err = run(exe, "optimize", par, *opt)
        check(rc == 2 and opt[0] in err, "optimize %s: exit 2, does not apply" % opt[0])

    # ---- a peak jump is a discontinuity along the path between the two designs
    rc, out, err = run(exe, "pareto", par, "--format", "json", "--set", "optimize.algorithm.max_evaluations=3000")
    big = json.loads(out)["front"] if rc == 0 else []
    pairs = [(i, k) for i in range(len(big) - 1) for k in ("peak1", "peak2")
             if k in big[i]["peak_jump"] and k in big[i + 1]["peak_jump"]]
    check(pairs, "pareto 3000 evaluations: a peak jump flagged (the front has one)")
    for i, k in pairs[:2]:
        a, b = big[i]["design"], big[i + 1]["design"]
        freqs = []
        for s in range(21):
            t = s / 20
            pos = a[targets[0]] + t * (b[targets[0]] - a[targets[0]])
            fr = a[targets[1]] + t * (b[targets[1]] - a[targets[1]])
            sets = ["--set", "equipment.eq3.position_m=%r" % pos]
            for u in ("eq1", "eq2", "eq3"):
                sets += ["--set", "equipment.%s.frequency_Hz=%r" % (u, fr)]
            rc, out, err = run(exe, "peaks", par, "--format", "json", *sets)
            pk = json.loads(out).get(k) if rc == 0 else None
            freqs.append(pk["frequency_Hz"] if pk else float("nan"))
        steps = [abs(y - x) for x, y in zip(freqs, freqs[1:])]
        total = abs(freqs[-1] - freqs[0])
        check(all(math.isfinite(f) for f in freqs) and max(steps) > 0.5 * total and max(steps) > 0.1,
              "pareto peak jump %d-%d (%s): the frequency jumps in one of 20 steps (%s)" %
              (i + 1, i + 2, k, ", ".join("%.3f" % f for f in freqs)))

    # ---- an impossible problem: exit 3, the reason, no front table, no report
    with tempfile.TemporaryDirectory() as tmp:
        rep = os.path.join(tmp, "r")
        rc, out, err = run(exe, "pareto", par, "--set", "optimize.constraints.min_gap_m=30", "--report", rep, "--quiet")
        check(rc == 3, "pareto impossible: exit 3 (%d)" % rc)
        check("no design satisfies the constraints" in out and "min_gap_m" in out,
              "pareto impossible: the reason printed (%r)" % out)
        check(not any(re.match(r"^\s+#\s", l) for l in out.splitlines()) and "hypervolume" not in out,
              "pareto impossible: no front table, no hypervolume of nothing")
        check(not os.path.exists(rep) and "no report" in err, "pareto impossible: no report written (%s)" % err.strip())
    return finish()


if __name__ == "__main__":
    sys.exit(main())
