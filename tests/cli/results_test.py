#!/usr/bin/env python3
"""Results an engineer can sign, through the command line:

  - an impossible problem: optimize, tune and pareto exit 3, name the constraint on stderr and
    still print their whole JSON with "feasible": false;
  - SIGINT to each long command (optimize, tune, pareto, whatif --optimize, sweep): exit 1, one
    line on stderr saying it was interrupted, the JSON whole with "interrupted": true;
  - unwritable --output / --report paths refused before any computation (exit 2, under a
    second, the path named); an option error names the option, not its value;
  - a peak higher than peak2 but passed over by the prominence ranking is warned about.

usage: results_test.py EQTUNE_BINARY SOURCE_DIR      Prints "N passed, N failed".
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402


def run(exe, *args, timeout=600):
    return eqtest.run(exe, *args, timeout=timeout)


def parse(text):
    try:
        return json.loads(text)
    except ValueError:
        return None


def interrupted_run(exe, args, after_s):
    """Start, SIGINT after after_s seconds, return (rc, stdout, stderr)."""
    p = subprocess.Popen([exe, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(after_s)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    return p.returncode, out, err


def main():
    exe, src = sys.argv[1], sys.argv[2]
    problems = os.path.join(src, "problems")
    layout = os.path.join(problems, "paper-layout.cfg")
    pareto = os.path.join(problems, "paper-pareto.cfg")
    emu = os.path.join(problems, "emu-trailer-layout.cfg")
    quick = ["--set", "analysis.step_Hz=0.05", "--set", "analysis.response_step_m=0.5"]

    # 1. impossible problems: exit 3, the constraint named, the JSON whole
    impossible = ["--set", "optimize.constraints.min_gap_m=30", "--set", "optimize.algorithm.max_evaluations=20"]
    for cmd, problem in (("optimize", layout), ("tune", layout), ("pareto", pareto)):
        rc, out, err = run(exe, cmd, problem, "--format", "json", "--quiet", *quick, *impossible)
        doc = parse(out)
        check(rc == 3, "%s impossible: exit 3 (got %d: %s)" % (cmd, rc, err.strip()))
        check("min_gap_m" in err, "%s impossible: stderr names the constraint (%s)" % (cmd, err.strip()))
        check(doc is not None and doc.get("feasible") is False and doc.get("conflicts"),
              "%s impossible: JSON whole with feasible false and the conflicts" % cmd)
    # tune on the EMU trailer as shipped: its layout violates the balance tolerance
    rc, out, err = run(exe, "tune", emu, "--format", "json", "--quiet", *quick)
    doc = parse(out)
    check(rc == 3 and "balance" in err and doc and doc["feasible"] is False and doc["ranges"] is None,
          "tune emu-trailer-layout: exit 3, the balance named, no recommended ranges (%d: %s)" % (rc, err.strip()))
    check(doc is not None and any("centre of mass" in v for v in doc.get("violated", [])),
          "tune emu-trailer-layout: the violated constraint in the JSON")
    # a search that finds nothing feasible (no precheck conflict): the violated constraints
    rc, out, err = run(exe, "optimize", layout, "--format", "json", "--quiet", *quick,
                       "--set", "optimize.constraints.balance_tolerance_m=0.0001",
                       "--set", "optimize.algorithm.max_evaluations=30")
    doc = parse(out)
    if rc == 3:
        check(doc and doc["feasible"] is False and doc["violated"] and "violates" in err,
              "optimize without a feasible design: the violated constraints on stderr and in JSON (%s)" % err.strip())
    else:
        check(rc == 0 and doc and doc["feasible"], "optimize with a tight balance: feasible or exit 3 (%d)" % rc)

    # 2. SIGINT to each long command
    long_budget = ["--set", "optimize.algorithm.max_evaluations=200000", "--max-work", "1e9"]
    cases = [("optimize", [layout] + long_budget),
             ("tune", [layout] + long_budget),
             ("pareto", [pareto] + long_budget),
             ("whatif", [layout, "--optimize", "--set", "equipment.eq2.mass_kg=5500"] + long_budget),
             ("sweep", [layout, "--vary", "eq1.position_m=13.5:20.5:0.001"]),
             # a comfort objective stops the same way; over the analysis' response
             # points, whose best design so far keeps the envelope off the band edge (at the
             # file's seats it lies there, and the band-edge warning would be a second line)
             ("tune", [os.path.join(problems, "paper-comfort-tune.cfg"),
                       "--set", 'comfort.points="analysis"'] + long_budget)]
    for cmd, args in cases:
        rc, out, err = interrupted_run(exe, [cmd, *args, "--format", "json", "--quiet"], 1.5)
        doc = parse(out)
        check(rc == 1, "%s SIGINT: exit 1 (got %d)" % (cmd, rc))
        check("interrupted" in err and len(err.strip().splitlines()) == 1,
              "%s SIGINT: one line on stderr saying so (%r)" % (cmd, err.strip()))
        if cmd == "sweep":
            # a sweep streams its rows: stdout holds the rows written before the stop
            check(out.strip() == "" or out.startswith('{"variables"'), "sweep SIGINT: rows written so far only")
        else:
            check(doc is not None and doc.get("interrupted") is True,
                  "%s SIGINT: the JSON whole with interrupted true" % cmd)
        if cmd == "tune" and doc is not None:
            check(doc.get("ranges") is None, "tune SIGINT: no zero-filled ranges")

    # 3. destinations checked before computing; option errors name the option
    with tempfile.TemporaryDirectory() as d:
        for opt, path in (("--output", "/nonexistent-dir/x.json"), ("--output", d),
                          ("--report", os.path.join(layout, "r"))):
            t0 = time.time()
            rc, out, err = run(exe, "optimize", emu, opt, path, "--quiet")
            check(rc == 2 and time.time() - t0 < 1.0 and path in err and out == "",
                  "optimize %s %s: refused at once, exit 2, the path named (%d, %.2f s: %s)" %
                  (opt, path, rc, time.time() - t0, err.strip()))
    rc, out, err = run(exe, "peaks", layout, "--report", "out")
    check(rc == 2 and "'--report'" in err and "'out'" not in err,
          "peaks --report out: the option is named, not its value (%s)" % err.strip())

    # 4. a peak higher than peak2 but less prominent: warned about
    case06 = os.path.join(src, "tests", "data", "reference", "case06.cfg")
    rc, out, err = run(exe, "peaks", case06, "--format", "json")
    doc = parse(out)
    check(rc == 0 and doc and any("higher than peak2" in w for w in doc.get("warnings", [])),
          "peaks case06: JSON warnings name the higher, less prominent peak")
    check("warning" in err and "higher than peak2" in err, "peaks case06: the warning on stderr")
    # 5. modes labelled: Table 2 with rigid units (docs/model.md §5: bounce, pitch, two bogie modes, first
    # bending at 9.235 Hz), and with the units elastic at 8 Hz (equipment modes near 8 Hz)
    paper = os.path.join(problems, "paper.cfg")
    rigid = ["--set", "equipment.eq1.mount=rigid", "--set", "equipment.eq2.mount=rigid",
             "--set", "equipment.eq3.mount=rigid"]
    rc, out, err = run(exe, "modes", paper, "--count", "6", "--format", "json", *rigid)
    doc = parse(out)
    kinds = [(m["kind"], m["order"]) for m in doc["modes"]] if doc else []
    check(rc == 0 and [k for k, _ in kinds[:5]] == ["body_bounce", "body_pitch", "bogie", "bogie", "body_bending"]
          and kinds[4][1] == 1 and abs(doc["modes"][4]["frequency_Hz"] - 9.235) < 1e-3,
          "modes (rigid units): bounce, pitch, bogie, bogie, first bending at 9.235 Hz (%s)" % kinds)
    check(doc and all(abs(sum(m["energy_share"].values()) - 1.0) < 1e-9 for m in doc["modes"]),
          "modes: the energy shares of each mode sum to 1")
    rc, out, err = run(exe, "modes", paper, "--count", "8", "--format", "json")
    doc = parse(out)
    eqm = [m for m in doc["modes"] if m["kind"] == "equipment"] if doc else []
    check(len(eqm) == 3 and all(7.4 < m["frequency_Hz"] < 8.1 and m["unit"] for m in eqm),
          "modes (elastic at 8 Hz): three equipment modes near 8 Hz, each with its unit (%s)" % eqm)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
