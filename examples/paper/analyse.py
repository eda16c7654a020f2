#!/usr/bin/env python3
"""analyse.py FIG DIR: reduce what eqtune wrote into DIR/raw/ to DIR/summary.json, the numbers
that docs/studies.md quotes and check_trends.py asserts (FIG is fig02 ... fig11).

Python 3 standard library only.  Peaks of a response at one point (Figures 2-5) are found here
(paperdata.local_maxima: grid maxima refined by a parabola); envelope peaks (Figures 6-11) are
eqtune's own (`eqtune peaks`, `sweep`), copied, not recomputed.
"""
import glob
import os
import sys

import paperdata as P


def pk(p):
    return None if p is None else {"frequency_Hz": p[0], "value": p[1]}


def epk(p):
    """An eqtune peak object, trimmed."""
    if p is None:
        return None
    return {k: p[k] for k in ("frequency_Hz", "value", "position_m", "prominence")}


def new_peak(doc):
    """The paper's "new peak" (Figures 7, 8): the most prominent envelope peak strictly
    between eqtune's peak1 and peak2 in frequency, or None."""
    p1, p2 = doc.get("peak1"), doc.get("peak2")
    if not p1 or not p2:
        return None
    mid = [p for p in doc.get("peaks", [])
           if p1["frequency_Hz"] < p["frequency_Hz"] < p2["frequency_Hz"]]
    return epk(max(mid, key=lambda p: p["prominence"])) if mid else None


def raw(d, *parts):
    return os.path.join(d, "raw", *parts)


# --- Figure 2 -------------------------------------------------------------------------------

def fig02(d):
    fs = P.rigid_bending_Hz(d)
    f, m, _ = P.frf_curve(raw(d, "frf_rigid.csv"))
    rigid = P.highest_peak(f, m)
    scan = []
    for path in glob.glob(raw(d, "scan", "frf_feq*.csv")):
        F = float(os.path.basename(path)[len("frf_feq"):-len(".csv")])
        f, m, _ = P.frf_curve(path)
        p1, p2 = P.split_peaks(f, m, fs)
        scan.append({"f_eq_Hz": F, "peak1": pk(p1), "peak2": pk(p2),
                     "local_maxima": [pk(p) for p in P.local_maxima(f, m)]})
    scan.sort(key=lambda r: r["f_eq_Hz"])

    full = [r for r in scan if r["peak1"] and r["peak2"]]
    Fs = [r["f_eq_Hz"] for r in full]
    v1 = [r["peak1"]["value"] for r in full]
    v2 = [r["peak2"]["value"] for r in full]
    i1 = min(range(len(v1)), key=lambda i: v1[i])
    diff = [b - a for a, b in zip(v1, v2)]
    cross = P.crossings(Fs, diff, 0.0)
    worst = [max(a, b) for a, b in zip(v1, v2)]
    iw = min(range(len(worst)), key=lambda i: worst[i])
    modes8 = P.read_json(raw(d, "modes_8Hz.json"))["frequencies_Hz"]
    modesr = P.read_json(raw(d, "modes_rigid.json"))["frequencies_Hz"]
    summary = {
        "source": "raw/frf_rigid.csv, raw/scan/frf_feq*.csv (centre FRF, 12.5 m), "
                  "raw/modes_*.json",
        "f_split_Hz": fs,
        "modes_rigid_Hz": modesr[:7],
        "modes_8Hz_Hz": modes8[:10],
        "rigid": pk(rigid),
        "scan": scan,
        "peak1_min": {"f_eq_Hz": Fs[i1], "value": v1[i1]},
        "peak2_minus_peak1_sign_changes_f_eq_Hz": [c[0] for c in cross],
        "max_of_peaks_min": {"f_eq_Hz": Fs[iw], "value": worst[iw]},
    }
    P.write_json(os.path.join(d, "summary.json"), summary)
    P.write_csv(os.path.join(d, "peaks_vs_feq.csv"),
                ["f_eq_Hz", "peak1_Hz", "peak1", "peak2_Hz", "peak2"],
                [[r["f_eq_Hz"],
                  r["peak1"]["frequency_Hz"] if r["peak1"] else None,
                  r["peak1"]["value"] if r["peak1"] else None,
                  r["peak2"]["frequency_Hz"] if r["peak2"] else None,
                  r["peak2"]["value"] if r["peak2"] else None] for r in scan])


