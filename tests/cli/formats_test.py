#!/usr/bin/env python3
"""Every command's CSV and JSON read back with standard parsers (Python csv, json), for design
targets that hold commas and blanks ("eq1, eq3.mass_kg"): every CSV record has as many fields as
the header, the target appears whole as one header field / one JSON key, and the JSON parses.

usage: formats_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import csv
import io
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


TARGET = "eq1, eq3.mass_kg"     # a comma list with a blank after the comma
TARGET2 = " * .frequency_Hz"    # blanks around the star and the parameter

PROBLEM = """%s
analysis = { band_Hz = [4.0, 16.0]; step_Hz = 0.05; response_step_m = 0.5; };
optimize = {
  objective = "weighted";
  variables = (
    { target = "%s"; min = 600.0; max = 1600.0; },
    { target = "%s"; min = 6.0; max = 12.0; }
  );
  constraints = { min_gap_m = 0.5; };
  algorithm = { max_evaluations = 40; seed = 3; };
  pareto = { points = 3; };
};
"""


def run(exe, *args):
    return eqtest.run(exe, *args, "--quiet", timeout=300)


def check_csv(name, text, want_header=None):
    rows = list(csv.reader(io.StringIO(text)))
    check(len(rows) >= 2, "%s: csv has a header and records (%d rows)" % (name, len(rows)))
    if not rows:
        return rows
    width = len(rows[0])
    bad = [r for r in rows if len(r) != width]
    check(not bad, "%s: every csv record has the header's %d fields (bad: %s)" % (name, width, bad[:2]))
    if want_header:
        check(want_header in rows[0] or any(want_header in r for r in rows),
              "%s: %r read back whole from the csv (%s)" % (name, want_header, rows[0]))
    return rows


def check_json(name, text):
    try:
        doc = json.loads(text)
        check(True, "%s: json parses" % name)
        return doc
    except ValueError as e:
        check(False, "%s: json parses (%s): %s" % (name, e, text[:200]))
        return None


def main():
    exe, src = sys.argv[1], sys.argv[2]
    paper = os.path.abspath(os.path.join(src, "problems", "paper.cfg"))
    with tempfile.TemporaryDirectory() as d:
        cfg = os.path.join(d, "p.cfg")
        vehicle = open(paper).read()
        vehicle = vehicle[:vehicle.index("analysis = {")]  # the paper vehicle, our own analysis
        open(cfg, "w").write(PROBLEM % (vehicle, TARGET, TARGET2))
        plain = [("frf", ["--freq", "5,8"]), ("envelope", []), ("peaks", []), ("modes", ["--count", "4"])]
        for cmd, extra in plain:
            rc, out, err = run(exe, cmd, cfg, "--format", "csv", *extra)
            check(rc == 0, "%s csv: exit 0 (%s)" % (cmd, err.strip()))
            check_csv(cmd, out)
            rc, out, err = run(exe, cmd, cfg, "--format", "json", *extra)
            check(rc == 0, "%s json: exit 0 (%s)" % (cmd, err.strip()))
            check_json(cmd, out)
        # the optimisation commands: the targets are CSV fields and JSON keys
        for cmd, extra in [("optimize", []), ("tune", []), ("pareto", []),
                           ("whatif", ["--set", "equipment.eq2.mass_kg=5500"])]:
            rc, out, err = run(exe, cmd, cfg, "--format", "csv", *extra)
            check(rc == 0, "%s csv: exit 0 (%s)" % (cmd, err.strip()))
            rows = check_csv(cmd, out, TARGET if cmd in ("optimize", "pareto") else None)
            rc, out, err = run(exe, cmd, cfg, "--format", "json", *extra)
            check(rc == 0, "%s json: exit 0 (%s)" % (cmd, err.strip()))
            doc = check_json(cmd, out)
            if doc is None:
                continue
            if cmd == "optimize":
                check(set(doc["design"]) == {TARGET, TARGET2},
                      "optimize json: design keys are the targets as written (%s)" % list(doc["design"]))
                check(sum(1 for r in rows if r[:2] == ["best", TARGET]) == 1,
                      "optimize csv: one best row for %r" % TARGET)
            if cmd == "tune":
                check(list(doc["ranges"] or {}) == [TARGET2],
                      "tune json: the frequency target as written (%s)" % doc.get("ranges"))
            if cmd == "pareto":
                check(all(set(p["design"]) == {TARGET, TARGET2} for p in doc["front"]) and doc["front"],
                      "pareto json: front designs keyed by the targets")
                check(TARGET in rows[0] and TARGET2 in rows[0], "pareto csv: the targets are header fields (%s)" % rows[0])
        # comfort: the spec's JSON and a CSV row per speed and point
        comfort = os.path.abspath(os.path.join(src, "problems", "paper-comfort.cfg"))
        for fmt in ("csv", "json"):
            rc, out, err = run(exe, "comfort", comfort, "--format", fmt, "--speeds", "250,300",
                               "--set", 'comfort.points="analysis"', "--set", "analysis.response_step_m=2.5")
            check(rc == 0, "comfort %s: exit 0 (%s)" % (fmt, err.strip()))
            if fmt == "csv":
                rows = check_csv("comfort", out)
                check(len(rows) == 1 + 2 * 11, "comfort csv: a record per speed and point (%d)" % len(rows))
            else:
                doc = check_json("comfort", out)
                check(doc is not None and [r["speed_kmh"] for r in doc["results"]] == [250, 300],
                      "comfort json: one result per speed, in order")
        # comfort --report DIR: the documents and an SVG per index along the body and the spectrum
        rep = os.path.join(d, "comfort-report")
        rc, out, err = run(exe, "comfort", comfort, "--report", rep, "--set", "analysis.response_step_m=2.5")
        want = {"comfort.json", "comfort.csv", "a_rms_m_s2.svg", "wb_rms_m_s2.svg", "wk_rms_m_s2.svg",
                "sperling_wz.svg", "spectrum.svg"}
        check(rc == 0 and os.path.isdir(rep) and set(os.listdir(rep)) == want,
              "comfort --report: the documents and plots (%s)" % (sorted(os.listdir(rep)) if os.path.isdir(rep) else err))
        if os.path.isdir(rep):
            import xml.dom.minidom
            for name in sorted(want):
                if name.endswith(".svg"):
                    try:
                        svg = xml.dom.minidom.parse(os.path.join(rep, name))
                        check(len(svg.getElementsByTagName("polyline")) >= 1, "comfort --report %s: a curve" % name)
                    except Exception as e:  # noqa: BLE001 - any parse error is a failure
                        check(False, "comfort --report %s parses (%s)" % (name, e))
            check_json("comfort --report comfort.json", open(os.path.join(rep, "comfort.json")).read())
        # sweep: a varied target with a comma and blanks
        for fmt in ("csv", "json"):
            rc, out, err = run(exe, "sweep", cfg, "--format", fmt, "--vary", TARGET + "=800,1200",
                               "--vary", TARGET2 + "=7,9")
            check(rc == 0, "sweep %s: exit 0 (%s)" % (fmt, err.strip()))
            if fmt == "csv":
                rows = check_csv("sweep", out)
                check(rows and rows[0][:2] == [TARGET, TARGET2] and len(rows) == 5,
                      "sweep csv: the two targets head their columns, 4 records (%s)" % (rows[:1],))
            else:
                doc = check_json("sweep", out)
                check(doc is not None and doc["variables"] == [TARGET, TARGET2] and len(doc["rows"]) == 4,
                      "sweep json: variables as written, 4 rows")
    return finish()


if __name__ == "__main__":
    sys.exit(main())
