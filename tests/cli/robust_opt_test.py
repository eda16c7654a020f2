#!/usr/bin/python3
"""optimize.robust = true (interface spec §5) in optimize, tune, pareto, whatif and sweep,
against independent computations:

- zero scatter (every relative 0) and one case, or one case and no scatter: every command gives
  the nominal result bit for bit (its JSON without "robust" equals the run without
  optimize.robust; sweep's bytes are the same), for every objective kind, and the "robust"
  block holds the nominal value;
- a robust tune of one shared frequency against a brute-force scan of the robust value every
  0.02 Hz: the scan from `eqtune sweep` over the whole range, each of its values checked
  exactly against `eqtune robust --set` (the library's evaluation of the cases as given) near
  the optimum; the tune's value within 0.1 % of the scan's minimum;
- --threads 1 and --threads 2 give the same bytes for robust optimize, tune and pareto;
- the service limits hold in every case: with tare and laden cases, the first bending frequency's
  slack is the laden vehicle's (`optimize --set body.mass_kg=36000` without optimize.robust),
  a limit between the two bending frequencies makes the robust search infeasible where the
  nominal one is not, and the mount stroke's slack at the robust optimum is the smaller of the
  two cases' strokes from `eqtune comfort` of each case's vehicle at that design;
- bad input: optimize.robust = true with neither cases nor scatter, the work limit counting
  the samples and cases: exit 2, the file and key named, nothing written.

    robust_opt_test.py EQTUNE
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from eqtest import check, finish  # noqa: E402 (tests/common/eqtest.py)

EQTUNE = sys.argv[1]

VEHICLE = """
body = { length_m = 25.0; mass_kg = 30000.0; bending_stiffness_Nm2 = 3.96e9;
         damping = { model = "loss_factor"; value = 0.015; }; };
bogies = { positions_m = [21.5, 3.5]; mass_kg = 2200.0; wheelset_half_spacing_m = 1.25;
           primary = { stiffness_N_m = 2.0e6; damping_Ns_m = 2.0e4; };
           secondary = { stiffness_N_m = 2.6e5; damping_Ns_m = 2.0e4; }; };
equipment = (
  { name = "eq1"; mass_kg = 1000.0; position_m = 15.0; length_m = 2.0;
    mount = "elastic"; frequency_Hz = 8.0; damping_ratio = 0.06; },
  { name = "eq2"; mass_kg = 5000.0; position_m = 12.5; length_m = 2.0;
    mount = "elastic"; frequency_Hz = 8.0; damping_ratio = 0.06; },
  { name = "eq3"; mass_kg = 1000.0; position_m = 10.0; length_m = 2.0;
    mount = "elastic"; frequency_Hz = 8.0; damping_ratio = 0.06; }
);
analysis = { band_Hz = [3.0, 25.0]; step_Hz = 0.05; response_step_m = 0.5;
             quantity = "displacement"; min_prominence = 0.0; };
"""
COMFORT = """
excitation = { speed_kmh = 300.0; };
track = { spectrum = "german_low"; };
comfort = { band_Hz = [0.5, 30.0]; speeds_kmh = [300.0]; points = "en12299"; };
"""
ZERO_SCATTER = """
cases = ( { name = "only"; } );
scatter = { samples = 3; seed = 5; statistic = "%s";
  parameters = ( { target = "*.frequency_Hz"; distribution = "normal"; relative = 0.0; },
                 { target = "*.mass_kg"; distribution = "uniform"; relative = 0.0; } ); };
"""
ONE_CASE = """
cases = ( { name = "only"; set = [ "body.mass_kg*=1" ]; } );
"""
SERVICE = """
cases = ( { name = "tare"; }, { name = "laden"; set = [ "body.mass_kg=36000" ]; } );
scatter = { samples = 8; seed = 1; statistic = "p95";
  parameters = ( { target = "*.frequency_Hz"; distribution = "normal"; relative = 0.08; },
                 { target = "*.mass_kg"; distribution = "uniform"; relative = 0.05; } ); };