# --- Figure 3 -------------------------------------------------------------------------------

def fig03(d):
    rows = P.read_csv(raw(d, "frf_components.csv"))
    items = {}
    for r in rows:
        it = items.setdefault(r["item"], {"x_m": r["x_m"], "f": [], "mag": [], "ph": []})
        it["f"].append(r["frequency_Hz"])
        it["mag"].append(r["magnitude"])
        it["ph"].append(r["phase_deg"])
    body = items["body"]
    pts = P.frf_curves(raw(d, "frf_points.csv"))
    body_at = {body["x_m"]: (body["f"], body["mag"], body["ph"])}
    body_at.update(pts)
    f = body["f"]
    mx = sorted(P.local_maxima(f, body["mag"]), key=lambda p: -p[1])[:2]
    p1, p2 = sorted(mx)
    mins = [p for p in P.local_minima(f, body["mag"]) if p1[0] < p[0] < p2[0]]
    anti = min(mins, key=lambda p: p[1]) if mins else None

    out = {"source": "raw/frf_components.csv, raw/frf_points.csv (f_eq = 8 Hz)",
           "body_centre_peak1": pk(p1), "body_centre_peak2": pk(p2),
           "body_centre_antiresonance": pk(anti),
           "body_centre_at_8Hz": P.interp(8.0, f, body["mag"]), "units": {}}
    for name in ("eq1", "eq2", "eq3"):
        u = items[name]
        bf, bm, bph = body_at[u["x_m"]]
        dph = [P.wrap180(a - b) for a, b in zip(u["ph"], bph)]
        absd = [abs(v) for v in dph]
        c90 = [c[0] for c in P.crossings(f, absd, 90.0) if p1[0] < c[0] < p2[0]]
        out["units"][name] = {
            "position_m": u["x_m"],
            "phase_difference_at_peak1_deg": P.interp(p1[0], f, dph),
            "phase_difference_at_peak2_deg": P.interp(p2[0], f, dph),
            "phase_difference_crosses_90deg_Hz": c90,
            "magnitude_ratio_at_peak1": P.interp(p1[0], f, u["mag"]) / P.interp(p1[0], f, bm),
            "magnitude_ratio_at_peak2": P.interp(p2[0], f, u["mag"]) / P.interp(p2[0], f, bm),
        }
    # where the body-centre phase turns fastest between the two peaks (unwrapped)
    ph = list(body["ph"])
    for i in range(1, len(ph)):
        while ph[i] - ph[i - 1] > 180:
            ph[i] -= 360
        while ph[i] - ph[i - 1] < -180:
            ph[i] += 360
    best = None
    for i in range(1, len(f)):
        if p1[0] < f[i] < p2[0]:
            rate = abs(ph[i] - ph[i - 1]) / (f[i] - f[i - 1])
            if best is None or rate > best[1]:
                best = (0.5 * (f[i] + f[i - 1]), rate)
    out["body_centre_fastest_phase_change"] = {"frequency_Hz": best[0], "deg_per_Hz": best[1]}
    zf, zm, _ = P.frf_curve(raw(d, "frf_centre_zeta0.005.csv"))
    zmax = sorted(sorted(P.local_maxima(zf, zm), key=lambda p: -p[1])[:2])
    zmin = [p for p in P.local_minima(zf, zm) if zmax[0][0] < p[0] < zmax[-1][0]]
    out["body_centre_antiresonance_mount_damping_0.005"] = pk(min(zmin, key=lambda p: p[1])
                                                             if zmin else None)
    P.write_json(os.path.join(d, "summary.json"), out)


