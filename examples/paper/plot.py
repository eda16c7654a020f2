#!/usr/bin/env python3
"""plot.py FIG DIR: draw DIR/FIG.svg and DIR/FIG.pdf from the data in DIR (FIG is fig02 ... fig11).

matplotlib from Debian (apt-get install python3-matplotlib; scripts/setup installs it). When the
python3 that runs this script has no matplotlib but /usr/bin/python3 has (a pyenv or venv
python first on PATH), the script runs itself again under /usr/bin/python3.

Line plots put their legends outside the axes, so that no legend covers a curve; heat maps
(Figures 9-11) are drawn with imshow (one image per map, nearest-neighbour cells), which has no
seams between cells in SVG or PDF viewers. The outputs are reproducible: no dates in the files,
fixed SVG ids.
"""
import os
import sys

try:
    import matplotlib
except ImportError:
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") and \
            os.path.exists("/usr/bin/python3") and not os.environ.get("PLOT_PY_REEXEC"):
        os.environ["PLOT_PY_REEXEC"] = "1"
        os.execv("/usr/bin/python3", ["/usr/bin/python3", os.path.abspath(__file__)] + sys.argv[1:])
    sys.exit("plot.py: needs matplotlib: apt-get install python3-matplotlib")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paperdata as P  # noqa: E402

plt.rcParams.update({
    "svg.hashsalt": "eqtune-paper",   # fixed ids: the same data give the same file
    "svg.fonttype": "none",           # text stays text (searchable, small)
    "pdf.fonttype": 42,
    "font.size": 9.5,
    "axes.titlesize": 10,
    "axes.titleweight": "bold",
    "axes.titlelocation": "left",
    "axes.grid": True,
    "grid.color": "#e4e4e4",
    "grid.linewidth": 0.7,
    "legend.fontsize": 8.5,
    "legend.framealpha": 0.95,
    "figure.dpi": 100,
})

TAB10 = plt.get_cmap("tab10").colors
VIRIDIS = plt.get_cmap("viridis")
FREQ = "frequency f [Hz]"
DISP = "|H| body displacement / track amplitude [-]"
ENV = "envelope E(f) = max over x of |H(x, f)| [-]"


def family(n, lo=0.0, hi=0.85):
    """n colours along viridis (the pale yellow end left out: it vanishes on white)."""
    return [VIRIDIS(lo + (hi - lo) * i / max(1, n - 1)) for i in range(n)]


def new_figure(w_px, h_px, title):
    fig = plt.figure(figsize=(w_px / 100, h_px / 100), layout="constrained")
    fig.suptitle(title, fontsize=12.5, fontweight="bold")
    return fig


def note(fig, *lines, width=None):
    """Sources and reading notes under the plots, wrapped to the figure's width."""
    import textwrap
    width = width or int(fig.get_figwidth() * 100 / 5.6)
    text = "\n".join(textwrap.fill(line, width) for line in lines)
    fig.supxlabel(text, fontsize=8, color="#555", x=0.01, ha="left")


def legend_below(ax, ncol=3, **kw):
    """The legend under the axes (below the x label), never over the curves."""
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=ncol, **kw)