"""


def optimize_section(objective, variables, budget, global_alg="GN_DIRECT_L", local="LN_COBYLA", extra=""):
    return ('optimize = { objective = "%s"; weights = [0.7, 1.3]; %s variables = ( %s );\n'
            '  algorithm = { global = "%s"; local = "%s"; max_evaluations = %d; seed = 1; }; };\n'
            % (objective, extra, variables, global_alg, local, budget))


FREQ = '{ target = "*.frequency_Hz"; min = 4.0; max = 14.0; }'
TWO = ('{ target = "eq2.frequency_Hz"; min = 4.0; max = 14.0; }, '
       '{ target = "eq1.position_m"; min = 13.0; max = 20.0; }')


def run(*args):
    return subprocess.run([EQTUNE, *args], capture_output=True, text=True)


def write(tmp, name, text):
    path = os.path.join(tmp, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def without_robust(doc):
    """The document with every "robust" member removed, and the robust blocks found."""
    blocks = []

    def strip(x):
        if isinstance(x, dict):
            if "robust" in x:
                blocks.append(x["robust"])
            return {k: strip(v) for k, v in x.items() if k != "robust"}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return strip(doc), blocks


COMMANDS = {
    "optimize": ["optimize"],
    "tune": ["tune"],
    "pareto": ["pareto"],
    "whatif": ["whatif", "--set", "equipment.eq1.mass_kg=1100"],
    "whatif --optimize": ["whatif", "--optimize", "--set", "equipment.eq1.mass_kg=1100"],
}


def nominal_identity(tmp, kinds, commands, comfort, budget, label, robust_text, variables=FREQ,
                     global_alg="GN_DIRECT_L"):
    for kind in kinds:
        text = VEHICLE + (COMFORT if comfort else "excitation = { coherent = true; };\n") + robust_text + \
            optimize_section(kind, variables, budget, global_alg)
        path = write(tmp, "nominal-%s-%s.cfg" % (label, kind), text)
        for name in commands:
            if name == "sweep":
                continue
            args = COMMANDS[name] + ([] if name.startswith("whatif") else ["--threads", "1"])
            a = run(*args, path, "--format", "json", "--quiet")
            b = run(*args, path, "--format", "json", "--quiet", "--set", "optimize.robust=true")
            what = "%s %s (%s)" % (name, kind, label)
            if a.returncode != 0 or b.returncode != 0:
                check(False, what + ": exit %d / %d: %s %s" % (a.returncode, b.returncode, a.stderr, b.stderr))
                continue
            da, blocks_a = without_robust(json.loads(a.stdout))
            db, blocks = without_robust(json.loads(b.stdout))
            if name.startswith("whatif"):  # whatif lists its --set overrides: one more there
                check(db["overrides"] == da["overrides"] + ["optimize.robust=true"], what + ": overrides")
                del da["overrides"], db["overrides"]
            check(not blocks_a, what + ": no robust block without optimize.robust")
            check(da == db, what + ": the same document as without optimize.robust")
            check(len(blocks) > 0, what + ": a robust block")
            for blk in blocks:
                vals = blk["value"] if isinstance(blk["value"], list) else [blk["value"]]
                noms = blk["nominal"] if isinstance(blk["nominal"], list) else [blk["nominal"]]
                case = blk["cases"][0]["value"]
                case = case if isinstance(case, list) else [case]
                check(vals == noms and case == noms and len(blk["cases"]) == 1,
                      what + ": robust = case = nominal, bit for bit: %r %r %r" % (vals, case, noms))
            # the reported value is the design's nominal one
            if name in ("optimize", "tune"):
                check(db["value"] == blocks[0]["nominal"], what + ": value = nominal")
        # sweep: the objective column, bytes
        if "sweep" in commands:
            args = ["sweep", path, "--vary", "*.frequency_Hz=5:7:1", "--threads", "1"]
            a, b = run(*args), run(*args, "--set", "optimize.robust=true")
            check(a.returncode == 0 and a.stdout == b.stdout and a.stdout,
                  "sweep %s (%s): the same bytes" % (kind, label))


def brute_force(tmp):
    text = VEHICLE + "excitation = { coherent = true; };\n" + SERVICE + \
        optimize_section("envelope_max", FREQ, 60, extra="robust = true;")
    path = write(tmp, "brute.cfg", text)
    t = run("tune", path, "--format", "json", "--quiet", "--threads", "2")
    if t.returncode != 0:
        check(False, "robust tune: " + t.stderr)
        return
    tune = json.loads(t.stdout)
    x, value = tune["design"]["*.frequency_Hz"], tune["value"]
    check(tune["robust"]["value"] == value, "tune: robust.value is the search's value")
    s = run("sweep", path, "--vary", "*.frequency_Hz=4:14:0.02", "--format", "csv", "--threads", "2")
    lines = [l for l in s.stdout.splitlines() if l and not l.startswith("#")]
    head = lines[0].split(",")
    fi, oi = head.index("*.frequency_Hz"), head.index("objective")
    scan = [(float(r.split(",")[fi]), float(r.split(",")[oi])) for r in lines[1:]]
    check(len(scan) == 501, "sweep: 501 points from 4 to 14 Hz, found %d" % len(scan))
    best_f, best_v = min(scan, key=lambda p: p[1])
    check(abs(value - best_v) <= 1e-3 * best_v,
          "robust tune %.6g at %.5g Hz against the scan's minimum %.6g at %.4g Hz: within 0.1 %%"
          % (value, x, best_v, best_f))
    print("robust tune: %.9g at %.6g Hz; brute-force scan every 0.02 Hz: %.9g at %.4g Hz (%.4f %%)"
          % (value, x, best_v, best_f, 100 * (value / best_v - 1)))

    def robust_at(f):
        r = run("robust", path, "--format", "json", "--quiet", *sum(
            (["--set", "equipment.%s.frequency_Hz=%r" % (u, f)] for u in ("eq1", "eq2", "eq3")), []))
        return json.loads(r.stdout)["value"] if r.returncode == 0 else None
    # the scan's values are the library's robust evaluation of the cases as given (eqtune
    # robust --set: the cases made from the set problem, no design), exactly, near the minimum
    k = [i for i, p in enumerate(scan) if p[0] == best_f][0]
    sweep_csv = run("sweep", path, "--vary", "*.frequency_Hz=4:14:0.02", "--format", "json", "--threads", "1")
    rows = json.loads(sweep_csv.stdout)["rows"] if sweep_csv.returncode == 0 else []
    for row in rows[max(0, k - 5):k + 6]:
        f, v = row["*.frequency_Hz"] if "*.frequency_Hz" in row else row["values"][0], row["objective"]
        r = robust_at(f)
        check(r == v, "sweep's robust value at %r Hz %r = eqtune robust --set %r" % (f, v, r))
    check(len(rows) == 501, "sweep json: 501 rows")
    # the tune's own value: the same evaluation at its design
    r = robust_at(x)
    check(r == value, "tune's value %r = eqtune robust at its design %r" % (value, r))


def threads(tmp):
    text = VEHICLE + "excitation = { coherent = true; };\n" + SERVICE + \
        optimize_section("envelope_max", TWO, 40, global_alg="auto", local="auto", extra="robust = true;")
    path = write(tmp, "threads.cfg", text)
    for cmd in ("optimize", "tune", "pareto"):
        for fmt in ("json", "table"):
            a = run(cmd, path, "--format", fmt, "--quiet", "--threads", "1")
            b = run(cmd, path, "--format", fmt, "--quiet", "--threads", "2")
            check(a.returncode == 0 and a.stdout and a.stdout == b.stdout,
                  "%s --format %s: --threads 1 and 2 give the same bytes (exit %d, %d) %s"
                  % (cmd, fmt, a.returncode, b.returncode, a.stderr))
            if fmt == "table":
                check("robust envelope_max" in a.stdout or "robust peak1" in a.stdout,
                      "%s: the table shows nominal and robust" % cmd)


def constraint(doc, prefix):
    return [c for c in doc["constraints"] if c["name"].startswith(prefix)][0]


def service_limits_in_every_case(tmp):
    base = VEHICLE + "excitation = { coherent = true; };\n" + SERVICE

    def problem(name, limits, robust=True, head=base):
        extra = ("robust = true; " if robust else "") + "constraints = { %s };" % limits
        return write(tmp, name, head + optimize_section("envelope_max", FREQ, 30, extra=extra))

    def optimize(path, *args, expect=0):
        r = run("optimize", path, "--format", "json", "--quiet", *args)
        check(r.returncode == expect, "optimize %s %s: exit %d (%d: %s)" % (path, args, expect, r.returncode, r.stderr))
        return json.loads(r.stdout) if r.stdout else None

    # the bending frequency (every unit rigid) does not depend on the mounts: one per vehicle
    nominal = problem("bend-nominal.cfg", "min_bending_frequency_Hz = 1.0;", robust=False)
    tare = 1.0 + constraint(optimize(nominal), "first bending")["slack"]
    laden = 1.0 + constraint(optimize(nominal, "--set", "body.mass_kg=36000"), "first bending")["slack"]
    check(laden < tare - 0.1, "the laden body bends lower: %.6f Hz against %.6f Hz" % (laden, tare))
    robust = optimize(problem("bend-robust.cfg", "min_bending_frequency_Hz = 1.0;"))
    got = 1.0 + constraint(robust, "first bending")["slack"]
    check(got == laden, "robust: the bending limit's slack is the laden case's: %r = %r" % (got, laden))
    mid = 0.5 * (tare + laden)
    ok = optimize(problem("bend-mid-nominal.cfg", "min_bending_frequency_Hz = %.6f;" % mid, robust=False))
    check(ok["feasible"], "a limit of %.4f Hz between the cases holds for the tare body alone" % mid)
    doc = optimize(problem("bend-mid.cfg", "min_bending_frequency_Hz = %.6f;" % mid), expect=3)
    check(doc is not None and not doc["feasible"] and any("first bending" in v for v in doc["violated"]),
          "robust: the limit of %.4f Hz fails in the laden case: infeasible, the limit named (%s)"
          % (mid, doc and doc["violated"]))
    # the mount stroke at the robust optimum: the worse of the two cases' vehicles at that design
    head = VEHICLE + COMFORT + SERVICE
    path = problem("stroke.cfg", "max_mount_stroke_mm = 50.0;", head=head)
    doc = optimize(path)
    f = doc["design"]["*.frequency_Hz"]
    slack = constraint(doc, "mount stroke")["slack"]
    strokes = []
    for case in ([], ["--set", "body.mass_kg=36000"]):
        args = ["comfort", path, "--format", "json", "--quiet", *case]
        for u in ("eq1", "eq2", "eq3"):
            args += ["--set", "equipment.%s.frequency_Hz=%r" % (u, f)]
        r = run(*args)
        check(r.returncode == 0, "comfort of a case at the robust design (%s)" % r.stderr)
        strokes.append(max(max(m["stroke_mm"]) for m in json.loads(r.stdout)["mounts"]))
    check(strokes[0] != strokes[1], "the cases' strokes differ: %r" % strokes)
    want = 50.0 - max(strokes)
    check(abs(slack - want) <= 1e-12 * 50.0,
          "robust: the stroke limit's slack %r is the worse case's, 50 - max%r = %r" % (slack, strokes, want))


def bad_input(tmp):
    plain = VEHICLE + "excitation = { coherent = true; };\n" + optimize_section("envelope_max", FREQ, 30)
    robust_file = VEHICLE + "excitation = { coherent = true; };\n" + \
        optimize_section("envelope_max", FREQ, 30, extra="\n  robust = true;")
    out = os.path.join(tmp, "out.json")
    for name, text, extra, key, line in (
            ("--set without cases or scatter", plain, ["--set", "optimize.robust=true"], "optimize.robust", None),
            ("the file without cases or scatter", robust_file, [], "optimize.robust", robust_file.count("\n", 0, robust_file.index("robust = true")) + 1)):
        path = write(tmp, "bad.cfg", text)
        for cmd in ("optimize", "tune", "pareto", "sweep"):
            args = [cmd, path, "--output", out] + extra + (["--vary", "*.frequency_Hz=5:6:1"] if cmd == "sweep" else [])
            r = run(*args)
            where = "%s:%d" % (path, line) if line else path
            check(r.returncode == 2 and key in r.stderr and where in r.stderr and r.stderr.count("\n") == 1
                  and not os.path.exists(out) and r.stdout == "",
                  "%s, %s: exit 2 naming %s and %s, nothing written (exit %d: %s)"
                  % (cmd, name, where, key, r.returncode, r.stderr))
    # the work limit counts cases x (samples + 1) per evaluation
    text = VEHICLE + "excitation = { coherent = true; };\n" + SERVICE + optimize_section("envelope_max", FREQ, 60)
    path = write(tmp, "work.cfg", text)
    plain_run = run("tune", path, "--max-work", "0.3", "--quiet")
    r = run("tune", path, "--max-work", "0.3", "--output", out, "--set", "optimize.robust=true")
    check(plain_run.returncode == 0, "work: the nominal tune fits 0.3 s (%s)" % plain_run.stderr)
    check(r.returncode == 2 and "scatter.samples" in r.stderr and path in r.stderr and not os.path.exists(out),
          "work: the robust tune (2 cases x 9 evaluations each) is refused: exit %d %s" % (r.returncode, r.stderr))


with tempfile.TemporaryDirectory() as tmp:
    envelope = ["envelope_max", "peak1", "peak2", "weighted", "peak_max"]
    comfort = ["sperling_max", "wb_rms_max", "wk_rms_max", "stroke_max_mm"]
    five = ["optimize", "tune", "pareto", "whatif", "whatif --optimize", "sweep"]
    nominal_identity(tmp, ["envelope_max"], five, False, 30, "zero scatter", ZERO_SCATTER % "p95")
    nominal_identity(tmp, ["envelope_max"], ["optimize", "pareto"], False, 40, "auto", ZERO_SCATTER % "mean",
                     variables=TWO, global_alg="auto")
    nominal_identity(tmp, envelope, ["tune"], False, 30, "zero scatter", ZERO_SCATTER % "mean+2std")
    nominal_identity(tmp, envelope, ["tune"], False, 30, "one case", ONE_CASE)
    nominal_identity(tmp, comfort, ["tune"], True, 8, "one case", ONE_CASE)
    nominal_identity(tmp, ["sperling_max"], five, True, 6, "zero scatter", ZERO_SCATTER % "p90")
    brute_force(tmp)
    threads(tmp)
    service_limits_in_every_case(tmp)
    bad_input(tmp)

sys.exit(finish())