# --- Figure 4 -------------------------------------------------------------------------------

def fig04(d):
    fs = P.rigid_bending_Hz(d)
    rigid, elastic = [], []
    for M in range(1, 8):
        f, m, _ = P.frf_curve(raw(d, "frf_rigid_m%d.csv" % M))
        rigid.append({"m_eq2_t": M, "peak": pk(P.highest_peak(f, m))})
        f, m, _ = P.frf_curve(raw(d, "frf_elastic_m%d.csv" % M))
        p1, p2 = P.split_peaks(f, m, fs)
        elastic.append({"m_eq2_t": M, "peak1": pk(p1), "peak2": pk(p2)})
    readings = {"loss_factor (paper.cfg)": {
        "m_eq2_1t": rigid[0]["peak"], "m_eq2_7t": rigid[6]["peak"]}}
    for key, name in (("modal", "modal_ratio 0.015 at 9.235 Hz"), ("300kmh", "300 km/h"),
                      ("accel", "acceleration instead of displacement [m/s^2 per m]")):
        r = {}
        for M in (1, 7):
            f, m, _ = P.frf_curve(raw(d, "readings", "frf_rigid_m%d_%s.csv" % (M, key)))
            r["m_eq2_%dt" % M] = pk(P.highest_peak(f, m))
        readings[name] = r
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/frf_rigid_m*.csv, raw/frf_elastic_m*.csv, raw/readings/ (centre FRF)",
        "f_split_Hz": fs, "rigid": rigid, "elastic": elastic,
        "rigid_peak_by_reading": readings})


# --- Figure 5 -------------------------------------------------------------------------------

def fig05(d):
    fs = P.rigid_bending_Hz(d)
    cases = {}
    for X3 in (10, 4):
        curves = P.frf_curves(raw(d, "frf_eq3_%d.csv" % X3))
        pts = {}
        for x, (f, m, _) in sorted(curves.items(), reverse=True):
            p1, p2 = P.split_peaks(f, m, fs)
            pts["%g" % x] = {"peak1": pk(p1), "peak2": pk(p2),
                             "local_maxima": [pk(p) for p in P.local_maxima(f, m)]}
        cases["eq3_%d" % X3] = pts
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/frf_eq3_10.csv, raw/frf_eq3_4.csv", "f_split_Hz": fs,
        "cases": cases})


# --- Figure 6 -------------------------------------------------------------------------------

def fig06(d):
    curves = P.frf_curves(raw(d, "frf_all.csv"))
    ef, ev, ex = P.envelope(raw(d, "envelope_grid.csv"))
    xs = sorted(curves)
    worst_rel, worst_pos = 0.0, 0
    below = True
    for i, fr in enumerate(ef):
        vals = [curves[x][1][i] for x in xs]
        assert abs(curves[xs[0]][0][i] - fr) < 1e-9, "frequency grids differ"
        mx = max(vals)
        worst_rel = max(worst_rel, abs(mx - ev[i]) / ev[i])
        below = below and all(v <= ev[i] * (1 + 1e-12) for v in vals)
        xarg = xs[vals.index(mx)]
        if abs(xarg - ex[i]) > 1e-6 and abs(mx - ev[i]) > 1e-12 * ev[i]:
            worst_pos += 1
    f, v, pos = P.envelope(raw(d, "envelope.csv"))
    runs = []
    for fr, x in zip(f, pos):
        if runs and runs[-1][2] == x:
            runs[-1][1] = fr
        else:
            runs.append([fr, fr, x])
    at_ends = sum(1 for x in pos if x in (0.0, 25.0)) / len(pos)
    peaks = P.read_json(raw(d, "peaks.json"))
    centre = curves[12.5]
    cmp = []
    for p in peaks["peaks"]:
        cmp.append({"frequency_Hz": p["frequency_Hz"], "envelope": p["value"],
                    "position_m": p["position_m"],
                    "centre_response": P.interp(p["frequency_Hz"], centre[0], centre[1])})
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/frf_all.csv, raw/envelope_grid.csv, raw/envelope.csv, raw/peaks.json",
        "response_points": len(xs), "grid_frequencies": len(ef),
        "envelope_vs_max_of_curves_max_rel_diff": worst_rel,
        "every_curve_below_envelope": below,
        "argmax_position_mismatches": worst_pos,
        "fraction_of_frequencies_envelope_at_body_end": at_ends,
        "envelope_position_runs_Hz_m": [[a, b, x] for a, b, x in runs],
        "peak1": epk(peaks["peak1"]), "peak2": epk(peaks["peak2"]),
        "envelope_max": peaks["envelope_max"], "peaks_vs_centre": cmp})


