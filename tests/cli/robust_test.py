#!/usr/bin/python3
"""eqtune robust (interface spec §5) against independent computations:

- every sample of `eqtune robust --format json` on each shipped robust problem, reproduced by
  `eqtune peaks PROBLEM.cfg --set ...` with its case's "set" and its "values" (all samples,
  the same numbers exactly);
- the quantiles, the mean, the standard deviation and every scatter.statistic against NumPy on
  the same samples (exactly: the library sums pairwise and interpolates as NumPy does);
- the sensitivity ranking against Spearman's rank correlation computed here;
- zero scatter and one case: robust = nominal = `eqtune peaks`, bit for bit;
- --threads 2 gives the bytes of --threads 1; bad input exits 2 with nothing written; the
  work limit counts samples x cases.

    robust_test.py EQTUNE SOURCE_DIR     (needs /usr/bin/python3 with python3-numpy)
"""
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import check, finish  # noqa: E402

EQTUNE, SRC = sys.argv[1], sys.argv[2]
PROBLEMS = [os.path.join(SRC, "problems", "paper-robust.cfg"),
            # the comfort kinds per sample, under the track at three speeds
            os.path.join(SRC, "problems", "paper-comfort-robust.cfg"),
            # mounts stated by frequency and by stiffness, a rigid unit, a shared case factor
            os.path.join(SRC, "tests", "data", "good", "robust-stiffness.cfg")]
# a sample's comfort kinds in `eqtune comfort`'s document: its worst values, the largest stroke
COMFORT_KINDS = {"sperling_max": lambda w: w["worst"]["sperling_wz"]["value"],
                 "wb_rms_max": lambda w: w["worst"]["wb_rms_m_s2"]["value"],
                 "wk_rms_max": lambda w: w["worst"]["wk_rms_m_s2"]["value"],
                 "stroke_max_mm": lambda w: max(max(m["stroke_mm"]) for m in w["mounts"])}


def run(*args):
    return subprocess.run([EQTUNE, *args], capture_output=True, text=True)


def robust_json(path, *extra):
    r = run("robust", path, "--format", "json", "--quiet", *extra)
    if r.returncode != 0:
        print(r.stderr)
        raise SystemExit("robust failed on " + path)
    return json.loads(r.stdout), r.stdout


def kind_values(peaks):
    """envelope_max, peak1, peak2 as the objective kinds count them (a missing peak is
    envelope_max)."""
    e = peaks["envelope_max"]
    return {"envelope_max": e,
            "peak1": peaks["peak1"]["value"] if peaks["peak1"] else e,
            "peak2": peaks["peak2"]["value"] if peaks["peak2"] else e}


def document(command, path, sets):
    """The JSON document of `eqtune COMMAND PATH --set ...`, or None (the message printed)."""
    args = [command, path, "--format", "json", "--quiet"]
    for s in sets:
        args += ["--set", s]
    r = run(*args)
    if r.returncode != 0:
        print(r.stderr)
        return None
    return json.loads(r.stdout)


def peaks_of(path, sets):
    doc = document("peaks", path, sets)
    return kind_values(doc) if doc is not None else None


def comfort_of(path, sets):
    """The comfort kinds of the vehicle with the sets, from `eqtune comfort`."""
    w = document("comfort", path, sets)
    return {k: f(w) for k, f in COMFORT_KINDS.items()} if w is not None else None


def ranks(x):
    """average ranks (1-based), ties sharing the mean of their positions"""
    x = np.asarray(x)
    order = np.argsort(x, kind="stable")
    r = np.empty(len(x))
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and x[order[j + 1]] == x[order[i]]:
            j += 1
        r[order[i:j + 1]] = (i + j) / 2.0 + 1.0
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    if np.all(ra == ra[0]) or np.all(rb == rb[0]):
        return None
    return float(np.corrcoef(ra, rb)[0, 1])


