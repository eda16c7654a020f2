#!/usr/bin/env python3
"""eqtune comfort (interface spec §4) against the reference cases of tests/data/comfort, in
every format, with --speeds and --output, and the exit-2 problem files.

usage: comfort_cli_test.py EQTUNE_BINARY SOURCE_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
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

INDICES = ("a_rms_m_s2", "wb_rms_m_s2", "wk_rms_m_s2", "sperling_wz")


def run(*args):
    return eqtest.run(EXE, *args, timeout=120)


def close(a, b, rtol):
    return abs(a - b) <= rtol * abs(b)


def main():
    global EXE
    EXE, src = sys.argv[1], sys.argv[2]
    data = os.path.join(src, "tests", "data")
    tmp = tempfile.mkdtemp(prefix="eqtune-comfort-")
    worst_dev = {k: 0.0 for k in INDICES}
    for c in range(1, 7):
        cfg = os.path.join(data, "comfort", "case%02d.cfg" % c)
        with open(os.path.join(data, "comfort", "case%02d.expected.json" % c)) as f:
            exp = json.load(f)
        rc, out, err = run("comfort", cfg, "--format", "json")
        check(rc == 0, "case%02d: exit 0 (%s)" % (c, err.strip()))
        if rc != 0:
            continue
        got = json.loads(out)
        check(got["spectrum"] == exp["spectrum"], "case%02d: spectrum" % c)
        check(got["points_m"] == exp["points_m"], "case%02d: points_m" % c)
        check([r["speed_kmh"] for r in got["results"]] == [r["speed_kmh"] for r in exp["results"]],
              "case%02d: speeds in the order given" % c)
        best = {}
        for g, e in zip(got["results"], exp["results"]):
            for k in INDICES:
                ok = all(close(a, b, 2e-3) for a, b in zip(g[k], e[k])) and len(g[k]) == len(e[k])
                check(ok, "case%02d %g km/h %s within 2e-3" % (c, e["speed_kmh"], k))
                for a, b in zip(g[k], e[k]):
                    worst_dev[k] = max(worst_dev[k], abs(a - b) / abs(b))
                i = max(range(len(e[k])), key=lambda j: (e[k][j], -j))
                check(g["worst"][k]["position_m"] == exp["points_m"][i],
                      "case%02d %g km/h worst %s at the reference's seat" % (c, e["speed_kmh"], k))
                check(g["worst"][k]["value"] == g[k][i], "case%02d worst value is the point's" % c)
                if k not in best or e[k][i] > best[k][0]:
                    best[k] = (e[k][i], exp["points_m"][i], e["speed_kmh"])
        for k in INDICES:
            w = got["worst"][k]
            check((w["position_m"], w["speed_kmh"]) == best[k][1:],
                  "case%02d: worst %s over speeds: seat and speed" % (c, k))
        if c == 3:
            # CSV: one row per speed and point, the same numbers as the JSON
            rc, out, err = run("comfort", cfg, "--format", "csv")
            rows = list(csv.DictReader(io.StringIO(out)))
            check(rc == 0 and len(rows) == len(got["points_m"]) * len(got["results"]),
                  "csv: one row per speed and point")
            check(all(float(rows[i]["sperling_wz"]) == got["results"][0]["sperling_wz"][i]
                      for i in range(len(got["points_m"]))), "csv values are the json's")
            rc, out, err = run("comfort", cfg)
            check(rc == 0 and "worst over speeds" in out and "sperling_wz" in out, "table")
            # --speeds replaces comfort.speeds_kmh, in the order given
            rc, out, err = run("comfort", cfg, "--format", "json", "--speeds", "329,161")
            sp = json.loads(out)["results"] if rc == 0 else []
            check([r["speed_kmh"] for r in sp] == [329, 161], "--speeds in the order given")
            check(len(sp) == 2 and sp[1]["a_rms_m_s2"] == got["results"][0]["a_rms_m_s2"],
                  "--speeds: the same numbers at the same speed")
            outfile = os.path.join(tmp, "c.json")
            rc, out, err = run("comfort", cfg, "--format", "json", "--output", outfile)
            check(rc == 0 and out == "" and json.load(open(outfile)) == got, "--output")
    print("worst relative deviation from the reference: " +
          ", ".join("%s %.2e" % (k, v) for k, v in worst_dev.items()))

    # exit 2: one message naming the file and the key, nothing on stdout, no output file
    base = os.path.join(data, "good", "base.cfg")
    bad = [
        ((base,), "track: found nothing"),
        ((base, "--set", "track.spectrum=fra2"), "comfort.speeds_kmh: found nothing"),
        ((os.path.join(data, "bad", "comfort", "comfort-coherent-no-speed.cfg"),), "comfort.speeds_kmh"),
        ((os.path.join(data, "bad", "comfort", "comfort-unknown-spectrum.cfg"),), "track.spectrum"),
        ((os.path.join(data, "comfort", "case01.cfg"), "--speeds", "200,x"), "--speeds"),
        ((os.path.join(data, "comfort", "case01.cfg"), "--speeds", "0"), "--speeds"),
        ((os.path.join(data, "comfort", "case01.cfg"), "--speeds"), "--speeds"),
    ]
    for args, fragment in bad:
        outfile = os.path.join(tmp, "bad.json")
        rc, out, err = run("comfort", *args, "--output", outfile)
        check(rc == 2 and out == "" and err.count("\n") == 1 and fragment in err
              and not os.path.exists(outfile), "exit 2 naming %s: %s" % (fragment, err.strip()))
    # comfort objectives under the default search (global = "auto"): optimize and pareto exit 0
    # with finite values, and the reported value is what `sweep` computes for the design (the
    # search evaluated the envelope only before, and stopped on "found -nan")
    cfg2 = os.path.join(data, "search", "comfort-2var.cfg")
    rc, out, err = run("optimize", cfg2, "--format", "json")
    check(rc == 0, "optimize, comfort objective, auto: exit 0 (%s)" % err.strip())
    if rc == 0:
        got = json.loads(out)
        check(got["objective"] == "sperling_max" and 1.0 < got["value"] < 4.5,
              "optimize: a finite sperling_max (%s)" % got.get("value"))
        d = got["design"]
        rc, sw, err = run("sweep", cfg2, "--vary", "eq2.frequency_Hz=%r" % d["eq2.frequency_Hz"],
                          "--vary", "eq1,eq3.frequency_Hz=%r" % d["eq1,eq3.frequency_Hz"], "--format", "json")
        row = json.loads(sw)["rows"][0] if rc == 0 else {}
        check(row.get("objective") == got["value"],
              "optimize's value is the sweep's for its design (%s vs %s)" % (got["value"], row.get("objective")))
    rc, out, err = run("pareto", cfg2, "--format", "json")
    check(rc == 0, "pareto, envelope_max vs sperling_max: exit 0 (%s)" % err.strip())
    if rc == 0:
        text = out
        check("nan" not in text.lower() and "sperling_max" in text, "pareto: finite values, sperling_max named")
    rc, out, err = run("comfort", "--help")
    check(rc == 0 and "--speeds" in out, "--help")
    return finish()


if __name__ == "__main__":
    sys.exit(main())