# --- Figures 7, 8 ---------------------------------------------------------------------------

def env_case(doc):
    return {"peak1": epk(doc["peak1"]), "peak2": epk(doc["peak2"]), "new_peak": new_peak(doc),
            "envelope_max": doc["envelope_max"], "peaks": [epk(p) for p in doc["peaks"]]}


def fig07(d):
    cases = []
    for D in range(0, 9):
        doc = P.read_json(raw(d, "peaks_d%d.json" % D))
        c = {"d_m": D, "eq1_m": 15 + D, "eq3_m": 10 - D}
        c.update(env_case(doc))
        cases.append(c)
    P.write_json(os.path.join(d, "summary.json"),
                 {"source": "raw/peaks_d*.json", "cases": cases})


def fig08(d):
    cases = []
    for X1 in (17, 19, 21):
        for X3 in range(10, 1, -1):
            doc = P.read_json(raw(d, "peaks_x1_%d_x3_%d.json" % (X1, X3)))
            c = {"eq1_m": X1, "eq3_m": X3,
                 "asymmetry_m": abs((X1 - 12.5) - (12.5 - X3))}
            c.update(env_case(doc))
            if c["new_peak"]:
                c["gap_new_minus_peak1_Hz"] = (c["new_peak"]["frequency_Hz"]
                                               - c["peak1"]["frequency_Hz"])
            cases.append(c)
    P.write_json(os.path.join(d, "summary.json"),
                 {"source": "raw/peaks_x1_*_x3_*.json", "cases": cases})


# --- Figures 9-11 ---------------------------------------------------------------------------

def row_peaks(r):
    return {"peak1": epk(r["peak1"]), "peak2": epk(r["peak2"]),
            "envelope_max": r["envelope_max"]}


def fig09(d):
    doc = P.read_json(raw(d, "sweep.json"))
    assert doc["variables"] == ["eq1.position_m", "eq3.position_m"], doc["variables"]
    grid = []
    for r in doc["rows"]:
        g = {"eq1_m": r["values"][0], "eq3_m": r["values"][1]}
        g.update(row_peaks(r))
        grid.append(g)
    look = {(g["eq1_m"], g["eq3_m"]): g for g in grid}
    stats = {}
    for key in ("peak1", "peak2"):
        best = min(grid, key=lambda g: g[key]["value"])
        worst = max(grid, key=lambda g: g[key]["value"])
        stats[key] = {"min": [best["eq1_m"], best["eq3_m"], best[key]["value"]],
                      "max": [worst["eq1_m"], worst["eq3_m"], worst[key]["value"]]}
    # along each line of the grid, moving one unit outward one step at a time: how often
    # does peak1 fall and peak2 rise (the paper's Figure 9 statement)?
    steps = {"peak1_falls": 0, "peak2_rises": 0, "steps": 0}
    for (x1, x3), g in look.items():
        for nb in ((x1 + 1, x3), (x1, x3 - 1)):
            if nb in look:
                steps["steps"] += 1
                steps["peak1_falls"] += look[nb]["peak1"]["value"] < g["peak1"]["value"]
                steps["peak2_rises"] += look[nb]["peak2"]["value"] > g["peak2"]["value"]
    inner = [g for g in grid if g["eq1_m"] <= 21 and g["eq3_m"] >= 4]
    steps_inner = {"peak1_falls": 0, "peak2_rises": 0, "steps": 0}
    for g in inner:
        for nb in ((g["eq1_m"] + 1, g["eq3_m"]), (g["eq1_m"], g["eq3_m"] - 1)):
            if nb in look and nb[0] <= 21 and nb[1] >= 4:
                steps_inner["steps"] += 1
                steps_inner["peak1_falls"] += look[nb]["peak1"]["value"] < g["peak1"]["value"]
                steps_inner["peak2_rises"] += look[nb]["peak2"]["value"] > g["peak2"]["value"]
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/sweep.json", "extremes_eq1_eq3_value": stats,
        "outward_steps_whole_grid": steps,
        "outward_steps_between_bogie_centres": steps_inner, "grid": grid})


