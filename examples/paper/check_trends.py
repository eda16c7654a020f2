#!/usr/bin/env python3
"""check_trends.py [OUTDIR]: assert the trend statements of the paper that eqtune reproduces.

Reads OUTDIR/figNN/summary.json (default: examples/paper/out; written by run-all.sh or the
figNN.sh scripts, full or --quick grids) and checks each statement so that it fails if the
trend reversed.  Statements the model does not reproduce are printed as NOTE lines with the
numbers (docs/studies.md explains why), not asserted.  Prints one PASS/FAIL line per check,
then "N passed, N failed"; exits 1 if any check failed or a summary is missing.

Python 3 standard library only.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paperdata  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = {"passed": 0, "failed": 0}


def check(name, ok, detail):
    RESULTS["passed" if ok else "failed"] += 1
    print("%s %s: %s" % ("PASS" if ok else "FAIL", name, detail))


def note(name, detail):
    print("NOTE %s: %s" % (name, detail))


def load(root, fig):
    path = os.path.join(root, fig, "summary.json")
    try:
        with open(path) as f:
            doc = json.load(f)
        doc["_grid_csv"] = os.path.join(root, fig, "grid.csv")
        return doc
    except (OSError, ValueError) as e:
        check(fig + " summary", False, "cannot read %s: %s" % (path, e))
        return None


def strictly(seq, up):
    return all((b > a) if up else (b < a) for a, b in zip(seq, seq[1:]))


def fmt(seq, f="%.4g"):
    return "[" + ", ".join(f % v for v in seq) + "]"


def v(p):
    return None if p is None else p["value"]


def fq(p):
    return None if p is None else p["frequency_Hz"]


# --- Figure 2 -------------------------------------------------------------------------------

def fig02(s):
    fs, rig = s["f_split_Hz"], s["rigid"]
    check("fig02 rigid peak is the first bending mode",
          abs(rig["frequency_Hz"] - fs) < 0.1,
          "centre peak %.3f Hz, undamped bending mode %.3f Hz" % (rig["frequency_Hz"], fs))
    rows = [r for r in s["scan"] if r["peak1"] and r["peak2"]]
    mid = [r for r in rows if r["f_eq_Hz"] <= 14]
    ok = all(fq(r["peak1"]) < fs < fq(r["peak2"]) and v(r["peak1"]) < v(rig)
             and v(r["peak2"]) < v(rig) for r in mid)
    check("fig02 elastic mounts split the bending peak into two, both below the rigid peak",
          ok and len(mid) >= 5, "f_eq %g-%g Hz: first %.2f-%.2f Hz, second %.2f-%.2f Hz, "
          "highest %.3f < rigid %.3f" % (
              mid[0]["f_eq_Hz"], mid[-1]["f_eq_Hz"], min(fq(r["peak1"]) for r in mid),
              max(fq(r["peak1"]) for r in mid), min(fq(r["peak2"]) for r in mid),
              max(fq(r["peak2"]) for r in mid),
              max(max(v(r["peak1"]), v(r["peak2"])) for r in mid), v(rig)))
    upto16 = [r for r in rows if r["f_eq_Hz"] <= 16]
    f1 = [fq(r["peak1"]) for r in upto16]
    f2 = [fq(r["peak2"]) for r in upto16]
    dips = [b - a for a, b in zip(f1, f1[1:]) if b < a]
    check("fig02 both split frequencies rise with f_eq",
          all(b >= a - 0.01 for a, b in zip(f1, f1[1:])) and f1[-1] - f1[0] > 3
          and strictly(f2, True),
          "first %.2f -> %.2f Hz (largest dip %.3f Hz), second %.2f -> %.2f Hz"
          % (f1[0], f1[-1], -min(dips) if dips else 0.0, f2[0], f2[-1]))
    F = [r["f_eq_Hz"] for r in s["scan"] if r["peak1"]]
    p1 = [v(r["peak1"]) for r in s["scan"] if r["peak1"]]
    i = p1.index(min(p1))
    check("fig02 first peak falls, then rises again",
          0 < i < len(p1) - 1 and 5 <= F[i] <= 9 and strictly(p1[:i + 1], False)
          and strictly(p1[i:], True),
          "first peak %.4f at f_eq %g, minimum %.4f at f_eq %g Hz, %.4f at f_eq %g"
          % (p1[0], F[0], p1[i], F[i], p1[-1], F[-1]))
    p2 = [v(r["peak2"]) for r in upto16]
    check("fig02 second peak falls monotonically (f_eq up to 16 Hz)", strictly(p2, False),
          "%.4f at f_eq %g -> %.5f at f_eq %g Hz" % (p2[0], upto16[0]["f_eq_Hz"], p2[-1],
                                                      upto16[-1]["f_eq_Hz"]))
    sc = s["peak2_minus_peak1_sign_changes_f_eq_Hz"]
    first = rows[0]
    check("fig02 second peak above the first below the crossover, below it above",
          len(sc) == 1 and 6 <= sc[0] <= 9 and v(first["peak2"]) > v(first["peak1"]),
          "one crossover at f_eq = %s Hz (paper: 8 Hz)" % (", ".join("%.2f" % c for c in sc)))
    hi = [r for r in s["scan"] if r["f_eq_Hz"] >= 16]
    check("fig02 at 16-18 Hz the second peak is not obvious, the curve is near the rigid one",
          all((r["peak2"] is None or v(r["peak2"]) < 0.01 * v(r["peak1"]))
              and v(r["peak1"]) > 0.8 * v(rig) for r in hi) and hi,
          "second/first <= %.2g, first/rigid >= %.3f"
          % (max((v(r["peak2"]) or 0) / v(r["peak1"]) for r in hi),
             min(v(r["peak1"]) / v(rig) for r in hi)))
    note("fig02 rigid bending frequency", "eqtune %.3f Hz (centre FRF peak %.3f Hz), paper "
         "9.4 Hz" % (fs, rig["frequency_Hz"]))


# --- Figure 3 -------------------------------------------------------------------------------

def fig03(s):
    u = s["units"]["eq2"]
    check("fig03 body and equipment in phase at the first peak",
          abs(u["phase_difference_at_peak1_deg"]) < 45,
          "eq2 - body %+.1f deg at %.3f Hz" % (u["phase_difference_at_peak1_deg"],
                                               s["body_centre_peak1"]["frequency_Hz"]))
    check("fig03 body and equipment in opposite phase at the second peak",
          abs(u["phase_difference_at_peak2_deg"]) > 135,
          "eq2 - body %+.1f deg at %.3f Hz" % (u["phase_difference_at_peak2_deg"],
                                               s["body_centre_peak2"]["frequency_Hz"]))
    c = u["phase_difference_crosses_90deg_Hz"]
    check("fig03 the phase turns at the suspension frequency (8 Hz)",
          len(c) == 1 and abs(c[0] - 8.0) < 0.25,
          "|eq2 - body| passes 90 deg at %s Hz" % ", ".join("%.3f" % x for x in c))
    z = s["body_centre_antiresonance_mount_damping_0.005"]
    check("fig03 with lightly damped mounts the body centre has its anti-resonance at f_eq",
          z is not None and abs(z["frequency_Hz"] - 8.0) < 0.1
          and z["value"] < 0.2 * s["body_centre_antiresonance"]["value"],
          "mount damping ratio 0.005: %.4f at %.3f Hz" % (z["value"], z["frequency_Hz"])
          if z else "no minimum")
    note("fig03 anti-resonance", "body-centre minimum between the peaks at %.3f Hz (%.4f; "
         "%.4f at 8 Hz); the paper places a sharp one at 8 Hz"
         % (s["body_centre_antiresonance"]["frequency_Hz"],
            s["body_centre_antiresonance"]["value"], s["body_centre_at_8Hz"]))


# --- Figure 4 -------------------------------------------------------------------------------

def fig04(s):
    rf = [fq(r["peak"]) for r in s["rigid"]]
    rv = [v(r["peak"]) for r in s["rigid"]]
    check("fig04a rigid: the bending frequency falls as m_eq2 grows", strictly(rf, False),
          "m_eq2 1..7 t: %s Hz" % fmt(rf, "%.3f"))
    e1 = [v(r["peak1"]) for r in s["elastic"]]
    e2 = [v(r["peak2"]) for r in s["elastic"]]
    f2 = [fq(r["peak2"]) for r in s["elastic"]]
    check("fig04b elastic: the second peak falls as m_eq2 grows", strictly(e2, False),
          "m_eq2 1..7 t: %s" % fmt(e2))
    check("fig04b elastic: the second peak's frequency rises with m_eq2", strictly(f2, True),
          "%s Hz" % fmt(f2, "%.3f"))
    r1, r2 = abs(e1[-1] / e1[0] - 1), abs(e2[-1] / e2[0] - 1)
    check("fig04b elastic: the first peak changes less than the second", r1 < r2,
          "1 -> 7 t: first %+.0f %%, second %+.0f %%" % (100 * (e1[-1] / e1[0] - 1),
                                                       100 * (e2[-1] / e2[0] - 1)))
    check("fig04b both elastic peaks much below the rigid 7 t peak",
          max(e1 + e2) < 0.5 * rv[-1], "highest elastic %.4f, rigid 7 t %.4f"
          % (max(e1 + e2), rv[-1]))
    rd = s["rigid_peak_by_reading"]
    note("fig04a rigid peak height vs m_eq2 (paper: decreases)", "; ".join(
        "%s: %.4f (1 t) -> %.4f (7 t)" % (k, x["m_eq2_1t"]["value"], x["m_eq2_7t"]["value"])
        for k, x in rd.items()))


# --- Figure 5 -------------------------------------------------------------------------------

def fig05(s):
    a, b = s["cases"]["eq3_10"], s["cases"]["eq3_4"]

    def ch(x, k):
        return v(a[x][k]), v(b[x][k])
    p9, q9 = ch("9", "peak1"), ch("9", "peak2")
    check("fig05 at 9 m both peaks rise when eq3 moves 6 m left",
          p9[1] > p9[0] and q9[1] > q9[0],
          "first %.4f -> %.4f, second %.4f -> %.4f" % (p9 + q9))
    p6, q6 = ch("6", "peak1"), ch("6", "peak2")
    check("fig05 at 6 m the first peak falls and the second is insignificant",
          p6[1] < p6[0] and max(q6) < 0.1 * min(p6),
          "first %.4f -> %.4f, second %.4f / %.4f" % (p6 + q6))
    p3, q3 = ch("3", "peak1"), ch("3", "peak2")
    check("fig05 at 3 m the first peak falls and the second rises",
          p3[1] < p3[0] and q3[1] > q3[0],
          "first %.4f -> %.4f, second %.4f -> %.4f" % (p3 + q3))
    check("fig05 one response point does not represent the body",
          (p9[1] - p9[0]) * (p6[1] - p6[0]) < 0,
          "first-peak change: %+.4f at 9 m, %+.4f at 6 m" % (p9[1] - p9[0], p6[1] - p6[0]))
    pc, qc = ch("12.5", "peak1"), ch("12.5", "peak2")
    note("fig05 centre (the paper states nothing)", "first %.4f -> %.4f, second %.4f -> %.4f"
         % (pc + qc))


# --- Figure 6 -------------------------------------------------------------------------------

def fig06(s):
    check("fig06 the envelope is the maximum of all response curves",
          s["envelope_vs_max_of_curves_max_rel_diff"] < 1e-9 and s["every_curve_below_envelope"],
          "%d points x %d frequencies, largest relative difference %.1e"
          % (s["response_points"], s["grid_frequencies"],
             s["envelope_vs_max_of_curves_max_rel_diff"]))
    c = [p for p in s["peaks_vs_centre"]
         if abs(p["frequency_Hz"] - s["peak1"]["frequency_Hz"]) < 1e-9][0]
    check("fig06 the centre point under-represents the first envelope peak",
          c["envelope"] > 2 * c["centre_response"],
          "envelope %.4f (at x = %g m) vs centre %.4f at %.3f Hz"
          % (c["envelope"], c["position_m"], c["centre_response"], c["frequency_Hz"]))


# --- Figures 7, 8 ---------------------------------------------------------------------------

def fig07(s):
    cs = [c for c in s["cases"] if c["d_m"] <= 6]
    p1 = [v(c["peak1"]) for c in cs]
    p2 = [v(c["peak2"]) for c in cs]
    check("fig07 first envelope peak falls as the side units move apart (d 0-6 m)",
          strictly(p1, False), fmt(p1))
    check("fig07 second envelope peak rises as the side units move apart (d 0-6 m)",
          strictly(p2, True), fmt(p2))
    new = [(c["d_m"], c["new_peak"]) for c in cs]
    ok = new[0][1] is None and new[-1][1] is not None and all(
        n is None or v(n) < v(c["peak1"]) for (dd, n), c in zip(new, cs))
    check("fig07 a new peak appears behind the first one, lower than it", ok,
          "; ".join("d=%d: %s" % (dd, "none" if n is None else "%.2f Hz %.4f" % (fq(n), v(n)))
                    for dd, n in new))


def fig08(s):
    ok, det = True, []
    gaps = []
    for X1 in (17, 19, 21):
        cs = {c["eq3_m"]: c for c in s["cases"] if c["eq1_m"] == X1}
        a, b = cs[10], cs[4]
        ok = ok and v(b["peak1"]) < v(a["peak1"]) and v(b["peak2"]) > v(a["peak2"])
        det.append("eq1 %d: first %.3f -> %.3f, second %.4f -> %.4f" % (
            X1, v(a["peak1"]), v(b["peak1"]), v(a["peak2"]), v(b["peak2"])))
        gaps += [(c["asymmetry_m"], X1, c["eq3_m"], c["gap_new_minus_peak1_Hz"])
                 for c in cs.values() if "gap_new_minus_peak1_Hz" in c]
    check("fig08 moving eq3 away (10 -> 4 m) lowers the first peak and raises the second",
          ok, "; ".join(det))
    gaps.sort()
    note("fig08 gap new peak - first peak vs asymmetry (paper: wider when more asymmetric)",
         ", ".join("asym %g (eq1 %d, eq3 %d): %.2f Hz" % g for g in gaps))


# --- Figures 9-11 ---------------------------------------------------------------------------

def fig09(s):
    g = {(r["eq1_m"], r["eq3_m"]): r for r in s["grid"]}
    worst = 0.0
    for (a, b), r in g.items():
        m = g.get((25 - b, 25 - a))
        if m:
            for k in ("peak1", "peak2"):
                worst = max(worst, abs(v(r[k]) - v(m[k])) / v(r[k]))
    check("fig09 mirror symmetry of the vehicle (eq1 a, eq3 b) == (eq1 25-b, eq3 25-a)",
          worst < 1e-6, "largest relative difference %.1e" % worst)
    ok, n = True, 0
    for x3 in range(4, 11):
        if (15, x3) in g and (21, x3) in g:
            n += 1
            ok = ok and v(g[21, x3]["peak1"]) < v(g[15, x3]["peak1"]) \
                and v(g[21, x3]["peak2"]) > v(g[15, x3]["peak2"])
    for x1 in range(15, 22):
        if (x1, 10) in g and (x1, 4) in g:
            n += 1
            ok = ok and v(g[x1, 4]["peak1"]) < v(g[x1, 10]["peak1"]) \
                and v(g[x1, 4]["peak2"]) > v(g[x1, 10]["peak2"])
    check("fig09 moving either side unit outward (to the bogie) lowers peak1, raises peak2",
          ok and n >= 4, "%d rows/columns; corner (15,10): %.3f / %.4f, (21,4): %.3f / %.4f"
          % (n, v(g[15, 10]["peak1"]), v(g[15, 10]["peak2"]), v(g[21, 4]["peak1"]),
             v(g[21, 4]["peak2"])))


def fig10(s):
    grid = paperdata.read_grid(s["_grid_csv"])
    g = {(r["d_m"], r["case"]): r for r in grid}
    ds = sorted({r["d_m"] for r in grid})
    far = 6 if 6 in ds else ds[-1]
    ok1 = all(v(g[far, c]["peak1"]) < v(g[0, c]["peak1"]) for c in range(1, 37))
    ok2 = all(v(g[far, c]["peak2"]) > v(g[0, c]["peak2"]) for c in range(1, 37))
    check("fig10 for every mass case the first peak is lower at d = %d m than at d = 0" % far,
          ok1, "case 1: %.3f -> %.3f, case 36: %.3f -> %.3f" % (
              v(g[0, 1]["peak1"]), v(g[far, 1]["peak1"]), v(g[0, 36]["peak1"]),
              v(g[far, 36]["peak1"])))
    check("fig10 for every mass case the second peak is higher at d = %d m than at d = 0" % far,
          ok2, "case 1: %.4f -> %.4f, case 36: %.4f -> %.4f" % (
              v(g[0, 1]["peak2"]), v(g[far, 1]["peak2"]), v(g[0, 36]["peak2"]),
              v(g[far, 36]["peak2"])))
    diag = [1, 8, 15, 22, 29, 36]
    a1 = [v(g[0, c]["peak1"]) for c in diag]
    a2 = [v(g[0, c]["peak2"]) for c in diag]
    rows_up = all(strictly([v(g[0, 6 * i + j]["peak1"]) for j in range(1, 7)], True)
                  and strictly([v(g[0, 6 * i + j]["peak2"]) for j in range(1, 7)], False)
                  for i in range(6))
    check("fig10 near the centre (d = 0) more mass raises the first peak, lowers the second",
          strictly(a1, True) and strictly(a2, False) and rows_up,
          "balanced cases 1, 8, ..., 36: first %s, second %s; also along m_eq1 in every group"
          % (fmt(a1, "%.3f"), fmt(a2, "%.4f")))
    b1 = [v(g[far, c]["peak1"]) for c in diag]
    b2 = [v(g[far, c]["peak2"]) for c in diag]
    check("fig10 far out (d = %d m) more mass lowers the first peak, raises the second" % far,
          strictly(b1, False) and strictly(b2, True),
          "balanced cases: first %s, second %s" % (fmt(b1, "%.3f"), fmt(b2, "%.4f")))
    g6 = [v(g[far, j]["peak1"]) for j in range(1, 7)]
    note("fig10 d = %d m, m_eq3 = 0.5 t, m_eq1 0.5..3 t (paper: more m_eq1 lowers peak1)" % far,
         fmt(g6, "%.4f"))


def first_upper(iv, lo):
    """Upper end of the interval that starts at the grid's low end."""
    return iv[0][1] if iv and abs(iv[0][0] - lo) < 1e-9 else None


