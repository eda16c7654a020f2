#!/usr/bin/env python3
"""What tune and optimize recommend, and what it means, checked against brute force:

- the objective peak_max and the band-edge rule (docs/model.md, "Objectives and the band
  edge"): problems/trailer-300kmh.cfg tunes, with its shipped objective, to the optimum of the
  4-25 Hz band, and the recommendation does not move when the band's lower edge moves 3 -> 4 Hz;
  envelope_max set by the 3 Hz edge is warned about by every command that computes it, with a
  remedy that works when applied, and the result says it is not a recommendation; never for a
  comfort objective;
- tune --tolerance PCT: the range's ends are where the objective (for Sperling's Wz: the
  weighted acceleration, Wz^(1/0.3)) crosses the threshold, by sweeps just inside and outside;
  ends and optima at a variable's bound are marked;
- the one-variable search of the auto strategy: at most 200 evaluations, and the optimum of
  DIRECT-L (the shipped algorithm of these files) and of a fine sweep around it, to 1e-4 of the
  range, on problems/paper-tune.cfg and paper-comfort-tune.cfg;
- the work estimate of a one-variable search counts the evaluations it takes, not the budget.

usage: recommendation_test.py EQTUNE_BINARY SOURCE_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import finish  # noqa: E402


def check(cond, what):
    return eqtest.check(cond, what, verbose=True)


def run(*args, timeout=300):
    return eqtest.run(EXE, *args, timeout=timeout)


def tune(problem, *sets, extra=()):
    args = ["tune", problem, "--format", "json", "--quiet", *extra]
    for s in sets:
        args += ["--set", s]
    rc, out, err = run(*args)
    if rc != 0:
        print(err)
        return None, err
    return json.loads(out), err


def sweep(problem, target, values, *sets):
    args = ["sweep", problem, "--vary", "%s=%s" % (target, ",".join(repr(v) for v in values)),
            "--format", "json", "--quiet"]
    for s in sets:
        args += ["--set", s]
    rc, out, err = run(*args)
    assert rc == 0, err
    return [(r["values"][0], r["objective"], r) for r in json.loads(out)["rows"]]


def only(d):
    (target, r), = d["ranges"].items()
    return target, r


def main():
    global EXE
    EXE, src = sys.argv[1], sys.argv[2]
    P = lambda name: os.path.join(src, "problems", name)
    trailer = P("trailer-300kmh.cfg")
    tmp = tempfile.mkdtemp(prefix="eqtune-recommendation-")

    # ---- trailer-300kmh: the shipped objective is immune to the band edge ----
    d3, err3 = tune(trailer)
    d4, _ = tune(trailer, "analysis.band_Hz=[4,25]")
    e4, _ = tune(trailer, "analysis.band_Hz=[4,25]", "optimize.objective=envelope_max")
    x3, x4, xe4 = only(d3)[1]["recommended"], only(d4)[1]["recommended"], only(e4)[1]["recommended"]
    check(d3["objective"] == "peak_max", "trailer-300kmh ships with peak_max (%s)" % d3["objective"])
    check(abs(x3 - x4) / x4 < 0.005, "the recommendation moves < 0.5 %% when the band starts at 4 Hz "
          "instead of 3 (%.6g, %.6g Hz)" % (x3, x4))
    check(abs(x3 - xe4) / xe4 < 0.005, "within 0.5 %% of envelope_max's optimum over 4-25 Hz "
          "(%.6g, %.6g Hz)" % (x3, xe4))
    check(d3["recommendation"] and d3["band_edge"] is None, "peak_max's optimum is a recommendation")
    # the 4-25 Hz optimum by brute force: a sweep every 0.1 Hz over the variable's range
    rows = sweep(trailer, "transformer.frequency_Hz", [4 + 0.1 * k for k in range(161)],
                 "analysis.band_Hz=[4,25]", "optimize.objective=envelope_max")
    xb, fb, _ = min(rows, key=lambda r: r[1])
    check(abs(xb - xe4) <= 0.1 and e4["value"] <= fb * (1 + 1e-9),
          "the 4-25 Hz optimum is the sweep's (%.4g Hz %.6g; tune %.6g Hz %.6g)" % (xb, fb, xe4, e4["value"]))

    # ---- the band-edge rule: envelope_max at 3 Hz, warned with a remedy that works ----
    de, erre = tune(trailer, "optimize.objective=envelope_max")
    warned = [l for l in erre.splitlines() if "lies at the band edge 3 Hz" in l]
    check(len(warned) == 1, "tune warns once about the band edge (%d lines)" % len(warned))
    check(de["recommendation"] is False and "band edge" in (de["band_edge"] or ""),
          "an optimum set by the band edge is not a recommendation (JSON)")
    rc, table, _ = run("tune", trailer, "--quiet", "--set", "optimize.objective=envelope_max")
    check("NOT A RECOMMENDATION" in table, "... and the table says so")
    remedies = re.findall(r"--set (\S+?=(?:\[[^\]]*\]|[^\s,;()]+))", warned[0] if warned else "")
    check(len(remedies) == 2 and remedies[0] == "optimize.objective=peak_max"
          and remedies[1].startswith("analysis.band_Hz=["), "the remedies are spelled out (%s)" % remedies)
    for remedy in remedies:
        dr, errr = tune(trailer, "optimize.objective=envelope_max", remedy)
        xr = only(dr)[1]["recommended"] if dr else float("nan")
        applies = [l for l in errr.splitlines() if "band edge" in l and "hardly depends" in l]
        check(dr is not None and not applies and dr["recommendation"] and abs(xr - xe4) / xe4 < 0.005,
              "the remedy --set %s works: a recommendation at %.6g Hz, no band-edge warning that "
              "applies" % (remedy, xr))
    band = [r for r in remedies if r.startswith("analysis.band_Hz")]
    if band:
        low = float(band[0].split("[")[1].split(",")[0])
        check(0.688 < low < 6.16, "the remedy's band starts above the rigid-body modes, below the "
              "first bogie mode (%g Hz)" % low)
        rc, out, err = run("peaks", trailer, "--set", band[0], "--format", "json")
        check(rc == 0 and not json.loads(out)["warnings"], "peaks with the remedy's band: no warning")
    for cmd in (["peaks", trailer, "--set", "optimize.objective=envelope_max", "--set",
                 "equipment.transformer.frequency_Hz=4.85"], ["whatif", trailer, "--set", "equipment.transformer.frequency_Hz=6",
                                     "--set", "optimize.objective=envelope_max"]):
        rc, out, err = run(*cmd, "--format", "json")
        w = [l for l in err.splitlines() if "band edge" in l and "optimize.objective=peak_max" in l]
        check(rc == 0 and len(w) == 1 and any("band edge" in x for x in json.loads(out)["warnings"]),
              "%s warns once, with the remedy, on stderr and in JSON" % cmd[0])
    rows_out = run("sweep", trailer, "--vary", "transformer.frequency_Hz=4,8", "--quiet",
                   "--set", "optimize.objective=envelope_max")
    check(rows_out[0] == 0 and len([l for l in rows_out[2].splitlines() if "band edge" in l]) == 1,
          "sweep warns once for the grid")
    # never for a comfort objective: the same vehicle with a track and sperling_max
    text = open(trailer).read()
    text = text[:text.index("optimize = {")] + (
        'track = { spectrum = "german_low"; };\n'
        'comfort = { band_Hz = [0.5, 40.0]; speeds_kmh = [300.0]; };\n'
        'optimize = { objective = "sperling_max";\n'
        '  variables = ( { target = "transformer.frequency_Hz"; min = 4.0; max = 20.0; } ); };\n')
    comfort = os.path.join(tmp, "trailer-comfort.cfg")
    open(comfort, "w").write(text.replace("response_step_m = 0.1", "response_step_m = 0.5"))
    dc, errc = tune(comfort)
    check(dc is not None and "band edge" not in errc and dc["band_edge"] is None and dc["recommendation"],
          "no band-edge warning for a comfort objective")
    xc = only(dc)[1]["recommended"] if dc else 4.85
    rc, out, err = run("peaks", comfort, "--set", "optimize.objective=envelope_max", "--set",
                       "equipment.transformer.frequency_Hz=%r" % xc)
    check(rc == 0 and "band edge" in err, "... although at its optimum (%.4g Hz) envelope_max is at the "
          "band edge" % xc)
    rc, out, err = run("whatif", comfort, "--set", "equipment.transformer.frequency_Hz=6")
    check(rc == 0 and "band edge" not in err, "... nor in whatif")

    # ---- --tolerance, the range on the acceleration, bounds ----
    paper_tune = P("paper-tune.cfg")
    t5, _ = tune(paper_tune)
    t10, _ = tune(paper_tune, extra=["--tolerance", "10"])
    r5, r10 = only(t5)[1], only(t10)[1]
    check(t10["tolerance"] == 0.1 and r10["low"] < r5["low"] and r10["high"] > r5["high"],
          "--tolerance 10 widens the range (%.4g-%.4g vs %.4g-%.4g)" % (r10["low"], r10["high"], r5["low"], r5["high"]))
    eps = 0.003 * 10.0  # beyond the scan's 1e-3 of the range
    for d, r, name in ((t10, r10, "paper-tune 10 %"),):
        rows = sweep(paper_tune, "*.frequency_Hz", [r["low"], r["high"], r["low"] - eps, r["high"] + eps])
        f = [row[1] for row in rows]
        thr = 1.1 * d["value"]
        check(f[0] <= thr and f[1] <= thr and f[2] > thr and f[3] > thr,
              "%s: the ends are where the objective crosses %.6g (%s)" % (name, thr, f))
    ct = P("paper-comfort-tune.cfg")
    c5, _ = tune(ct)
    target, rc5 = only(c5)
    thr = c5["value"] * 1.05 ** 0.3
    check(c5["tolerance_on"] == "acceleration" and abs(c5["threshold"] - thr) <= 1e-12 * thr,
          "Sperling: the threshold is 5 %% in acceleration, Wz * 1.05^0.3 (%.6g)" % c5["threshold"])
    rows = sweep(ct, target, [rc5["low"], rc5["high"], rc5["low"] - eps, rc5["high"] + eps])
    f = [row[1] for row in rows]
    check(f[0] <= thr and f[1] <= thr and (f[2] > thr or rc5["low_at_bound"]) and f[3] > thr,
          "Sperling: the ends are where Wz crosses it (%s)" % f)
    rc, table, _ = run("tune", ct, "--quiet")
    check("in the weighted acceleration" in table and "acceleration^0.3" in table,
          "the table says the range is on the acceleration")
    c20, _ = tune(ct, extra=["--tolerance", "20"])
    r20 = only(c20)[1]
    rows = sweep(ct, target, [4.0])
    check(r20["low"] == 4 and r20["low_at_bound"] and rows[0][1] <= c20["threshold"]
          and any("low end is at the lower bound 4 Hz: widen the range" in n for n in c20["notes"]),
          "a range end at the bound is marked (Wz(4 Hz) %.6g <= %.6g)" % (rows[0][1], c20["threshold"]))
    narrow = os.path.join(tmp, "trailer-narrow.cfg")
    open(narrow, "w").write(open(trailer).read().replace("min = 4.0; max = 20.0;", "min = 8.5; max = 20.0;"))
    dn, _ = tune(narrow)
    rn = only(dn)[1]
    rows = sweep(narrow, "transformer.frequency_Hz", [8.5, 8.6, 9.0])
    check(rn["recommended"] == 8.5 and rn["recommended_at_bound"] == "lower"
          and rows[0][1] < rows[1][1] < rows[2][1]
          and any("optimum is at the lower bound 8.5 Hz: widen the range" in n for n in dn["notes"]),
          "an optimum at the bound is marked (%s)" % dn["notes"])
    # ---- objectives that hardly depend on the variables: the 400 kg battery ----
    battery = os.path.join(tmp, "trailer-battery.cfg")
    open(battery, "w").write(open(trailer).read().replace('target = "transformer.frequency_Hz"',
                                                          'target = "battery.frequency_Hz"'))
    db, _ = tune(battery)
    rows = sweep(battery, "battery.frequency_Hz", [4 + 0.5 * k for k in range(33)])
    worst = max(r[1] for r in rows)
    check(db is not None and db["ranges"]["battery.frequency_Hz"]["low_at_bound"]
          and db["ranges"]["battery.frequency_Hz"]["high_at_bound"] and worst <= db["threshold"]
          and any("within 5 % over the whole range 4-20 Hz: it hardly depends" in n for n in db["notes"]),
          "a range over the whole variable range says the objective hardly depends on it (sweep: "
          "worst %.6g <= %.6g)" % (worst, db["threshold"] if db else float("nan")))
    battpos = os.path.join(tmp, "trailer-battery-position.cfg")
    open(battpos, "w").write(open(trailer).read().replace(
        'target = "transformer.frequency_Hz"; min = 4.0; max = 20.0;',
        'target = "battery.position_m"; min = 17.0; max = 20.0;'))
    rc, out, err = run("optimize", battpos, "--format", "json", "--quiet")
    do = json.loads(out)
    alts = [a["design"]["battery.position_m"] for a in do["alternatives"]]
    rows = sweep(battpos, "battery.position_m", alts)
    spread = max(r[1] for r in rows) / do["value"] - 1
    check(rc == 0 and do["flat"] and len(alts) >= 2 and spread <= 0.01,
          "optimize: alternatives within 1 %% of the best are called flat (re-evaluated: %.3g %%)" % (100 * spread))
    rc, table, _ = run("optimize", battpos, "--quiet")
    check("the objective hardly depends on the variables there" in table, "... in the table too")

    rc, out, err = run("tune", trailer, "--tolerance", "0")
    check(rc == 2 and "--tolerance" in err and out == "", "--tolerance 0 is refused (exit 2)")
    rc, out, err = run("peaks", trailer, "--tolerance", "5")
    check(rc == 2 and "--tolerance" in err, "--tolerance is tune's only")

    # ---- the one-variable search: <= 200 evaluations, today's optimum to 1e-4 of the range ----
    for name in ("paper-tune.cfg", "paper-comfort-tune.cfg"):
        named, _ = tune(P(name))  # the shipped GN_DIRECT_L + local polish
        auto, _ = tune(P(name), "optimize.algorithm.global=auto", "optimize.algorithm.local=auto",
                       "optimize.algorithm.max_evaluations=3000")
        (tgt, ra), (_, rn_) = only(auto), only(named)
        xa, xn = ra["recommended"], rn_["recommended"]
        check(auto["evaluations"] <= 200, "%s: the 1-D auto search takes %d <= 200 evaluations"
              % (name, auto["evaluations"]))
        check(abs(xa - xn) <= 1e-4 * 10.0, "%s: the same optimum as DIRECT-L to 1e-4 of the range "
              "(%.7g, %.7g Hz)" % (name, xa, xn))
        fine = sweep(P(name), tgt, [xa + 0.0002 * k for k in range(-15, 16)])
        xf = min(fine, key=lambda r: r[1])[0]
        check(abs(xf - xa) <= 1e-3, "%s: a sweep every 2e-5 of the range around it has its minimum "
              "within 1e-4 of the range (%.7g)" % (name, xf))
        coarse = sweep(P(name), tgt, [4 + 0.25 * k for k in range(41)])
        check(min(r[1] for r in coarse) >= auto["value"] * (1 - 1e-9), "%s: no better basin on a "
              "0.25 Hz sweep" % name)

    # ---- the work estimate of a one-variable search counts what it takes, not the budget ----
    # (the refusal at a tiny --max-work states the estimate: "found work of about N s on one core
    # (E evaluations of ..."); a large budget must not inflate it, and the default limit takes it
    big = ["tune", ct, "--set", "optimize.algorithm.global=auto", "--set", "optimize.algorithm.max_evaluations=100000"]
    rc, out, err = run(*big, "--max-work", "0.001")
    single = re.search(r"analysis.step_Hz, analysis.response_step_m: found work of about ([0-9.e+-]+) s", err)
    if single:  # a slow build (the sanitizers): one evaluation alone is over 1 ms; just above it
        rc, out, err = run(*big, "--max-work", repr(3.0 * float(single.group(1))))
    m = re.search(r"found work of about ([0-9.e+-]+) s on one core \(([0-9.e+]+) evaluations", err)
    check(rc == 2 and m is not None and float(m.group(2)) <= 250 and float(m.group(1)) < 1800,
          "a 1-D tune's estimate counts <= 250 evaluations, not the budget of 100000, and fits the default "
          "--max-work (%r, exit %s)" % (err.strip()[:300], rc))
    rc, out, err = run("tune", ct, "--set", "optimize.algorithm.global=auto", "--set",
                       "optimize.algorithm.max_evaluations=100000", "--quiet", "--format", "json")
    check(rc == 0 and json.loads(out)["evaluations"] <= 200, "... and the search stops at its tolerance "
          "whatever the budget (%s evaluations)" % (json.loads(out)["evaluations"] if rc == 0 else rc))

    sys.exit(finish())


if __name__ == "__main__":
    main()