def test_samples_reproduced(path):
    doc, _ = robust_json(path)
    name = os.path.basename(path)
    n = doc["samples"]
    check(n >= 2 and all(len(c["samples"]) == n for c in doc["cases"]), f"{name}: {n} samples per case")
    for c in doc["cases"]:
        # the nominal: the case's set alone
        got = peaks_of(path, c["set"])
        check(got is not None and all(got[k] == c["nominal"][k] for k in got),
              f"{name}: case {c['name']}: nominal = eqtune peaks --set {c['set']}")
        bad = []
        for i, s in enumerate(c["samples"]):
            sets = list(c["set"]) + [f"{k}={v!r}" for k, v in s["values"].items()]
            got = peaks_of(path, sets)
            if got is None or any(got[k] != s[k] for k in got):
                bad.append((i, got, {k: s[k] for k in ("envelope_max", "peak1", "peak2")}))
        check(not bad, f"{name}: case {c['name']}: all {n} samples reproduced exactly by eqtune peaks --set")
        for b in bad[:3]:
            print("  sample", b)
        if "sperling_max" in c["samples"][0]:
            # the comfort kinds of every sample, by eqtune comfort of the same vehicle
            bad = []
            for i, s in enumerate(c["samples"]):
                sets = list(c["set"]) + [f"{k}={v!r}" for k, v in s["values"].items()]
                got = comfort_of(path, sets)
                if got is None or any(got[k] != s[k] for k in got):
                    bad.append((i, got, {k: s[k] for k in COMFORT_KINDS}))
            check(not bad, f"{name}: case {c['name']}: the comfort kinds of all {n} samples reproduced "
                           "exactly by eqtune comfort --set")
            for b in bad[:3]:
                print("  sample", b)
        # each value is the case's value times the factor (the case's set, else the file's)
        base = {}
        for e in c["set"]:
            k, v = e.split("=", 1)
            base[k] = float(v)
        ok = True
        for s in c["samples"]:
            for k, f in s["factors"].items():
                if k in base:
                    ok &= s["values"][k] == base[k] * f
        check(ok, f"{name}: case {c['name']}: a set value times its factor is the sample's value")
    return doc


def test_statistics(path, doc):
    name = os.path.basename(path)
    for c in doc["cases"]:
        for kind, q in c["quantiles"].items():
            x = np.array([s[kind] for s in c["samples"]])
            want = {"min": float(np.min(x)), "p05": float(np.quantile(x, 0.05)),
                    "p50": float(np.quantile(x, 0.5)), "p95": float(np.quantile(x, 0.95)),
                    "max": float(np.max(x)), "mean": float(np.mean(x)), "std": float(np.std(x, ddof=1))}
            diff = {k: (q[k], want[k]) for k in want if q[k] != want[k]}
            check(not diff, f"{name}: case {c['name']}: {kind}'s quantiles, mean and std equal NumPy's exactly")
            if diff:
                print("  ", diff)
        # the sensitivity ranking
        kind = doc["objective"]
        y = [s[kind] for s in c["samples"]]
        sens = c["sensitivity"]
        ok = len(sens) == len(c["samples"][0]["factors"])
        for e in sens:
            r = spearman([s["factors"][e["parameter"]] for s in c["samples"]], y)
            ok &= (r is None and e["spearman"] is None) or (r is not None and abs(r - e["spearman"]) <= 1e-12)
        mags = [abs(e["spearman"]) for e in sens if e["spearman"] is not None]
        check(ok, f"{name}: case {c['name']}: Spearman of each factor with {kind} as computed here")
        check(mags == sorted(mags, reverse=True), f"{name}: case {c['name']}: ranked by magnitude")
    # every statistic: the robust value against NumPy on the samples (the same for any statistic)
    stats = {"mean": lambda x: np.mean(x), "max": lambda x: np.max(x)}
    for p in (50, 90, 95, 99):
        stats[f"p{p}"] = (lambda q: lambda x: np.quantile(x, q))(p / 100)
    for k in (1, 2, 3):
        stats[f"mean+{k}std"] = (lambda k: lambda x: np.mean(x) + k * np.std(x, ddof=1))(k)
    for stat, fn in stats.items():
        d, _ = robust_json(path, "--set", f"scatter.statistic=\"{stat}\"")
        ok = d["statistic"] == stat
        worst = None
        for c, c0 in zip(d["cases"], doc["cases"]):
            ok &= c["samples"] == c0["samples"]  # common random numbers: same samples
            for kind in c["robust"]:
                x = np.array([s[kind] for s in c["samples"]])
                ok &= c["robust"][kind] == float(fn(x))
            v = c["robust"][d["objective"]]
            worst = v if worst is None else max(worst, v)
        check(ok, f"{name}: statistic {stat}: every case's robust values equal NumPy's on the samples")
        check(d["value"] == worst, f"{name}: statistic {stat}: the value is the worst case")