def fig10(d):
    grid = []
    for path in sorted(glob.glob(raw(d, "sweep_d*.json"))):
        D = int(os.path.basename(path)[len("sweep_d"):-len(".json")])
        doc = P.read_json(path)
        assert doc["variables"] == ["eq3.mass_kg", "eq1.mass_kg"], doc["variables"]
        m3s = sorted({r["values"][0] for r in doc["rows"]})
        m1s = sorted({r["values"][1] for r in doc["rows"]})
        for r in doc["rows"]:
            i3, i1 = m3s.index(r["values"][0]), m1s.index(r["values"][1])
            g = {"d_m": D, "case": 6 * i3 + i1 + 1, "m_eq3_t": r["values"][0] / 1000,
                 "m_eq1_t": r["values"][1] / 1000}
            g.update(row_peaks(r))
            grid.append(g)
    grid.sort(key=lambda g: (g["d_m"], g["case"]))
    look = {(g["d_m"], g["case"]): g for g in grid}
    ds = sorted({g["d_m"] for g in grid})
    diag = [1, 8, 15, 22, 29, 36]     # balanced cases, m_eq1 = m_eq3 = 0.5 ... 3 t
    balanced = [{"d_m": D,
                 "peak1": [look[D, c]["peak1"]["value"] for c in diag],
                 "peak2": [look[D, c]["peak2"]["value"] for c in diag],
                 "peak2_Hz": [look[D, c]["peak2"]["frequency_Hz"] for c in diag]} for D in ds]
    upto6 = [D for D in ds if D <= 6]
    pairs = list(zip(upto6, upto6[1:]))
    mono1 = [c for c in range(1, 37) if all(
        look[b, c]["peak1"]["value"] < look[a, c]["peak1"]["value"] for a, b in pairs)]
    mono2 = [c for c in range(1, 37) if all(
        look[b, c]["peak2"]["value"] > look[a, c]["peak2"]["value"] for a, b in pairs)]
    middle = [[g["d_m"], g["case"], g["peak2"]["frequency_Hz"]] for g in grid
              if g["peak2"] and g["peak2"]["frequency_Hz"] < 9.5]
    P.write_grid(os.path.join(d, "grid.csv"), ["d_m", "case", "m_eq3_t", "m_eq1_t"], grid)
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/sweep_d*.json; every grid point in grid.csv", "balanced_cases": balanced,
        "cases_peak1_falling_in_d_0_to_6": mono1, "cases_peak2_rising_in_d_0_to_6": mono2,
        "peak2_is_middle_peak_d_case_Hz": middle})


