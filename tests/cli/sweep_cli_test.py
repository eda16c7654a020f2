#!/usr/bin/env python3
"""eqtune sweep on the command line: the JSON shape of the interface spec, rows equal to
`eqtune peaks --set ...` run point by point, the same bytes from any --threads, CSV and table
forms, --at, feasibility, bad --vary refused (exit 2, one message, nothing on stdout, no
--output file), --output written only when complete (also when interrupted by Ctrl-C).

usage: sweep_cli_test.py EQTUNE_BINARY SOURCE_DIR
Prints "N passed, N failed"; exit status 1 on any failure.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


# A small analysis keeps every run fast (a row is about a millisecond).
SMALL = ["--set", "analysis.step_Hz=0.05", "--set", "analysis.response_step_m=0.5"]


def run(*args):
    return eqtest.run(EXE, *args, timeout=120)


def peaks_at(problem, sets):
    """`eqtune peaks` with --set KEY=VALUE for each (key, value), as parsed JSON."""
    args = ["peaks", problem, "--format", "json", *SMALL]
    for key, value in sets:
        args += ["--set", "%s=%r" % (key, value)]
    rc, out, err = run(*args)
    return json.loads(out) if rc == 0 else {"error": err}


def main():
    global EXE
    EXE, src = sys.argv[1], sys.argv[2]
    paper = os.path.join(src, "problems", "paper.cfg")
    layout = os.path.join(src, "problems", "paper-layout.cfg")
    tmp = tempfile.mkdtemp(prefix="eqtune-sweep-")

    rc, out, err = run("sweep", "--help")
    check(rc == 0 and out.startswith("usage: eqtune sweep") and "--vary" in out and "--threads" in out,
          "sweep --help")
    rc, out, err = run("--help")
    check(rc == 0 and "sweep" in out, "eqtune --help lists sweep")

    # ---- JSON shape (interface spec §3) ----
    vary = ["--vary", "eq1.position_m=14:16:1", "--vary", "*.frequency_Hz=6,8.5"]
    rc, js, err = run("sweep", paper, *SMALL, *vary, "--format", "json")
    check(rc == 0 and err == "", "sweep json exits 0 quietly (%d: %s)" % (rc, err))
    doc = json.loads(js) if rc == 0 else {}
    check(set(doc) == {"variables", "rows"} and doc["variables"] == ["eq1.position_m", "*.frequency_Hz"],
          "json: variables as given")
    rows = doc.get("rows", [])
    check([r["values"] for r in rows] == [[14, 6], [14, 8.5], [15, 6], [15, 8.5], [16, 6], [16, 8.5]],
          "json: rows in grid order, the last --vary fastest")
    peak_keys = {"frequency_Hz", "value", "position_m", "prominence"}
    check(all(set(r) == {"values", "envelope_max", "peak1", "peak2", "feasible"} for r in rows)
          and all(r["peak1"] is None or set(r["peak1"]) == peak_keys for r in rows)
          and all(r["peak2"] is None or set(r["peak2"]) == peak_keys for r in rows)
          and all(r["feasible"] is True for r in rows),
          "json: each row has values, envelope_max, peak1, peak2 (as in peaks) and feasible")

    # ---- rows == `eqtune peaks --set` point by point, exactly ----
    for r in rows:
        pos, f = r["values"]
        p = peaks_at(paper, [("equipment.eq1.position_m", pos)] +
                     [("equipment.eq%d.frequency_Hz" % k, f) for k in (1, 2, 3)])
        check(p.get("envelope_max") == r["envelope_max"] and p.get("peak1") == r["peak1"]
              and p.get("peak2") == r["peak2"],
              "row %s == peaks --set (exact): %s vs %s" % (r["values"], r, p))
    # a float step: the values are START + k*STEP, the evaluation uses exactly those
    rc, out, err = run("sweep", paper, *SMALL, "--vary", "eq3.mass_kg=900:1300:100",
                       "--vary", "eq1.position_m=14:14.3:0.1", "--format", "json")
    d2 = json.loads(out) if rc == 0 else {"rows": []}
    check(len(d2["rows"]) == 20 and [r["values"][1] for r in d2["rows"][:4]] == [14, 14 + 0.1, 14 + 2 * 0.1, 14.3],
          "float step 0.1: values START + k*STEP, the last one STOP (%s)" % [r["values"] for r in d2["rows"][:4]])
    for r in (d2["rows"][1], d2["rows"][7], d2["rows"][19]):
        mass, pos = r["values"]
        p = peaks_at(paper, [("equipment.eq3.mass_kg", mass), ("equipment.eq1.position_m", pos)])
        check(p.get("envelope_max") == r["envelope_max"] and p.get("peak1") == r["peak1"]
              and p.get("peak2") == r["peak2"], "row %s == peaks --set (exact)" % r["values"])

    # ---- threads: the same bytes ----
    big = ["--vary", "eq1.position_m=13.5:20.5:1", "--vary", "eq2.frequency_Hz=6:10:1", "--vary", "eq3.position_m=8,10"]
    for fmt in ("json", "csv", "table"):
        outs = [run("sweep", paper, *SMALL, *big, "--format", fmt, "--threads", t) for t in ("1", "2", "3", "0")]
        check(all(o[0] == 0 for o in outs) and len({o[1] for o in outs}) == 1 and len(outs[0][1]) > 1000,
              "%s: --threads 1, 2, 3, 0 give the same bytes" % fmt)
    rc1, s1, _ = run("sweep", paper, *SMALL, *big, "--format", "json")
    rc2, s2, _ = run("sweep", paper, *SMALL, *big, "--format", "json", "--threads", "2")
    check(rc1 == 0 and rc2 == 0 and s1 == s2 and len(json.loads(s1)["rows"]) == 80,
          "json: --threads 2 == serial (80 rows)")

    # ---- CSV ----
    rc, out, err = run("sweep", paper, *SMALL, *vary, "--format", "csv")
    lines = out.strip().split("\n")
    head = "eq1.position_m,*.frequency_Hz,envelope_max,peak1_frequency_Hz,peak1,peak1_position_m," \
           "peak2_frequency_Hz,peak2,peak2_position_m,feasible"
    check(rc == 0 and lines[0] == head and len(lines) == 7 and len({l.count(",") for l in lines}) == 1,
          "csv: the header and one row per grid point (%r)" % lines[:2])
    f = lines[1].split(",")
    check(float(f[0]) == 14 and float(f[1]) == 6 and float(f[2]) == rows[0]["envelope_max"]
          and float(f[4]) == rows[0]["peak1"]["value"] and f[9] == "true", "csv row == json row")
    rc, out, err = run("sweep", paper, *SMALL, "--vary", "eq1,eq3.mass_kg=1000", "--format", "csv")
    check(rc == 0 and out.startswith('"eq1,eq3.mass_kg",envelope_max,'), "csv: a target with a comma is quoted")
    # a missing peak: null in JSON, empty fields in CSV
    np_args = ["sweep", paper, *SMALL, "--set", "analysis.min_prominence=0.5", "--vary", "eq1.position_m=15"]
    rc, out, _ = run(*np_args, "--format", "json")
    r0 = json.loads(out)["rows"][0] if rc == 0 else {}
    check(r0.get("peak2", 0) is None and r0.get("peak1") is not None, "json: a missing peak is null")
    rc, out, _ = run(*np_args, "--format", "csv")
    check(rc == 0 and out.split("\n")[1].endswith(",,,,true"), "csv: a missing peak is empty fields (%r)" % out)

    # ---- --at ----
    rc, out, err = run("sweep", paper, *SMALL, "--vary", "eq1.position_m=15,16", "--at", "12.5,0", "--format", "json")
    d = json.loads(out) if rc == 0 else {"rows": [{}]}
    at = d["rows"][0].get("at", [])
    check(len(at) == 2 and [a["x_m"] for a in at] == [12.5, 0] and all(set(a) == {"x_m", "max", "frequency_Hz"} for a in at),
          "--at: x_m, max, frequency_Hz per point")
    rc, out, err = run("frf", paper, *SMALL, "--at", "12.5,0", "--format", "json")
    frf = json.loads(out) if rc == 0 else {"points": [{"magnitude": [0]}] * 2, "frequency_Hz": [0]}
    for k in range(2):
        mag = frf["points"][k]["magnitude"]
        i = max(range(len(mag)), key=lambda j: (mag[j], -j))
        check(at and at[k]["max"] == mag[i] and at[k]["frequency_Hz"] == frf["frequency_Hz"][i],
              "--at max == the largest frf magnitude over the band grid at x = %s" % at[k]["x_m"] if at else "--at")
    rc, out, err = run("sweep", paper, *SMALL, "--vary", "eq1.position_m=15,16", "--at", "12.5", "--format", "csv")
    check(rc == 0 and out.split("\n")[0].endswith(",feasible,at_12.5_max,at_12.5_frequency_Hz"), "csv: --at columns")

    # ---- feasibility: the optimize section's constraints ----
    rc, out, err = run("sweep", layout, *SMALL, "--vary", "eq1.position_m=15,20", "--format", "json")
    d = json.loads(out) if rc == 0 else {"rows": [{}, {}]}
    check([r.get("feasible") for r in d["rows"]] == [True, False],
          "feasible: the layout as given satisfies the constraints, eq1 in the keep-out zone does not")

    # ---- table ----
    rc, out, err = run("sweep", paper, *SMALL, *vary)
    lines = out.rstrip("\n").split("\n")
    check(rc == 0 and lines[0].startswith("# eqtune sweep") and "eq1.position_m" in lines[1]
          and "envelope_max" in lines[1] and len(lines) == 8 and len({len(l) for l in lines[1:]}) == 1,
          "table: a comment, a header and aligned rows")

    # ---- --output: the whole document, nothing on stdout, no temporary left ----
    outdir = os.path.join(tmp, "out")
    os.mkdir(outdir)
    outfile = os.path.join(outdir, "sweep.json")
    rc, out, err = run("sweep", paper, *SMALL, *vary, "--format", "json", "--output", outfile)
    check(rc == 0 and out == "" and open(outfile).read() == js, "--output: the same bytes as stdout")
    check(os.listdir(outdir) == ["sweep.json"], "--output leaves no temporary file")
    rc, out, err = run("sweep", paper, *SMALL, *vary, "--output", os.path.join(tmp, "nodir", "x.json"))
    # refused before computing anything: exit 2, the path named
    check(rc == 2 and out == "" and "cannot create" in err, "--output in a missing directory: exit 2 (%r)" % err)

    # ---- bad command lines: exit 2, one message, nothing on stdout, no output file ----
    cases = [
        ([], "no --vary"),
        (["--vary", "eq1.position_m"], "TARGET=START:STOP:STEP"),
        (["--vary", "=1,2"], "no target"),
        (["--vary", "eq1.position_m=16:14:1"], "START 16 > STOP 14"),
        (["--vary", "eq1.position_m=14:16"], "START:STOP:STEP"),
        (["--vary", "eq1.position_m=14:16:0"], "STEP > 0"),
        (["--vary", "eq1.position_m=14:16:-1"], "STEP > 0"),
        (["--vary", "eq1.position_m=14,x"], "item 2"),
        (["--vary", "eq1.position_m=0:1:1e-9"], "at most 10000000"),
        (["--vary", "eqX.position_m=1,2"], "eqX"),
        (["--vary", "eq1.height_m=1,2"], "height_m"),
        (["--vary", "eq1.position_m=20:30:1"], "equipment.eq1.position_m"),
        (["--vary", "*.mass_kg=-5,5"], "mass_kg"),
        (["--vary", "eq1.position_m=14,15", "--vary", "*.position_m=1,2"], "both set eq1.position_m"),
        ([a for k in range(6) for a in ("--vary", "eq%d.mass_kg=1000" % (k % 3 + 1))], "at most 5"),
        ([a for t in ("eq1.mass_kg", "eq2.mass_kg", "eq3.mass_kg", "eq1.damping_ratio")
          for a in ("--vary", t + "=1:1000:1")], "more than 1000000000 points"),
        (["--vary", "eq1.position_m=14,15", "--threads", "-1"], "--threads"),
        (["--vary", "eq1.position_m=14,15", "--threads", "two"], "--threads"),
        (["--vary", "eq1.position_m=14,15", "--at", "30"], "--at"),
        (["--vary", "eq1.position_m=14,15", "--freq", "5"], "does not apply"),
        (["--vary", "eq1.position_m=14,15", "--set", "body.mass_kg=-1"], "body.mass_kg"),
    ]
    for args, needle in cases:
        outfile = os.path.join(outdir, "bad.json")
        rc, out, err = run("sweep", paper, *SMALL, *args, "--output", outfile)
        lines = [l for l in err.split("\n") if l]
        check(rc == 2 and out == "" and len(lines) == 1 and needle in err and not os.path.exists(outfile)
              and os.listdir(outdir) == ["sweep.json"],
              "%s: exit %d, stdout %r, stderr %r (want exit 2, one line with %r, no file)" % (args, rc, out[:60], err, needle))
        rc, out, err = run("sweep", paper, *SMALL, *args)
        check(rc == 2 and out == "", "%s without --output: exit 2, nothing on stdout" % args)
    rc, out, err = run("peaks", paper, "--vary", "eq1.position_m=1,2")
    check(rc == 2 and "does not apply" in err and out == "", "--vary is for sweep only")
    rc, out, err = run("peaks", paper, "--threads", "2")
    check(rc == 2 and "does not apply" in err and out == "", "--threads is for sweep only")

    # ---- Ctrl-C: stop after the current block, exit 1; --output leaves nothing ----
    # long enough to be stopped (a row is well under a millisecond with the adaptive scan)
    slow = ["sweep", paper, "--vary", "eq1.position_m=13.5:20.5:0.001", "--vary", "*.frequency_Hz=6:12:0.5", "--format", "csv"]
    target = os.path.join(outdir, "interrupted.csv")
    for use_output in (True, False):
        args = [EXE, *slow] + (["--output", target] if use_output else [])
        p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.8)
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
        what = "with --output" if use_output else "on stdout"
        check(p.returncode == 1 and "interrupted" in err, "Ctrl-C %s: exit 1 with a message (%d: %r)" % (what, p.returncode, err))
        if use_output:
            check(out == "" and os.listdir(outdir) == ["sweep.json"], "Ctrl-C with --output: no file, no temporary")
        else:
            n = out.count("\n")
            check("incomplete" in err and 1 < n < 702 and (n - 1) % 64 == 0,
                  "Ctrl-C on stdout: whole blocks written, said to be incomplete (%d lines)" % n)

    shutil.rmtree(tmp, ignore_errors=True)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