def legend_right(ax, title=None, **kw):
    """The legend beside the axes, never over the curves."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     title=title, **kw)


def save(fig, d, name):
    for ext, meta in (("svg", {"Date": None}), ("pdf", {"CreationDate": None})):
        path = os.path.join(d, "%s.%s" % (name, ext))
        tmp = path + ".tmp"
        fig.savefig(tmp, format=ext, metadata=meta)
        os.replace(tmp, path)
    plt.close(fig)


def heat(ax, xc, yc, Z, vmin, vmax, cmap=VIRIDIS):
    """Cells centred on xc (columns, evenly spaced) x yc (rows); Z[j][i] for row j, column i;
    None is drawn grey. One image, nearest-neighbour: no seams between cells."""
    A = np.ma.masked_invalid(np.array([[np.nan if v is None else v for v in row] for row in Z],
                                      dtype=float))
    cm = ListedColormap(cmap(np.linspace(0, 1, 256)))
    cm.set_bad("#cccccc")

    def half(c):
        return (c[1] - c[0]) / 2 if len(c) > 1 else 0.5
    extent = (xc[0] - half(xc), xc[-1] + half(xc), yc[0] - half(yc), yc[-1] + half(yc))
    im = ax.imshow(A, origin="lower", extent=extent, aspect="auto", interpolation="nearest",
                   cmap=cm, vmin=vmin, vmax=vmax)
    ax.grid(False)
    return im


def cell_centres(ax, xc, yc, pick, **style):
    """Markers at the centres of the cells (i, j) for which pick(i, j) is true."""
    pts = [(xc[i], yc[j]) for j in range(len(yc)) for i in range(len(xc)) if pick(i, j)]
    if pts:
        ax.plot(*zip(*pts), linestyle="none", **style)


def limits(lo, hi, pad=1.04):
    return (lo, hi * pad)


# --- Figure 2 -------------------------------------------------------------------------------

def scan_files(d):
    import glob
    out = {}
    for path in glob.glob(os.path.join(d, "raw", "scan", "frf_feq*.csv")):
        out[float(os.path.basename(path)[len("frf_feq"):-len(".csv")])] = path
    return out


def fig02(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    files = scan_files(d)
    shown = [F for F in sorted(files) if abs(F / 2 - round(F / 2)) < 1e-9]
    fig = new_figure(980, 860, "Figure 2: effect of the suspension frequency f_eq (all three units)")
    gs = fig.add_gridspec(2, 2, height_ratios=[1.5, 1])
    ax = fig.add_subplot(gs[0, :])
    curves = [P.frf_curve(files[F])[:2] for F in shown]
    rf, rm, _ = P.frf_curve(os.path.join(d, "raw", "frf_rigid.csv"))
    for F, (f, m), c in zip(shown, curves, family(len(shown))):
        ax.plot(f, m, color=c, lw=1.3, label="f_eq = %g Hz" % F)
    ax.plot(rf, rm, color="black", lw=1.7, ls=(0, (8, 3, 2, 3)), label="all units rigid")
    r = s["rigid"]
    ax.plot([r["frequency_Hz"]], [r["value"]], "ko", ms=4)
    ax.annotate("rigid: %.2f Hz, %.3f" % (r["frequency_Hz"], r["value"]),
                (r["frequency_Hz"], r["value"]), xytext=(8, 2), textcoords="offset points")
    top = max(max(rm), max(max(c[1]) for c in curves))
    ax.set(xlim=(0, 25), ylim=limits(0, top), xlabel=FREQ, ylabel=DISP,
           title="(a) displacement FRF at the body centre (12.5 m)")
    legend_right(ax)

    scan = s["scan"]
    F = [x["f_eq_Hz"] for x in scan]
    p1 = [x["peak1"]["value"] if x["peak1"] else np.nan for x in scan]
    p2 = [x["peak2"]["value"] if x["peak2"] else np.nan for x in scan]
    f1 = [x["peak1"]["frequency_Hz"] if x["peak1"] else np.nan for x in scan]
    f2 = [x["peak2"]["frequency_Hz"] if x["peak2"] else np.nan for x in scan]
    bx = fig.add_subplot(gs[1, 0])
    bx.plot(F, p1, "o-", color=TAB10[0], ms=3, lw=1.5, label="first peak")
    bx.plot(F, p2, "o-", color=TAB10[3], ms=3, lw=1.5, label="second peak")
    bx.axhline(r["value"], color="black", lw=1, ls=(0, (8, 3, 2, 3)), label="rigid peak")
    bx.set(xlim=(2, 18), ylim=limits(0, top), xlabel="suspension frequency f_eq [Hz]",
           ylabel="peak of |H| at the centre [-]", title="(b) peak heights")
    legend_below(bx)
    cx = fig.add_subplot(gs[1, 1])
    cx.plot(F, f1, "o-", color=TAB10[0], ms=3, lw=1.5, label="first peak")
    cx.plot(F, f2, "o-", color=TAB10[3], ms=3, lw=1.5, label="second peak")
    cx.axhline(s["f_split_Hz"], color="black", lw=1, ls=(0, (8, 3, 2, 3)),
               label="rigid bending %.3f Hz" % s["f_split_Hz"])
    cx.set(xlim=(2, 18), ylim=limits(0, np.nanmax(f2), 1.05), xlabel="suspension frequency f_eq [Hz]",
           ylabel="peak frequency [Hz]", title="(c) peak frequencies")
    legend_below(cx)
    late = [x for x in scan if x["f_eq_Hz"] > 16.5 and x["peak2"]]
    if late:
        cx.annotate("f_eq > 16.5 Hz: another small bump",
                    (late[0]["f_eq_Hz"], late[0]["peak2"]["frequency_Hz"]), xytext=(-6, -16),
                    textcoords="offset points", ha="right", fontsize=8, color="#555")
    note(fig, "eqtune frf, problems/paper.cfg (Table 2 with ERRATA.md, in-phase wheelsets, loss "
              "factor 0.015); peaks: highest local maximum below / above the rigid first-bending "
              "frequency; data: %s" % os.path.relpath(d, os.path.dirname(d)))
    save(fig, d, "fig02")


# --- Figure 3 -------------------------------------------------------------------------------

def wrapped(f, phase):
    """Phases with a break (NaN) where they jump by more than 180 deg."""
    xs, ys = [], []
    for i, (x, y) in enumerate(zip(f, phase)):
        if i and abs(y - phase[i - 1]) > 180:
            xs.append(np.nan)
            ys.append(np.nan)
        xs.append(x)
        ys.append(y)
    return xs, ys


def fig03(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    rows = P.read_csv(os.path.join(d, "raw", "frf_components.csv"))
    it = {}
    for r in rows:
        c = it.setdefault(r["item"], ([], [], []))
        c[0].append(r["frequency_Hz"])
        c[1].append(r["magnitude"])
        c[2].append(r["phase_deg"])
    fig = new_figure(900, 800, "Figure 3: vibration phase at the equipment suspension frequency 8 Hz")
    a, b = fig.subplots(2, 1, height_ratios=[1, 1.25])
    f = it["body"][0]
    a.plot(f, it["body"][1], color=TAB10[0], lw=1.7, label="car body, centre 12.5 m")
    p1, p2, an = s["body_centre_peak1"], s["body_centre_peak2"], s["body_centre_antiresonance"]
    top = max(it["body"][1]) * 1.05
    for p, text, ha, y in ((p1, "1st peak %.2f Hz", "right", 0.97), (p2, "2nd peak %.2f Hz", "left", 0.97),
                           (an, "minimum %.2f Hz", "left", 0.86)):
        a.axvline(p["frequency_Hz"], color="#888", lw=1, ls=(0, (3, 3)))
        a.text(p["frequency_Hz"] + (-0.08 if ha == "right" else 0.08), top * y,
               text % p["frequency_Hz"], ha=ha, va="top", fontsize=8, color="#555")
    a.axvline(8.0, color=TAB10[3], lw=1, ls=(0, (2, 2)), label="f_eq = 8 Hz")
    a.set(xlim=(3, 16), ylim=(0, top), xlabel=FREQ, ylabel=DISP,
          title="(a) magnitude at the body centre (where eq2 hangs)")
    legend_right(a)
    b.plot(*wrapped(f, it["body"][2]), color=TAB10[0], lw=1.7, label="car body, centre")
    b.plot(*wrapped(f, it["eq2"][2]), color=TAB10[3], lw=1.5, label="equipment eq2")
    diff = [P.wrap180(x - y) for x, y in zip(it["eq2"][2], it["body"][2])]
    b.plot(*wrapped(f, diff), color="black", lw=1.1, ls=(0, (6, 3)), label="eq2 minus body centre")
    b.axvline(8.0, color=TAB10[3], lw=1, ls=(0, (2, 2)))
    for p in (p1, p2, an):
        b.axvline(p["frequency_Hz"], color="#888", lw=1, ls=(0, (3, 3)))
    b.set(xlim=(3, 16), ylim=(-180, 180), yticks=[-180, -90, 0, 90, 180], xlabel=FREQ,
          ylabel="phase [deg]", title="(b) phase of the body (centre) and of the equipment")
    u = s["units"]["eq2"]
    lines = ["eq2 minus body:", "at 1st peak %+.0f deg" % u["phase_difference_at_peak1_deg"],
             "at 2nd peak %+.0f deg" % u["phase_difference_at_peak2_deg"]]
    if u["phase_difference_crosses_90deg_Hz"]:
        lines.append("|diff| = 90 deg at %.2f Hz" % u["phase_difference_crosses_90deg_Hz"][0])
    legend_right(b, title="\n".join(lines))
    note(fig, "eqtune frf --components, problems/paper.cfg (all units elastic at 8 Hz); phases "
              "of the complex displacement per unit track amplitude, z = Re(Z e^{iwt})")
    save(fig, d, "fig03")


# --- Figure 4 -------------------------------------------------------------------------------

def fig04(d):
    fig = new_figure(980, 820, "Figure 4: effect of the mass of the middle unit m_eq2")
    R = {M: P.frf_curve(os.path.join(d, "raw", "frf_rigid_m%d.csv" % M))[:2] for M in range(1, 8)}
    E = {M: P.frf_curve(os.path.join(d, "raw", "frf_elastic_m%d.csv" % M))[:2] for M in range(1, 8)}
    cols = family(7)
    a, b = fig.subplots(2, 1)
    for M, c in zip(range(1, 8), cols):
        a.plot(*R[M], color=c, lw=1.4, label="m_eq2 = %d t" % M)
    a.set(xlim=(3, 25), ylim=limits(0, max(max(v[1]) for v in R.values())), xlabel=FREQ,
          ylabel=DISP, title="(a) every unit rigid: FRF at the centre")
    legend_right(a)
    for M, c in zip(range(1, 8), cols):
        b.plot(*E[M], color=c, lw=1.4, label="m_eq2 = %d t" % M)
    b.plot(*R[7], color="black", lw=1.5, ls=(0, (7, 4)), label="rigid, m_eq2 = 7 t")
    b.set(xlim=(3, 25), ylim=limits(0, max(max(v[1]) for v in list(E.values()) + [R[7]])),
          xlabel=FREQ, ylabel=DISP, title="(b) every unit elastic at 8 Hz: FRF at the centre")
    legend_right(b)
    note(fig, "eqtune frf, problems/paper.cfg with --set equipment.eq2.mass_kg=... (eq1, eq3 1 t); "
              "(a) with every unit --set ...mount=rigid")
    save(fig, d, "fig04")


# --- Figure 5 -------------------------------------------------------------------------------

def fig05(d):
    A = P.frf_curves(os.path.join(d, "raw", "frf_eq3_10.csv"))
    B = P.frf_curves(os.path.join(d, "raw", "frf_eq3_4.csv"))
    fig = new_figure(960, 700, "Figure 5: moving eq3 from 10 m to 4 m, seen at four response points")
    axes = fig.subplots(2, 2).ravel()
    names = [(12.5, "(a) centre, 12.5 m"), (9.0, "(b) 9 m from the left end"),
             (6.0, "(c) 6 m"), (3.0, "(d) 3 m")]
    for ax, (x, t) in zip(axes, names):
        ax.plot(A[x][0], A[x][1], color=TAB10[0], lw=1.5, label="eq3 at 10 m (Table 2)")
        ax.plot(B[x][0], B[x][1], color=TAB10[3], lw=1.5, label="eq3 moved to 4 m")
        ax.set(xlim=(3, 20), ylim=limits(0, max(max(A[x][1]), max(B[x][1]))), xlabel=FREQ,
               ylabel="|H| displacement / track [-]", title=t)
        ax.legend(loc="upper right")
    note(fig, "eqtune frf --at 12.5,9,6,3, problems/paper.cfg (all units elastic at 8 Hz) and "
              "--set equipment.eq3.position_m=4; |H| = body displacement / track amplitude")
    save(fig, d, "fig05")


# --- Figure 6 -------------------------------------------------------------------------------

def fig06(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    curves = P.frf_curves(os.path.join(d, "raw", "frf_all.csv"))
    ef, ev, ex = P.envelope(os.path.join(d, "raw", "envelope.csv"))
    fig = new_figure(960, 560, "Figure 6: response curves of all points and their upper envelope")
    ax = fig.subplots()
    xs = sorted(curves)
    # every point's curve as one collection (light grey), two of them highlighted
    from matplotlib.collections import LineCollection
    ax.add_collection(LineCollection([np.column_stack(curves[x][:2]) for x in xs],
                                     colors="#9a9a9a", linewidths=0.5, alpha=0.55,
                                     label="%d response points, every %g m" % (len(xs), xs[1] - xs[0])))
    for x, c, lab in ((0.0, TAB10[1], "x = 0 m (left end)"), (12.5, TAB10[2], "x = 12.5 m (centre)")):
        ax.plot(curves[x][0], curves[x][1], color=c, lw=1.2, label=lab)
    ax.plot(ef, ev, color="#1f4fd8", lw=2.4, ls=(0, (10, 4, 2, 4)), label="upper envelope")
    for key, dy in (("peak1", 4), ("peak2", 10)):
        p = s[key]
        ax.plot([p["frequency_Hz"]], [p["value"]], "o", color="#1f4fd8", ms=5)
        ax.annotate("%s %.2f Hz, %.3f at x = %g m" % (key, p["frequency_Hz"], p["value"],
                                                       p["position_m"]),
                    (p["frequency_Hz"], p["value"]), xytext=(8, dy), textcoords="offset points",
                    fontsize=8.5)
    ax.set(xlim=(3, 25), ylim=limits(0, max(ev), 1.08), xlabel=FREQ, ylabel=DISP)
    legend_right(ax)   # beside the axes: the old legend box ran over the curves and the frame
    note(fig, "eqtune frf --at (all points, 0.05 Hz grid) and eqtune envelope / peaks (0.01 Hz "
              "grid), problems/paper.cfg (all units elastic at 8 Hz)")
    save(fig, d, "fig06")


# --- Figures 7, 8 ---------------------------------------------------------------------------

def fig07(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    fig = new_figure(960, 560, "Figure 7: envelope as eq1 and eq3 move symmetrically away from the centre")
    ax = fig.subplots()
    envs = [P.envelope(os.path.join(d, "raw", "envelope_d%d.csv" % c["d_m"])) for c in s["cases"]]
    for c, e, col in zip(s["cases"], envs, family(len(envs))):
        ax.plot(e[0], e[1], color=col, lw=1.4,
                label="d = %d m: eq1 %d m, eq3 %d m" % (c["d_m"], c["eq1_m"], c["eq3_m"]))
        pk = [p for p in (c["peak1"], c["peak2"], c["new_peak"]) if p]
        ax.plot([p["frequency_Hz"] for p in pk], [p["value"] for p in pk], "o", color=col, ms=4)
    ax.set(xlim=(3, 20), ylim=limits(0, max(max(e[1]) for e in envs), 1.05), xlabel=FREQ, ylabel=ENV)
    legend_right(ax, title="eq1 = 15+d, eq3 = 10-d")
    note(fig, "eqtune envelope / peaks, problems/paper.cfg with --set equipment.eq1.position_m, "
              "eq3.position_m; dots: peak1, peak2 and the new peak between them")
    save(fig, d, "fig07")


def fig08(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    fig = new_figure(960, 1040, "Figure 8: envelope against the position of eq3, eq1 fixed")
    X3 = list(range(10, 1, -1))
    cols = family(len(X3))
    env = {}
    for X1 in (17, 19, 21):
        for x3 in X3:
            env[X1, x3] = P.envelope(os.path.join(d, "raw", "envelope_x1_%d_x3_%d.csv" % (X1, x3)))
    top = max(max(e[1]) for e in env.values())
    for k, (X1, ax) in enumerate(zip((17, 19, 21), fig.subplots(3, 1, sharey=True))):
        for x3, col in zip(X3, cols):
            e = env[X1, x3]
            ax.plot(e[0], e[1], color=col, lw=1.3, label="eq3 at %d m" % x3)
        for c in s["cases"]:
            if c["eq1_m"] != X1:
                continue
            col = cols[X3.index(c["eq3_m"])]
            pk = [p for p in (c["peak1"], c["peak2"], c["new_peak"]) if p]
            ax.plot([p["frequency_Hz"] for p in pk], [p["value"] for p in pk], "o", color=col, ms=3.5)
        ax.set(xlim=(3, 20), ylim=limits(0, top, 1.05), xlabel=FREQ, ylabel="E(f) [-]",
               title="(%s) eq1 at %d m" % ("abc"[k], X1))
        legend_right(ax)
    note(fig, "eqtune envelope / peaks, problems/paper.cfg with --set equipment.eq1.position_m, "
              "eq3.position_m; E(f) = max over the body of |H(x, f)|; dots: envelope peaks")
    save(fig, d, "fig08")


# --- Figures 9-11 ---------------------------------------------------------------------------

def fig09(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    g = s["grid"]
    x1s = sorted({r["eq1_m"] for r in g})
    x3s = sorted({r["eq3_m"] for r in g})
    look = {(r["eq1_m"], r["eq3_m"]): r for r in g}
    fig = new_figure(1010, 505, "Figure 9: envelope peaks for every position of eq1 and eq3")
    for k, (key, ax) in enumerate(zip(("peak1", "peak2"), fig.subplots(1, 2))):
        Z = [[P.peak_value(look[x1, x3][key]) for x1 in x1s] for x3 in x3s]
        vals = [v for row in Z for v in row if v is not None]
        im = heat(ax, x1s, x3s, Z, min(vals), max(vals))
        vmin, vmax = min(vals), max(vals)
        for j, x3 in enumerate(x3s):
            for i, x1 in enumerate(x1s):
                v = Z[j][i]
                if v is not None:
                    t = (v - vmin) / (vmax - vmin) if vmax > vmin else 0
                    ax.text(x1, x3, "%.3f" % v, ha="center", va="center", fontsize=6.5,
                            color="black" if t > 0.55 else "white")
        ax.set(xticks=x1s, yticks=x3s, xlabel="position of eq1 [m]", ylabel="position of eq3 [m]",
               title="(%s) %s of the envelope [-]" % ("ab"[k], "first peak" if k == 0 else "second peak"))
        fig.colorbar(im, ax=ax, label="%s height [-]" % key)
    note(fig, "sweep.py (eqtune sweep, or eqtune peaks point by point), problems/paper.cfg (all "
              "units elastic at 8 Hz); Table 2 places eq1 at 15 m and eq3 at 10 m (top-left cell); "
              "bogies at 21.5 and 3.5 m",
         "peak1/peak2: the two most prominent envelope peaks, in frequency order (interface spec "
         "section 1)")
    save(fig, d, "fig09")


MIDDLE_HZ = 1.5


def is_middle(peak2, f_eq):
    """True where the spec's peak2 (second most prominent) is the paper's "new" middle peak
    (which appears about 0.3-1.1 Hz above f_eq once the side units are far out) rather than the
    upper half of the split bending resonance (2.7 Hz or more above f_eq for f_eq <= 14 Hz;
    Figure 2): peak2 below f_eq + 1.5 Hz."""
    return peak2 is not None and peak2["frequency_Hz"] < f_eq + MIDDLE_HZ


def fig10(d):
    g = P.read_grid(os.path.join(d, "grid.csv"))
    cases = sorted({r["case"] for r in g})
    ds = sorted({r["d_m"] for r in g})
    look = {(r["d_m"], r["case"]): r for r in g}
    fig = new_figure(1000, 760, "Figure 10: envelope peaks against the mass configuration and the "
                                "symmetric distance d")
    for k, (key, ax) in enumerate(zip(("peak1", "peak2"), fig.subplots(2, 1))):
        Z = [[P.peak_value(look[dd, c][key]) for c in cases] for dd in ds]
        # colour scale over the cells where peak2 is the upper split peak (the few "x" cells
        # are clipped to the top colour)
        vals = [P.peak_value(look[dd, c][key]) for dd in ds for c in cases
                if key == "peak1" or not is_middle(look[dd, c][key], 8.0)]
        im = heat(ax, cases, ds, Z, min(vals), max(vals))
        if key == "peak2":
            cell_centres(ax, cases, ds, lambda i, j: is_middle(look[ds[j], cases[i]]["peak2"], 8.0),
                         marker="x", color="#d00", ms=5, mew=1.3)
        for c in range(7, 36, 6):
            ax.axvline(c - 0.5, color="white", lw=1.5)
        ax.set_xticks(cases)
        ax.set_xticklabels(["%d" % c if c % 6 in (0, 1) else "" for c in cases])
        ax.set_yticks(ds)
        sec = ax.secondary_xaxis("top")
        sec.set_xticks([6 * i3 + 3.5 for i3 in range(6)])
        sec.set_xticklabels(["m_eq3 = %g t" % (0.5 * (i3 + 1)) for i3 in range(6)], fontsize=8.5)
        sec.tick_params(length=0)
        ax.set(ylabel="d [m] (eq1 15+d, eq3 10-d)",
               xlabel="mass case (m_eq1 = 0.5 ... 3 t within each group of six)")
        ax.set_title("(a) first peak of the envelope" if k == 0 else
                     "(b) second peak of the envelope (x: peak2 is the middle peak, colour clipped)",
                     pad=18)
        fig.colorbar(im, ax=ax, label="%s height [-]" % key, extend="max" if key == "peak2" else "neither")
    note(fig, "sweep.py --vary eq3.mass_kg=500:3000:500 --vary eq1.mass_kg=500:3000:500 at each d, "
              "problems/paper.cfg (all units elastic at 8 Hz, eq2 5 t)",
         "x: there the spec's peak2 (second most prominent) is the new middle peak, below 9.5 Hz, "
         "more prominent than the upper split peak near 12 Hz")
    save(fig, d, "fig10")


def fig11(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    g = P.read_grid(os.path.join(d, "grid.csv"))
    ms = sorted({r["m_side_t"] for r in g})
    show = [m for m in ms if m in (0.5, 1.5, 3.0)] or ms[:3]
    fs = sorted({r["f_eq_Hz"] for r in g})
    ds = sorted({r["d_m"] for r in g})
    look = {(r["d_m"], r["m_side_t"], r["f_eq_Hz"]): r for r in g}
    base = s["baseline"]
    fig = new_figure(1140, 730, "Figure 11: envelope peaks against suspension frequency, distance "
                                "and mass (slices at three side-unit masses)")
    axes = fig.subplots(2, len(show), sharex=True, sharey=True, squeeze=False)
    for k, key in enumerate(("peak1", "peak2")):
        vals = [P.peak_value(r[key]) for r in g if r[key] and r["m_side_t"] in show]
        vmin, vmax = 0.0, max(vals)
        b = base[key]["value"]
        for j, m in enumerate(show):
            ax = axes[k][j]
            Z = [[P.peak_value(look[dd, m, f][key]) if (dd, m, f) in look else None for f in fs]
                 for dd in ds]
            im = heat(ax, fs, ds, Z, vmin, vmax)

            def mid(i, jj, m=m):
                return key == "peak2" and is_middle(look[ds[jj], m, fs[i]]["peak2"], fs[i])
            cell_centres(ax, fs, ds, lambda i, jj, Z=Z, b=b, mid=mid:
                         (Z[jj][i] is None or Z[jj][i] < b) and not mid(i, jj),
                         marker="o", ms=3, mfc="white", mec="black", mew=0.4)
            if key == "peak2":
                cell_centres(ax, fs, ds, mid, marker="x", color="#d00", ms=4, mew=1.2)
            ax.set_yticks(ds)
            ax.set_title("(%s) %s, m_eq1 = m_eq3 = %g t" % ("abcdef"[3 * k + j], key, m))
            if k == 1:
                ax.set_xlabel("suspension frequency f_eq [Hz]")
            if j == 0:
                ax.set_ylabel("d [m] (eq1 15+d, eq3 10-d)")
        fig.colorbar(im, ax=list(axes[k]), label="%s height [-]" % key)
    note(fig, "sweep.py --vary eq1,eq3.mass_kg --vary '*.frequency_Hz' at each d, problems/paper.cfg "
              "(f_eq common to all three units)",
         "dots: peak below its value in the paper's initial design (d = 0, 1 t, 8 Hz: peak1 %.3f, "
         "peak2 %.4f); grey: no second peak; x: peak2 is the new middle peak (below f_eq + %.1f Hz)"
         % (base["peak1"]["value"], base["peak2"]["value"], MIDDLE_HZ))
    save(fig, d, "fig11")


def main():
    if len(sys.argv) != 3 or not sys.argv[1].startswith("fig") or sys.argv[1] not in globals():
        sys.exit(__doc__)
    globals()[sys.argv[1]](sys.argv[2])


if __name__ == "__main__":
    main()