def last_lower(iv, hi):
    return iv[-1][0] if iv and abs(iv[-1][1] - hi) < 1e-9 else None


def fig11(s):
    fs = sorted({r["f_eq_Hz"] for r in paperdata.read_grid(s["_grid_csv"])})
    R = {(r["d_m"], r["m_side_t"]): r for r in s["ranges"]}
    ms = sorted({m for _, m in R})
    U = {k: first_upper(r["peak1_below_baseline_Hz"], fs[0]) for k, r in R.items()}
    L = {k: last_lower(r["peak2_below_baseline_Hz"], fs[-1]) for k, r in R.items()}
    u0 = [U[0, m] for m in ms]
    check("fig11 near the centre only low f_eq (about 7-8 Hz and below) reduce the first peak, "
          "less so with more mass",
          None not in u0 and all(6.5 <= x <= 8.6 for x in u0) and strictly(u0, False),
          "d = 0, side masses %s t: peak1 below the initial design's for f_eq up to %s Hz"
          % (fmt(ms, "%g"), fmt(u0, "%.2f")))
    far = 6 if (6, ms[0]) in R else max(d for d, _ in R)
    u6 = [U[far, m] for m in ms]
    check("fig11 farther out the upper limit rises (to about 10 Hz), more so with more mass",
          None not in u6 and all(a > b for a, b in zip(u6, u0)) and strictly(u6, True)
          and max(u6) >= 9.5,
          "d = %d m: up to %s Hz" % (far, fmt(u6, "%.2f")))
    l0 = [L[0, m] for m in ms]
    l6 = [L[far, m] for m in ms]
    check("fig11 near the centre f_eq from about 8.5 Hz (8 Hz with more mass) reduce the "
          "second peak",
          None not in l0 and 8.0 <= l0[0] <= 8.8 and strictly(l0, False) and l0[-1] < 8.0,
          "d = 0: peak2 below the initial design's from f_eq %s Hz" % fmt(l0, "%.2f"))
    check("fig11 far out the second-peak range starts higher (about 9 Hz)",
          None not in l6 and all(a > b for a, b in zip(l6, l0)) and all(x >= 8.5 for x in l6),
          "d = %d m: from f_eq %s Hz" % (far, fmt(l6, "%.2f")))
    note("fig11 upper end of the second-peak range (paper: 10 Hz near, 12 Hz far)",
         "eqtune: peak2 stays below the initial design's up to the grid's end, %g Hz" % fs[-1])


FIGS = ["fig02", "fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10",
        "fig11"]


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "out")
    for fig in FIGS:
        s = load(root, fig)
        if s is not None:
            try:
                globals()[fig](s)
            except (KeyError, IndexError, TypeError, ValueError, ZeroDivisionError,
                    OSError) as e:
                check(fig + " data", False, "unexpected data: %r" % (e,))
    print("%d passed, %d failed" % (RESULTS["passed"], RESULTS["failed"]))
    sys.exit(1 if RESULTS["failed"] else 0)


if __name__ == "__main__":
    main()