def intervals(fs, vals, level):
    """Sub-intervals of [fs[0], fs[-1]] where vals < level (None counts as below: the peak has
    vanished), ends located by linear interpolation between grid points."""
    below = [v is None or v < level for v in vals]
    out, start = [], None
    for i, b in enumerate(below):
        if b and start is None:
            if i == 0:
                start = fs[0]
            else:
                a, c = vals[i - 1], vals[i]
                start = (fs[i] if c is None else
                         fs[i - 1] + (a - level) / (a - c) * (fs[i] - fs[i - 1]))
        if not b and start is not None:
            a, c = vals[i - 1], vals[i]
            end = (fs[i - 1] if a is None else
                   fs[i - 1] + (a - level) / (a - c) * (fs[i] - fs[i - 1]))
            out.append([start, end])
            start = None
    if start is not None:
        out.append([start, fs[-1]])
    return out


def fig11(d):
    base = P.read_json(raw(d, "peaks_baseline.json"))
    b1, b2 = base["peak1"]["value"], base["peak2"]["value"]
    grid, ranges = [], []
    for path in sorted(glob.glob(raw(d, "sweep_d*.json"))):
        D = int(os.path.basename(path)[len("sweep_d"):-len(".json")])
        doc = P.read_json(path)
        rig = P.read_json(raw(d, "rigid_d%d.json" % D))
        rigid = {r["values"][0] / 1000: r["envelope_max"] for r in rig["rows"]}
        assert doc["variables"] == ["eq1,eq3.mass_kg", "*.frequency_Hz"], doc["variables"]
        by_mass = {}
        for r in doc["rows"]:
            g = {"d_m": D, "m_side_t": r["values"][0] / 1000, "f_eq_Hz": r["values"][1]}
            g.update(row_peaks(r))
            grid.append(g)
            by_mass.setdefault(g["m_side_t"], []).append(g)
        for m, rows in sorted(by_mass.items()):
            rows.sort(key=lambda g: g["f_eq_Hz"])
            fs = [g["f_eq_Hz"] for g in rows]
            v1 = [P.peak_value(g["peak1"]) for g in rows]
            v2 = [P.peak_value(g["peak2"]) for g in rows]
            i1 = min(range(len(v1)), key=lambda i: v1[i])
            ie = min(range(len(rows)), key=lambda i: rows[i]["envelope_max"])
            ranges.append({
                "d_m": D, "m_side_t": m,
                "peak1_below_baseline_Hz": intervals(fs, v1, b1),
                "peak2_below_baseline_Hz": intervals(fs, v2, b2),
                "rigid_envelope_max": rigid[m],
                "peak1_below_rigid_Hz": intervals(fs, v1, rigid[m]),
                "peak2_below_rigid_Hz": intervals(fs, v2, rigid[m]),
                "peak1_min": {"f_eq_Hz": fs[i1], "value": v1[i1]},
                "envelope_max_min": {"f_eq_Hz": fs[ie], "value": rows[ie]["envelope_max"]},
                "peak2_missing_from_Hz": next((f for f, v in zip(fs, v2) if v is None), None),
                "peak2_monotone_decreasing": all(
                    b is None or (a is not None and b <= a) for a, b in zip(v2, v2[1:])),
            })
    grid.sort(key=lambda g: (g["d_m"], g["m_side_t"], g["f_eq_Hz"]))
    ranges.sort(key=lambda r: (r["d_m"], r["m_side_t"]))
    P.write_grid(os.path.join(d, "grid.csv"), ["d_m", "m_side_t", "f_eq_Hz"], grid)
    P.write_json(os.path.join(d, "summary.json"), {
        "source": "raw/sweep_d*.json, raw/rigid_d*.json, raw/peaks_baseline.json; every grid "
                  "point in grid.csv",
        "baseline": {"peak1": epk(base["peak1"]), "peak2": epk(base["peak2"])},
        "ranges": ranges})


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    fig, d = sys.argv[1], sys.argv[2]
    globals()[fig](d)


if __name__ == "__main__":
    main()
