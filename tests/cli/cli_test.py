#!/usr/bin/env python3
"""The eqtune command line: every command in every format, --output, --help, --version, and
bad command lines and problem files, each of which must exit 2 with one message on stderr that
names what is wrong, nothing on stdout and no output file.

usage: cli_test.py EQTUNE_BINARY SOURCE_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def run(*args, stdin=None):
    return eqtest.run(EXE, *args, stdin=stdin, timeout=60)


def main():
    global EXE
    EXE, src = sys.argv[1], sys.argv[2]
    paper = os.path.join(src, "problems", "paper.cfg")
    tmp = tempfile.mkdtemp(prefix="eqtune-cli-")

    rc, out, err = run("--version")
    check(rc == 0 and out.startswith("eqtune "), "--version prints the version")
    rc, out, err = run("--help")
    check(rc == 0 and "frf" in out and "modes" in out, "--help lists the commands")
    for cmd in ("frf", "envelope", "peaks", "modes"):
        rc, out, err = run(cmd, "--help")
        check(rc == 0 and out.startswith("usage: eqtune " + cmd) and err == "", "%s --help" % cmd)

    # every command in every format
    extra = {"frf": ["--at", "0,12.5,25", "--freq", "5,7.5,10"], "envelope": ["--freq", "5,7.5,10"],
             "peaks": [], "modes": ["--count", "5"]}
    for cmd, args in extra.items():
        rc, out, err = run(cmd, paper, *args, "--format", "json")
        check(rc == 0 and err == "", "%s json exits 0 quietly (%d: %s)" % (cmd, rc, err))
        try:
            doc = json.loads(out)
        except ValueError:
            doc = None
        check(doc is not None, "%s json parses" % cmd)
        if doc is None:
            continue
        if cmd == "frf":
            check(doc["quantity"] == "displacement" and doc["frequency_Hz"] == [5, 7.5, 10]
                  and [p["x_m"] for p in doc["points"]] == [0, 12.5, 25]
                  and all(len(p[k]) == 3 for p in doc["points"] for k in ("re", "im", "magnitude", "phase_deg")),
                  "frf json has the spec's shape")
        elif cmd == "envelope":
            check(set(doc) == {"frequency_Hz", "value", "position_m"} and len(doc["value"]) == 3,
                  "envelope json has the spec's shape")
        elif cmd == "peaks":
            check(set(doc) == {"peaks", "peak1", "peak2", "envelope_max", "warnings", "scan", "evaluations"}
                  and all(set(p) == {"frequency_Hz", "value", "position_m", "prominence"} for p in doc["peaks"])
                  and doc["peak1"]["frequency_Hz"] < doc["peak2"]["frequency_Hz"],
                  "peaks json has the spec's shape")
        else:
            f = doc["frequencies_Hz"]
            check(len(f) == 5 and f == sorted(f) and abs(f[0] - 0.5767) < 1e-3, "modes json")
        rc, out, err = run(cmd, paper, *args, "--format", "csv")
        lines = out.strip().split("\n")
        check(rc == 0 and len(lines) >= 2 and len({l.count(",") for l in lines}) == 1,
              "%s csv: header and rows with the same number of fields" % cmd)
        rc, out, err = run(cmd, paper, *args)
        check(rc == 0 and out.startswith("#") and len(out.split("\n")) >= 3, "%s table" % cmd)
    # default frf: the band grid at the body centre
    rc, out, err = run("frf", paper, "--format", "json")
    doc = json.loads(out) if rc == 0 else {}
    check(rc == 0 and len(doc["frequency_Hz"]) == 2201 and doc["points"][0]["x_m"] == 12.5,
          "frf defaults: band grid, body centre")
    rc, out, err = run("frf", paper, "--freq", "8", "--components", "--format", "json")
    doc = json.loads(out) if rc == 0 else {}
    check(rc == 0 and len(doc.get("bogies", [])) == 2 and [e["name"] for e in doc.get("equipment", [])] == ["eq1", "eq2", "eq3"],
          "frf --components lists bogies and equipment")
    # peaks --at: the envelope over the given points; over every response point it is the default
    pts = ",".join(repr(k * 0.1) for k in range(250)) + ",25.0"
    rc, out, err = run("peaks", paper, "--format", "json", "--at", pts)
    _, default, _ = run("peaks", paper, "--format", "json")
    check(rc == 0 and out == default, "peaks --at every response point equals the default peaks")
    rc, out, err = run("peaks", paper, "--format", "json", "--at", "12.5")
    one = json.loads(out) if rc == 0 else {}
    env = json.loads(default)
    check(rc == 0 and one["envelope_max"] < env["envelope_max"] and all(p["position_m"] == 12.5 for p in one["peaks"]),
          "peaks --at 12.5: the centre's own peaks, below the envelope's")
    # --set changes the result; stdin works
    _, a, _ = run("peaks", paper, "--format", "json")
    _, b, _ = run("peaks", paper, "--format", "json", "--set", "equipment.eq2.frequency_Hz=10")
    check(a != b, "--set equipment.eq2.frequency_Hz changes the peaks")
    rc, c, _ = run("peaks", "-", "--format", "json", stdin=open(paper).read())
    check(rc == 0 and c == a, "'-' reads the problem from stdin")
    # --output: whole file, same bytes as stdout, nothing on stdout
    outfile = os.path.join(tmp, "peaks.json")
    rc, out, err = run("peaks", paper, "--format", "json", "--output", outfile)
    check(rc == 0 and out == "" and open(outfile).read() == a, "--output writes the document")
    check(sorted(os.listdir(tmp)) == ["peaks.json"], "--output leaves no temporary file")

    # bad command lines and problems: exit 2, a message naming the thing, no stdout, no file
    bad_dir = os.path.join(tmp, "bad")
    os.mkdir(bad_dir)
    def bad_problem(name, text):
        p = os.path.join(bad_dir, name)
        open(p, "w").write(text)
        return p
    good = open(paper).read()
    cases = [
        (["nosuchcommand", paper], "unknown command"),
        (["peaks"], "no problem file"),
        (["peaks", paper, "extra"], "unexpected argument"),
        (["peaks", paper, "--bogus"], "unknown option"),
        (["peaks", paper, "--format", "xml"], "--format"),
        (["peaks", paper, "--count", "1"], "does not apply"),
        (["frf", paper, "--at", "abc"], "--at"),
        (["frf", paper, "--at", "30"], "--at"),
        (["frf", paper, "--at", "1,,2"], "--at"),
        (["frf", paper, "--freq", "-5"], "--freq"),
        (["frf", paper, "--freq", "nan"], "--freq"),
        (["envelope", paper, "--freq", "1e999"], "--freq"),
        (["modes", paper, "--count", "0"], "--count"),
        (["modes", paper, "--count", "2x"], "--count"),
        (["peaks", os.path.join(tmp, "missing.cfg")], "missing.cfg"),
        (["peaks", paper, "--set", "body.mass_kg"], "--set"),
        (["peaks", paper, "--set", "equipment.nosuch.mass_kg=1"], "nosuch"),
        (["peaks", paper, "--set", "body.mass_kg=-1"], "body.mass_kg"),
        (["peaks", paper, "--set", "body.lenght_m=25"], "lenght_m"),
        (["peaks", paper, "--set", "analysis.band_Hz=[25, 3]"], "band_Hz"),
        (["peaks", paper, "--set", "analysis.response_step_m=30"], "response_step_m"),
        (["peaks", paper, "--set", "equipment.eq1.position_m=26"], "equipment.eq1.position_m"),
        (["peaks", paper, "--set", "analysis.quantity=jerk"], "quantity"),
        (["peaks", bad_problem("syntax.cfg", good.replace("body = {", "body = {{"))], "syntax.cfg"),
        (["peaks", bad_problem("negmass.cfg", good.replace("mass_kg = 30000.0", "mass_kg = -30000.0"))], "body.mass_kg"),
        (["peaks", bad_problem("twonames.cfg", good.replace('name = "eq3"', 'name = "eq1"'))], "eq1"),
        (["peaks", bad_problem("nofreq.cfg", good.replace("frequency_Hz = 8.0; damping_ratio = 0.06; },\n  { name = \"eq3\"", "damping_ratio = 0.06; },\n  { name = \"eq3\""))], "frequency_Hz"),
        (["peaks", bad_problem("string.cfg", good.replace("length_m = 25.0", 'length_m = "25"'))], "length_m"),
        (["peaks", bad_problem("empty.cfg", "")], "empty.cfg"),
        (["peaks", bad_problem("binary.cfg", "\x00\x01\x02garbage{{{")], "binary.cfg"),
    ]
    for args, needle in cases:
        outfile = os.path.join(tmp, "out.txt")
        if os.path.exists(outfile):
            os.unlink(outfile)
        rc, out, err = run(*args, "--output", outfile) if len(args) >= 2 and args[0] in ("peaks", "frf", "envelope", "modes") and args[1] != "--help" else run(*args)
        lines = [l for l in err.split("\n") if l]
        check(rc == 2 and out == "" and len(lines) == 1 and needle in err and not os.path.exists(outfile),
              "%s: exit %d, stdout %r, stderr %r (want exit 2, one line with %r, no file)" % (args, rc, out[:60], err, needle))
    rc, out, err = run("peaks", paper, "--format")
    check(rc == 2 and out == "" and "needs a value" in err, "an option without its value: %r" % err)
    # ---- optimize, tune, pareto, whatif (small budgets: the search is tested elsewhere) ----
    layout = os.path.join(src, "problems", "paper-layout.cfg")
    small = ["--set", "optimize.algorithm.max_evaluations=120"]
    rc, out1, err = run("optimize", layout, "--format", "json", *small)
    doc = json.loads(out1) if rc == 0 else {}
    check(rc == 0 and {"objective", "value", "design", "envelope_max", "peak1", "peak2", "feasible",
                       "evaluations"} <= set(doc), "optimize json has the spec's keys (%d: %s)" % (rc, err))
    check(doc.get("feasible") is True and list(doc.get("design", {})) == ["eq1.position_m", "eq3.position_m"]
          and doc.get("evaluations", 999) <= 120, "optimize: feasible, design keyed by target, within budget")
    check(all(c["satisfied"] for c in doc.get("constraints", [])), "optimize: every constraint satisfied")
    rc, out2, _ = run("optimize", layout, "--format", "json", *small)
    check(rc == 0 and out1 == out2, "optimize: the same file gives the same JSON byte for byte")
    rc, out, err = run("optimize", layout, "--format", "json", *small, "--set", "optimize.constraints.min_gap_m=30")
    doc = json.loads(out) if out else {}
    check(rc == 3 and doc.get("feasible") is False and "min_gap_m" in err and doc.get("conflicts"),
          "infeasible: exit 3, JSON with feasible false, the conflict named (%d: %s)" % (rc, err))
    rc, out, err = run("optimize", layout, *small)
    check(rc == 0 and "constraints (slack >= 0 is satisfied)" in out and "before" in out and "after" in out,
          "optimize table shows the design, the peaks before and after and the slacks")
    rep = os.path.join(tmp, "report")
    rc, out, err = run("optimize", layout, "--quiet", "--report", rep, *small)
    check(rc == 0 and sorted(os.listdir(rep)) == ["envelope.csv", "envelope.svg", "index.html", "layout.svg",
                                                  "result.json"],
          "--report writes the report files: %s" % (os.listdir(rep) if os.path.isdir(rep) else None))
    rc, out, err = run("optimize", paper)
    check(rc == 2 and "optimize" in err and out == "", "optimize without an optimize section: exit 2 (%r)" % err)
    rc, out, err = run("optimize", layout, "--set", "optimize.algorithm.global=GN_NOPE")
    check(rc == 2 and "GN_NOPE" in err and out == "", "unknown algorithm: exit 2 (%r)" % err)
    rc, out, err = run("optimize", layout, "--set", "optimize.algorithm.global=LD_MMA", *small)
    check(rc == 2 and "gradient" in err and out == "", "gradient-based algorithm refused: exit 2 (%r)" % err)
    tune = os.path.join(src, "problems", "paper-tune.cfg")
    rc, out, err = run("tune", tune, "--format", "json", "--set", "optimize.algorithm.max_evaluations=80")
    doc = json.loads(out) if rc == 0 else {}
    r = doc.get("ranges", {}).get("*.frequency_Hz", {})
    check(rc == 0 and r and r["low"] <= r["recommended"] <= r["high"] and r["high"] > r["low"],
          "tune: recommended frequency inside its 5 %% range (%s)" % r)
    rc, out, err = run("whatif", layout, "--format", "json", "--set", "equipment.eq1.position_m=17")
    doc = json.loads(out) if rc == 0 else {}
    check(rc == 0 and {"before", "after", "difference"} <= set(doc)
          and abs(doc["difference"]["envelope_max"] - (doc["after"]["envelope_max"] - doc["before"]["envelope_max"])) < 1e-12,
          "whatif: before, after and their difference")
    rc, out, err = run("whatif", layout)
    check(rc == 2 and "--set" in err and out == "", "whatif without --set: exit 2")
    # ---- mode labels name the units with >= 25 % of the mode's energy ----
    rc, out, err = run("modes", paper, "--format", "json")
    modes = json.loads(out)["modes"] if rc == 0 else []
    check(len(modes) == 10 and [m["units"] for m in modes[4:7]] == [["eq2"], ["eq1", "eq3"], ["eq1", "eq3"]]
          and [m["label"] for m in modes[4:8]] == ["eq2", "eq1+eq3", "eq1+eq3", "body_bending 1"]
          and all(m["units"] == [] for m in modes[:4] + modes[7:]),
          "modes json: units and label of paper.cfg's modes (%s)" % [m.get("label") for m in modes])
    check(all(m["unit"] == "eq1" for m in modes[5:7]), "modes json: unit is still the largest unit's")
    rc, out, err = run("modes", paper)
    rows = [l.split() for l in out.splitlines() if l.strip()[:1].isdigit()]
    check(rc == 0 and [r[4] for r in rows[4:7]] == ["eq2", "eq1+eq3", "eq1+eq3"],
          "modes table: the unit column names eq1+eq3 for modes 6-7")
    # ---- mounts stated by stiffness: the mass what-if keeps k, the tables show f and k ----
    k2 = 5000.0 * (2 * math.pi * 8.0) ** 2
    by_k = ["--set", "equipment.eq2.stiffness_N_m=%r" % k2]
    rc, out, err = run("whatif", paper, "--format", "json", *by_k, "--set", "equipment.eq2.mass_kg=6000")
    doc = json.loads(out) if rc == 0 else {}
    m2 = [m for m in doc.get("mounts", []) if m["unit"] == "eq2"]
    ok = rc == 0 and len(m2) == 1 and len(doc["mounts"]) == 3
    if ok:
        b, a = m2[0]["before"], m2[0]["after"]
        ok = (b["stated"] == "frequency_Hz" and a["stated"] == "stiffness_N_m" and a["stiffness_N_m"] == k2
              and abs(a["frequency_Hz"] - 8.0 * math.sqrt(5000.0 / 6000.0)) < 1e-12
              and abs(b["stiffness_N_m"] - k2) < 1e-6 * k2)
    check(ok, "whatif: a k-stated unit made heavier keeps k, its f falls as 1/sqrt(m) (%d: %s %s)" % (rc, err, m2))
    # the same vehicle stated by the frequency of the heavier unit gives the same response
    f6 = math.sqrt(k2 / 6000.0) / (2 * math.pi)
    rc2, out2, _ = run("peaks", paper, "--format", "json", "--set", "equipment.eq2.mass_kg=6000",
                       "--set", "equipment.eq2.frequency_Hz=%r" % f6)
    twin = json.loads(out2) if rc2 == 0 else {}
    check(ok and rc2 == 0 and abs(doc["after"]["envelope_max"] - twin["envelope_max"]) <= 1e-9 * twin["envelope_max"],
          "whatif after (k stated) = peaks of its frequency-stated twin (%s vs %s)"
          % (doc.get("after", {}).get("envelope_max"), twin.get("envelope_max")))
    rc, out, err = run("whatif", paper, "--format", "json", "--set", "equipment.eq2.mass_kg=6000")
    doc = json.loads(out) if rc == 0 else {}
    m2 = [m for m in doc.get("mounts", []) if m["unit"] == "eq2"]
    check(rc == 0 and len(m2) == 1 and m2[0]["after"]["frequency_Hz"] == 8.0
          and abs(m2[0]["after"]["stiffness_N_m"] - 1.2 * m2[0]["before"]["stiffness_N_m"]) < 1e-6 * k2,
          "whatif: an f-stated unit made heavier keeps f, its k grows as m (%s)" % m2)
    rc, out, err = run("whatif", paper, *by_k, "--set", "equipment.eq2.mass_kg=6000")
    rows = [l.split() for l in out.splitlines() if l.startswith(("eq1 ", "eq2 ", "eq3 "))]
    check(rc == 0 and "k before [N/m]" in out and "f after [Hz]" in out and len(rows) == 3
          and "stiffness_N_m" in out.split("eq2", 1)[1].splitlines()[0],
          "whatif table: f and k before and after for every elastic unit, the stated one named")
    rc, out, err = run("tune", tune, "--set", "optimize.algorithm.max_evaluations=80")
    mounts = out.split("mount (elastic units)", 1)[1].splitlines()[1:] if "mount (elastic units)" in out else []
    check(rc == 0 and "k tuned [N/m]" in out and "f as given [Hz]" in out
          and sum(l.startswith(("eq1 ", "eq2 ", "eq3 ")) for l in mounts) == 3,
          "tune table: f and k as given and tuned for every elastic unit")
    var = 'optimize.variables=( { target = "eq2.stiffness_N_m"; min = 5.0e6; max = 2.0e7; } )'
    rc, out, err = run("optimize", layout, "--format", "json", "--set", var, *small)
    doc = json.loads(out) if rc == 0 else {}
    k = doc.get("design", {}).get("eq2.stiffness_N_m", 0.0)
    m2 = [m["after"] for m in doc.get("mounts", []) if m["unit"] == "eq2"]
    check(rc == 0 and 5.0e6 <= k <= 2.0e7 and m2 and m2[0]["stated"] == "stiffness_N_m"
          and m2[0]["stiffness_N_m"] == k and abs(m2[0]["frequency_Hz"] - math.sqrt(k / 5000.0) / (2 * math.pi)) < 1e-12,
          "optimize over eq2.stiffness_N_m: the best design states that k (%d: %s)" % (rc, err))
    rc, out, err = run("sweep", paper, "--format", "json", "--vary", "eq2.stiffness_N_m=%r" % k2)
    row = (json.loads(out).get("rows") or [{}])[0] if rc == 0 else {}
    rc2, out2, _ = run("peaks", paper, "--format", "json")
    base = json.loads(out2) if rc2 == 0 else {}
    check(rc == 0 and rc2 == 0 and abs(row.get("envelope_max", 0) - base["envelope_max"]) <= 1e-9 * base["envelope_max"],
          "sweep over eq2.stiffness_N_m at m (2 pi 8 Hz)^2 = the 8 Hz vehicle (%s)" % row.get("envelope_max"))
    rc, out, err = run("sweep", paper, "--vary", "eq2.frequency_Hz=7,8", "--vary", "eq2.stiffness_N_m=1e7")
    check(rc == 2 and out == "" and "eq2" in err, "sweep: frequency_Hz and stiffness_N_m of one unit refused (%r)" % err)
    rep = os.path.join(tmp, "report-k")
    rc, out, err = run("whatif", layout, "--quiet", "--report", rep, "--set", "equipment.eq2.stiffness_N_m=1e7")
    svg = open(os.path.join(rep, "layout.svg")).read() if rc == 0 else ""
    f7 = "elastic, %.4g Hz" % (math.sqrt(1e7 / 5000.0) / (2 * math.pi))
    check(rc == 0 and f7 in svg and "elastic, 0 Hz" not in svg,
          "--report of a k-stated unit shows its frequency (%s)" % f7)
    rc, out, err = run("peaks", paper, "--set", "equipment.eq2.stiffness_N_m=-1")
    check(rc == 2 and out == "" and "equipment.eq2.stiffness_N_m" in err and "> 0" in err,
          "a negative stiffness: exit 2 naming the key (%r)" % err)
    par = os.path.join(src, "problems", "paper-pareto.cfg")
    pset = ["--set", "optimize.pareto.points=4", "--set", "optimize.algorithm.max_evaluations=60"]
    rc, out, err = run("pareto", par, "--format", "json", *pset)
    doc = json.loads(out) if rc == 0 else {}
    front = doc.get("front", [])
    nondominated = all(not (b["peak1"] <= a["peak1"] and b["peak2"] <= a["peak2"] and (b["peak1"] < a["peak1"] or b["peak2"] < a["peak2"]))
                       for a in front for b in front)
    check(rc == 0 and len(front) >= 2 and nondominated and doc["hypervolume"] > 0 and len(doc["reference_point"]) == 2,
          "pareto: a non-dominated front with its hypervolume (%d: %s)" % (rc, err))
    # the front's peak1 extreme (a fifth of one budget of 300 for the whole front) reaches the
    # single-objective optimum of a search of 300 evaluations
    rc, out, err = run("pareto", par, "--format", "json", "--set", "optimize.algorithm.max_evaluations=300")
    front300 = json.loads(out).get("front", []) if rc == 0 else []
    rc, out, err = run("optimize", par, "--format", "json", "--set", "optimize.objective=peak1", "--set", "optimize.algorithm.max_evaluations=300")
    single = json.loads(out) if rc == 0 else {}
    check(front300 and single and min(p["peak1"] for p in front300) <= single["peak1"]["value"] * (1 + 1e-6),
          "pareto: the peak1 extreme reaches the single-objective optimum (one budget for the whole front)")

    # same seed, same bytes for any --threads: the front search, and the whole auto
    # search on metro-6var at its 3000 evaluations (every stage runs: race, hops, mount
    # permutations, late refinement)
    metro = os.path.join(src, "problems", "metro-6var.cfg")
    for name, args in (("pareto", ["pareto", par, "--set", "optimize.algorithm.max_evaluations=300"]),
                       ("optimize", ["optimize", metro])):
        outs = [run(*args, "--format", "json", "--threads", th) for th in ("1", "2", "3")]
        check(all(o[0] == 0 for o in outs) and outs[0][1] and outs[0][1] == outs[1][1] == outs[2][1],
              "%s: --threads 1, 2, 3 print the same bytes" % name)

    # libconfig's own test inputs: none is an eqtune problem
    lt = os.path.join(src, "tests", "data", "libconfig-testdata")
    if os.path.isdir(lt):
        for name in sorted(os.listdir(lt)):
            rc, out, err = run("peaks", os.path.join(lt, name))
            check(rc == 2 and out == "" and name in err and err.count("\n") == 1,
                  "libconfig test input %s refused cleanly (%d: %r)" % (name, rc, err))
    return finish()


if __name__ == "__main__":
    sys.exit(main())