def test_zero_scatter():
    zero = ('scatter.parameters=( { target = "*.frequency_Hz"; distribution = "normal"; relative = 0.0; }, '
            '{ target = "body.mass_kg"; distribution = "uniform"; relative = 0.0; } )')
    path = os.path.join(SRC, "problems", "paper-tune.cfg")
    for stat in ("mean", "p95", "mean+3std", "max"):
        d, _ = robust_json(path, "--set", zero, "--set", f"scatter.statistic=\"{stat}\"", "--set", "scatter.samples=5")
        c = d["cases"][0]
        want = peaks_of(path, [])
        check(len(d["cases"]) == 1 and c["name"] == "nominal" and d["samples"] == 5,
              f"zero scatter ({stat}): one case, 5 samples")
        check(all(c["nominal"][k] == want[k] and c["robust"][k] == want[k] for k in want),
              f"zero scatter ({stat}): robust = nominal = eqtune peaks, bit for bit, every kind")
        check(all(f == 1.0 for s in c["samples"] for f in s["factors"].values()), f"zero scatter ({stat}): factors 1")
        check(d["value"] == want["envelope_max"], f"zero scatter ({stat}): the value is envelope_max's nominal")
    # no scatter at all: the nominal values, no samples
    d, _ = robust_json(path)
    c = d["cases"][0]
    want = peaks_of(path, [])
    check(d["samples"] == 0 and c["samples"] == [] and all(c["robust"][k] == want[k] for k in want),
          "no scatter: robust = nominal = eqtune peaks")


def test_threads_and_errors(path, doc):
    count = (doc["samples"] + 1) * len(doc["cases"])
    _, one = robust_json(path, "--threads", "1")
    _, two = robust_json(path, "--threads", "2")
    check(one == two, "--threads 2 writes the bytes of --threads 1")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.json")
        bad = os.path.join(SRC, "tests", "data", "bad", "scatter-unknown-statistic.cfg")
        r = run("robust", bad, "--output", out)
        check(r.returncode == 2 and r.stdout == "" and not os.path.exists(out),
              "a bad scatter: exit 2, nothing written")
        check("scatter-unknown-statistic.cfg:51: scatter.statistic" in r.stderr and r.stderr.count("\n") == 1,
              "a bad scatter: one message naming the file, line and key")
        r = run("robust", path, "--set", "scatter.samples=1", "--output", out)
        check(r.returncode == 2 and not os.path.exists(out) and "scatter.samples" in r.stderr,
              "--set scatter.samples=1: exit 2 naming the key")
        # a limit between the estimate of a single evaluation (which every command checks first,
        # counted from a timed solve) and that of the robust run (one evaluation timed, times the
        # count): the two estimates come from different timings, so the limit steps down from ten
        # times the single one until the run is refused, and the refusal must then count
        # (samples + 1) x cases evaluations
        one = run("peaks", path, "--max-work", "1e-12")
        m = re.search(r"found work of about ([0-9.e+-]+) s", one.stderr)
        check(m is not None, "peaks --max-work 1e-12 states the work of one evaluation")
        refusal = None
        for factor in (10.0, 5.0, 3.0, 2.0, 1.5, 1.2):
            limit = repr(factor * float(m.group(1))) if m else "0.001"
            r = run("robust", path, "--max-work", limit, "--output", out)
            if r.returncode == 2 and "scatter.samples and cases" in r.stderr:
                refusal = r
                break
            check((r.returncode == 0 and os.path.exists(out))
                  or (r.returncode == 2 and "analysis.step_Hz" in r.stderr and not os.path.exists(out)),
                  "--max-work %s: the run is made or refused as a single evaluation (%s)" % (limit, r.stderr.strip()))
            if os.path.exists(out):
                os.remove(out)
        check(refusal is not None and not os.path.exists(out) and f"{count} evaluations" in refusal.stderr,
              f"the work limit counts (samples + 1) x cases = {count} evaluations")
        if refusal is None or f"{count} evaluations" not in refusal.stderr:
            print("  ", refusal.stderr.strip() if refusal else "never refused")
    # the table
    r = run("robust", path)
    check(r.returncode == 0 and all(c["name"] in r.stdout for c in doc["cases"]) and "value = " in r.stdout,
          "the table names the cases and the value")


for path in PROBLEMS:
    doc = test_samples_reproduced(path)
    test_statistics(path, doc)
    test_threads_and_errors(path, doc)
test_zero_scatter()
sys.exit(finish())
