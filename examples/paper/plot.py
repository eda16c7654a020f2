#!/usr/bin/env python3
"""plot.py FIG DIR: draw DIR/FIG.svg from the data in DIR (FIG is fig02 ... fig11).

A small SVG plotter, Python 3 standard library only (no matplotlib): line plots with several
curves, legends, axes with 1-2-5 ticks and units in the labels, and heat maps (coloured cells
with a colour bar) for Figures 9-11.  Curves are simplified (Ramer-Douglas-Peucker, 0.25 px)
so that the 251 curves of Figure 6 stay a few hundred kB.
"""
import glob
import math
import os
import sys

import paperdata as P

# --- colours --------------------------------------------------------------------------------

TAB10 = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
         "#7f7f7f", "#bcbd22", "#17becf"]
VIRIDIS = ["#440154", "#482475", "#414487", "#355f8d", "#2a788e", "#21918c", "#22a884",
           "#44bf70", "#7ad151", "#bddf26", "#fde725"]


def _rgb(h):
    return tuple(int(h[i:i + 2], 16) for i in (1, 3, 5))


def cmap(t, anchors=VIRIDIS):
    """Colour at t in [0, 1], linear between the anchors."""
    t = min(1.0, max(0.0, t))
    s = t * (len(anchors) - 1)
    i = min(int(s), len(anchors) - 2)
    u = s - i
    a, b = _rgb(anchors[i]), _rgb(anchors[i + 1])
    return "#%02x%02x%02x" % tuple(round(x + u * (y - x)) for x, y in zip(a, b))


def family(n, lo=0.0, hi=0.85):
    """n colours along viridis (the pale yellow end left out: it vanishes on white)."""
    return [cmap(lo + (hi - lo) * i / max(1, n - 1)) for i in range(n)]


# --- ticks ----------------------------------------------------------------------------------

def nice_step(span, n):
    raw = span / max(1, n)
    k = math.floor(math.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if m * 10 ** k >= raw * 0.999:
            return m * 10 ** k
    return 10 ** (k + 1)


def nice_ticks(lo, hi, n=6):
    step = nice_step(hi - lo, n)
    first = math.ceil(lo / step - 1e-9) * step
    ticks, t = [], first
    while t <= hi + 1e-9 * step:
        ticks.append(0.0 if abs(t) < 1e-12 * step else t)
        t += step
    return ticks, step


def tick_label(v, step):
    if step >= 1 and abs(v - round(v)) < 1e-9:
        return "%d" % round(v)
    dec = max(0, -int(math.floor(math.log10(step) + 1e-9)))
    if abs(step * 10 ** dec - round(step * 10 ** dec)) > 1e-6:
        dec += 1
    return "%.*f" % (dec, v)


def nice_limits(lo, hi, n=10, zero=False):
    if zero:
        lo = min(0.0, lo)
    if hi <= lo:
        hi = lo + 1
    step = nice_step(hi - lo, n)
    return math.floor(lo / step + 1e-9) * step, math.ceil(hi / step - 1e-9) * step


# --- simplification -------------------------------------------------------------------------

def simplify(pts, tol=0.25):
    """Ramer-Douglas-Peucker in pixel space (iterative)."""
    if len(pts) < 3:
        return pts
    keep = [False] * len(pts)
    keep[0] = keep[-1] = True
    stack = [(0, len(pts) - 1)]
    while stack:
        a, b = stack.pop()
        (x1, y1), (x2, y2) = pts[a], pts[b]
        dx, dy = x2 - x1, y2 - y1
        nn = math.hypot(dx, dy) or 1e-12
        best, bi = -1.0, -1
        for i in range(a + 1, b):
            x, y = pts[i]
            dist = abs(dy * (x - x1) - dx * (y - y1)) / nn
            if dist > best:
                best, bi = dist, i
        if best > tol:
            keep[bi] = True
            stack.append((a, bi))
            stack.append((bi, b))
    return [p for p, k in zip(pts, keep) if k]


def esc(s):
    return (str(s).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;"))


# --- figure and axes ------------------------------------------------------------------------

FONT = 'font-family="DejaVu Sans, Helvetica, Arial, sans-serif"'


class Figure:
    def __init__(self, width, height, title=None):
        self.w, self.h = width, height
        self.parts = []
        self.defs = []
        self.n_clip = 0
        if title:
            self.text(width / 2, 20, title, size=15, anchor="middle", weight="bold")

    def text(self, x, y, s, size=12, anchor="start", weight="normal", rotate=None,
             color="#222", baseline=None):
        tr = ' transform="rotate(%g %.1f %.1f)"' % (rotate, x, y) if rotate else ""
        bl = ' dominant-baseline="%s"' % baseline if baseline else ""
        self.parts.append('<text x="%.1f" y="%.1f" font-size="%g" text-anchor="%s" '
                          'font-weight="%s" fill="%s"%s%s>%s</text>'
                          % (x, y, size, anchor, weight, color, tr, bl, esc(s)))

    def raw(self, s):
        self.parts.append(s)

    def axes(self, x0, y0, w, h, **kw):
        return Axes(self, x0, y0, w, h, **kw)

    def colorbar(self, x0, y0, w, h, vmin, vmax, label, anchors=VIRIDIS):
        n = 64
        for i in range(n):
            y = y0 + h - (i + 1) * h / n
            self.raw('<rect x="%.1f" y="%.2f" width="%.1f" height="%.2f" fill="%s"/>'
                     % (x0, y, w, h / n + 0.3, cmap((i + 0.5) / n, anchors)))
        self.raw('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" '
                 'stroke="#333" stroke-width="0.8"/>' % (x0, y0, w, h))
        ticks, step = nice_ticks(vmin, vmax, 5)
        for t in ticks:
            y = y0 + h - (t - vmin) / (vmax - vmin) * h
            self.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#333"/>'
                     % (x0 + w, y, x0 + w + 4, y))
            self.text(x0 + w + 6, y + 4, tick_label(t, step), size=10)
        self.text(x0 + w + 48, y0 + h / 2, label, size=11, anchor="middle", rotate=-90)

    def save(self, path):
        head = ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" '
                'viewBox="0 0 %d %d" %s>\n' % (self.w, self.h, self.w, self.h, FONT))
        body = ['<rect width="100%" height="100%" fill="white"/>']
        if self.defs:
            body.append("<defs>" + "".join(self.defs) + "</defs>")
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write(head)
            f.write("\n".join(body + self.parts))
            f.write("\n</svg>\n")
        os.replace(tmp, path)


class Axes:
    def __init__(self, fig, x0, y0, w, h, xlim, ylim, xlabel="", ylabel="", title=None,
                 xticks=None, yticks=None, grid=True, xticklabels=None):
        self.fig, self.x0, self.y0, self.w, self.h = fig, x0, y0, w, h
        self.xlim, self.ylim = xlim, ylim
        self.legend_items = []
        fig.n_clip += 1
        self.clip = "c%d" % fig.n_clip
        fig.defs.append('<clipPath id="%s"><rect x="%.1f" y="%.1f" width="%.1f" '
                        'height="%.1f"/></clipPath>' % (self.clip, x0, y0, w, h))
        xt, xs = xticks if xticks else nice_ticks(*xlim, n=max(3, int(w / 70)))
        yt, ys = yticks if yticks else nice_ticks(*ylim, n=max(3, int(h / 45)))
        for t in xt:
            if not (xlim[0] - 1e-9 <= t <= xlim[1] + 1e-9):
                continue
            x = self.px(t)
            if grid:
                fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#e4e4e4"/>'
                        % (x, y0, x, y0 + h))
            fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#333"/>'
                    % (x, y0 + h, x, y0 + h + 4))
            lab = xticklabels(t) if xticklabels else tick_label(t, xs)
            fig.text(x, y0 + h + 16, lab, size=10, anchor="middle")
        for t in yt:
            if not (ylim[0] - 1e-9 <= t <= ylim[1] + 1e-9):
                continue
            y = self.py(t)
            if grid:
                fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#e4e4e4"/>'
                        % (x0, y, x0 + w, y))
            fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#333"/>'
                    % (x0 - 4, y, x0, y))
            fig.text(x0 - 7, y + 4, tick_label(t, ys), size=10, anchor="end")
        fig.raw('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" '
                'stroke="#333" stroke-width="1"/>' % (x0, y0, w, h))
        if xlabel:
            fig.text(x0 + w / 2, y0 + h + 34, xlabel, size=12, anchor="middle")
        if ylabel:
            fig.text(x0 - 50, y0 + h / 2, ylabel, size=12, anchor="middle", rotate=-90)
        if title:
            fig.text(x0, y0 - 8, title, size=12.5, weight="bold")

    def px(self, x):
        return self.x0 + (x - self.xlim[0]) / (self.xlim[1] - self.xlim[0]) * self.w

    def py(self, y):
        return self.y0 + self.h - (y - self.ylim[0]) / (self.ylim[1] - self.ylim[0]) * self.h

    def line(self, xs, ys, color="#1f77b4", width=1.4, dash=None, label=None, opacity=1.0,
             tol=0.25, wrap=None):
        """A polyline; None values break it, and so do jumps larger than wrap/2 (phases)."""
        segs, cur, prev = [], [], None
        for x, y in zip(xs, ys):
            if y is None or x is None or (isinstance(y, float) and y != y):
                segs.append(cur)
                cur, prev = [], None
                continue
            if wrap and prev is not None and abs(y - prev) > wrap / 2:
                segs.append(cur)
                cur = []
            cur.append((self.px(x), self.py(y)))
            prev = y
        segs.append(cur)
        da = ' stroke-dasharray="%s"' % dash if dash else ""
        op = ' stroke-opacity="%g"' % opacity if opacity < 1 else ""
        for pts in segs:
            pts = simplify(pts, tol)
            if len(pts) < 2:
                continue
            d = " ".join("%.1f,%.1f" % p for p in pts)
            self.fig.raw('<polyline points="%s" fill="none" stroke="%s" stroke-width="%g"%s%s '
                         'stroke-linejoin="round" clip-path="url(#%s)"/>'
                         % (d, color, width, da, op, self.clip))
        if label:
            self.legend_items.append(("line", label, color, width, dash))

    def markers(self, xs, ys, color="#1f77b4", r=2.8, label=None, shape="circle",
                fill=None):
        fill = color if fill is None else fill
        for x, y in zip(xs, ys):
            if y is None:
                continue
            X, Y = self.px(x), self.py(y)
            if not (self.x0 - 1 <= X <= self.x0 + self.w + 1 and
                    self.y0 - 1 <= Y <= self.y0 + self.h + 1):
                continue
            if shape == "circle":
                self.fig.raw('<circle cx="%.1f" cy="%.1f" r="%g" fill="%s" stroke="%s"/>'
                             % (X, Y, r, fill, color))
            else:
                self.fig.raw('<rect x="%.1f" y="%.1f" width="%g" height="%g" fill="%s" '
                             'stroke="%s"/>' % (X - r, Y - r, 2 * r, 2 * r, fill, color))
        if label:
            self.legend_items.append(("marker", label, color, r, shape))

    def vline(self, x, color="#888", dash="3,3", width=1, label=None, text=None, left=False,
              dy=12):
        X = self.px(x)
        self.fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" '
                     'stroke-width="%g" stroke-dasharray="%s"/>'
                     % (X, self.y0, X, self.y0 + self.h, color, width, dash))
        if text:
            self.fig.text(X - 3 if left else X + 3, self.y0 + dy, text, size=9.5, color="#555",
                          anchor="end" if left else "start")
        if label:
            self.legend_items.append(("line", label, color, width, dash))

    def hline(self, y, color="#888", dash="3,3", width=1, label=None):
        Y = self.py(y)
        self.fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" '
                     'stroke-width="%g" stroke-dasharray="%s"/>'
                     % (self.x0, Y, self.x0 + self.w, Y, color, width, dash))
        if label:
            self.legend_items.append(("line", label, color, width, dash))

    def legend(self, where="upper right", size=10, x=None, y=None, title=None):
        items = self.legend_items
        if not items:
            return
        lh = size + 5
        wmax = max(len(it[1]) for it in items + ([("", title)] if title else []))
        bw = 38 + 0.56 * size * wmax
        bh = lh * (len(items) + (1 if title else 0)) + 8
        if x is None:
            x = self.x0 + self.w - bw - 6 if "right" in where else self.x0 + 6
        if y is None:
            y = self.y0 + 6 if "upper" in where else self.y0 + self.h - bh - 6
        f = self.fig
        f.raw('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="white" '
              'fill-opacity="0.9" stroke="#bbb"/>' % (x, y, bw, bh))
        yy = y + 4 + lh * 0.8
        if title:
            f.text(x + 6, yy, title, size=size, weight="bold")
            yy += lh
        for kind, label, color, a, b in items:
            if kind == "line":
                da = ' stroke-dasharray="%s"' % b if b else ""
                f.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" '
                      'stroke-width="%g"%s/>' % (x + 6, yy - 4, x + 28, yy - 4, color,
                                                 max(a, 1.2), da))
            else:
                f.raw('<circle cx="%.1f" cy="%.1f" r="%g" fill="%s"/>'
                      % (x + 17, yy - 4, a, color))
            f.text(x + 33, yy, label, size=size)
            yy += lh

    def heat(self, xc, yc, Z, vmin, vmax, anchors=VIRIDIS, annotate=None, mark=None,
             mark_shape="dot", cells=True):
        """Cells centred on xc (columns) x yc (rows); Z[j][i] for row j, column i; None is
        drawn hatched grey.  annotate(v) -> text or None; mark(i, j) -> True draws a dot."""
        def edges(c):
            if len(c) == 1:
                return [c[0] - 0.5, c[0] + 0.5]
            e = [c[0] - (c[1] - c[0]) / 2]
            e += [(a + b) / 2 for a, b in zip(c, c[1:])]
            e.append(c[-1] + (c[-1] - c[-2]) / 2)
            return e
        xe, ye = edges(xc), edges(yc)
        f = self.fig
        for j in range(len(yc)):
            for i in range(len(xc)):
                v = Z[j][i]
                X1, X2 = sorted((self.px(xe[i]), self.px(xe[i + 1])))
                Y1, Y2 = sorted((self.py(ye[j]), self.py(ye[j + 1])))
                col = "#cccccc" if v is None else cmap((v - vmin) / (vmax - vmin), anchors)
                if cells:   # 0.4 px overlap hides the seams between cells
                    f.raw('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s" '
                          'clip-path="url(#%s)"/>'
                          % (X1, Y1, X2 - X1 + 0.4, Y2 - Y1 + 0.4, col, self.clip))
                if annotate and v is not None:
                    s = annotate(v)
                    t = (v - vmin) / (vmax - vmin)
                    f.text((X1 + X2) / 2, (Y1 + Y2) / 2 + 3.5, s, size=8.5, anchor="middle",
                           color="#000" if t > 0.55 else "#fff")
                if mark and mark(i, j):
                    cx, cy = (X1 + X2) / 2, (Y1 + Y2) / 2
                    if mark_shape == "x":
                        r = min(3.0, (X2 - X1) / 2.5, (Y2 - Y1) / 2.5)
                        f.raw('<path d="M%.1f %.1fL%.1f %.1fM%.1f %.1fL%.1f %.1f" stroke="#d00" '
                              'stroke-width="1.3"/>' % (cx - r, cy - r, cx + r, cy + r,
                                                        cx - r, cy + r, cx + r, cy - r))
                    else:
                        f.raw('<circle cx="%.1f" cy="%.1f" r="1.6" fill="white" '
                              'stroke="#000" stroke-width="0.4"/>' % (cx, cy))
        f.raw('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" '
              'stroke="#333" stroke-width="1"/>' % (self.x0, self.y0, self.w, self.h))


def cell_span(c):
    """Axis limits that just hold cells centred on the values c (ascending)."""
    if len(c) == 1:
        return c[0] - 0.5, c[0] + 0.5
    return c[0] - (c[1] - c[0]) / 2, c[-1] + (c[-1] - c[-2]) / 2


# --- common labels --------------------------------------------------------------------------

FREQ = "frequency f [Hz]"
DISP = "|H| body displacement / track amplitude [-]"
ENV = "envelope E(f) = max over x of |H(x, f)| [-]"


def ylim_of(curves, zero=True, pad=1.04):
    hi = max(max(v for v in ys if v is not None) for _, ys in curves)
    return nice_limits(0.0, hi * pad, zero=zero)


def note(fig, s, y=None):
    fig.text(12, fig.h - 8 if y is None else y, s, size=9.5, color="#555")


# --- Figure 2 -------------------------------------------------------------------------------

def scan_files(d):
    out = {}
    for path in glob.glob(os.path.join(d, "raw", "scan", "frf_feq*.csv")):
        out[float(os.path.basename(path)[len("frf_feq"):-len(".csv")])] = path
    return out


def fig02(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    files = scan_files(d)
    shown = [F for F in sorted(files) if abs(F / 2 - round(F / 2)) < 1e-9]
    fig = Figure(980, 860, "Figure 2: effect of the suspension frequency f_eq (all three units)")
    curves = [P.frf_curve(files[F])[:2] for F in shown]
    rf, rm, _ = P.frf_curve(os.path.join(d, "raw", "frf_rigid.csv"))
    yl = nice_limits(0, max(max(rm), max(max(c[1]) for c in curves)) * 1.04)
    ax = fig.axes(90, 50, 620, 400, xlim=(0, 25), ylim=yl, xlabel=FREQ, ylabel=DISP,
                  title="(a) displacement FRF at the body centre (12.5 m)")
    cols = family(len(shown))
    for F, (f, m), c in zip(shown, curves, cols):
        ax.line(f, m, color=c, width=1.4, label="f_eq = %g Hz" % F)
    ax.line(rf, rm, color="#000", width=1.8, dash="8,3,2,3", label="all units rigid")
    ax.legend(x=730, y=50, size=10.5)
    r = s["rigid"]
    ax.markers([r["frequency_Hz"]], [r["value"]], color="#000", r=3)
    fig.text(ax.px(r["frequency_Hz"]) + 6, ax.py(r["value"]) - 4,
             "rigid: %.2f Hz, %.3f" % (r["frequency_Hz"], r["value"]), size=10)

    scan = s["scan"]
    F = [x["f_eq_Hz"] for x in scan]
    p1 = [x["peak1"]["value"] if x["peak1"] else None for x in scan]
    p2 = [x["peak2"]["value"] if x["peak2"] else None for x in scan]
    f1 = [x["peak1"]["frequency_Hz"] if x["peak1"] else None for x in scan]
    f2 = [x["peak2"]["frequency_Hz"] if x["peak2"] else None for x in scan]
    bx = fig.axes(90, 530, 370, 250, xlim=(2, 18), ylim=yl, xlabel="suspension frequency f_eq [Hz]",
                  ylabel="peak of |H| at the centre [-]", title="(b) peak heights")
    bx.line(F, p1, color=TAB10[0], width=1.6, label="first peak")
    bx.markers(F, p1, color=TAB10[0], r=2)
    bx.line(F, p2, color=TAB10[3], width=1.6, label="second peak")
    bx.markers(F, p2, color=TAB10[3], r=2)
    bx.hline(r["value"], color="#000", dash="8,3,2,3", label="rigid peak")
    bx.legend("upper right")
    fl = nice_limits(0, max(v for v in f2 if v) * 1.05)
    cx = fig.axes(570, 530, 370, 250, xlim=(2, 18), ylim=fl,
                  xlabel="suspension frequency f_eq [Hz]",
                  ylabel="peak frequency [Hz]", title="(c) peak frequencies")
    cx.line(F, f1, color=TAB10[0], width=1.6, label="first peak")
    cx.markers(F, f1, color=TAB10[0], r=2)
    cx.line(F, f2, color=TAB10[3], width=1.6, label="second peak")
    cx.markers(F, f2, color=TAB10[3], r=2)
    cx.hline(s["f_split_Hz"], color="#000", dash="8,3,2,3",
             label="rigid bending %.3f Hz" % s["f_split_Hz"])
    cx.legend("upper left")
    late = [x for x in scan if x["f_eq_Hz"] > 16.5 and x["peak2"]]
    if late:
        fig.text(cx.px(late[0]["f_eq_Hz"]) - 4, cx.py(late[0]["peak2"]["frequency_Hz"]) + 16,
                 "f_eq > 16.5 Hz: another small bump", size=9, anchor="end", color="#555")
    note(fig, "eqtune frf, problems/paper.cfg (Table 2 with ERRATA.md, in-phase wheelsets, "
              "loss factor 0.015); peaks: highest local maximum below / above the rigid "
              "first-bending frequency; data: %s" % os.path.relpath(d, os.path.dirname(d)))
    fig.save(os.path.join(d, "fig02.svg"))


# --- Figure 3 -------------------------------------------------------------------------------

def fig03(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    rows = P.read_csv(os.path.join(d, "raw", "frf_components.csv"))
    it = {}
    for r in rows:
        c = it.setdefault(r["item"], ([], [], []))
        c[0].append(r["frequency_Hz"])
        c[1].append(r["magnitude"])
        c[2].append(r["phase_deg"])
    pts = P.frf_curves(os.path.join(d, "raw", "frf_points.csv"))
    fig = Figure(900, 800, "Figure 3: vibration phase at the equipment suspension frequency 8 Hz")
    f = it["body"][0]
    yl = nice_limits(0, max(it["body"][1]) * 1.05)
    a = fig.axes(90, 50, 620, 260, xlim=(3, 16), ylim=yl, xlabel=FREQ, ylabel=DISP,
                 title="(a) magnitude at the body centre (where eq2 hangs)")
    a.line(f, it["body"][1], color=TAB10[0], width=1.8, label="car body, centre 12.5 m")
    p1, p2, an = s["body_centre_peak1"], s["body_centre_peak2"], s["body_centre_antiresonance"]
    a.vline(p1["frequency_Hz"], text="1st peak %.2f Hz" % p1["frequency_Hz"], left=True)
    a.vline(p2["frequency_Hz"], text="2nd peak %.2f Hz" % p2["frequency_Hz"])
    a.vline(an["frequency_Hz"], text="minimum %.2f Hz" % an["frequency_Hz"], dy=26)
    a.vline(8.0, color=TAB10[3], dash="2,2", label="f_eq = 8 Hz")
    a.legend(x=725, y=50)
    b = fig.axes(90, 390, 620, 320, xlim=(3, 16), ylim=(-180, 180), xlabel=FREQ,
                 ylabel="phase [deg]", yticks=([-180, -90, 0, 90, 180], 90),
                 title="(b) phase of the body (centre) and of the equipment")
    b.line(f, it["body"][2], color=TAB10[0], width=1.8, label="car body, centre", wrap=360)
    b.line(f, it["eq2"][2], color=TAB10[3], width=1.6, label="equipment eq2", wrap=360)
    diff = [P.wrap180(x - y) for x, y in zip(it["eq2"][2], it["body"][2])]
    b.line(f, diff, color="#000", width=1.2, dash="6,3", label="eq2 minus body centre",
           wrap=360)
    b.vline(8.0, color=TAB10[3], dash="2,2")
    for p in (p1, p2, an):
        b.vline(p["frequency_Hz"])
    b.legend(x=725, y=390)
    u = s["units"]["eq2"]
    fig.text(725, 560, "eq2 minus body:", size=10.5, weight="bold")
    fig.text(725, 576, "at 1st peak %+.0f deg" % u["phase_difference_at_peak1_deg"], size=10.5)
    fig.text(725, 592, "at 2nd peak %+.0f deg" % u["phase_difference_at_peak2_deg"], size=10.5)
    if u["phase_difference_crosses_90deg_Hz"]:
        fig.text(725, 608, "|diff| = 90 deg at %.2f Hz" % u["phase_difference_crosses_90deg_Hz"][0],
                 size=10.5)
    note(fig, "eqtune frf --components, problems/paper.cfg (all units elastic at 8 Hz); "
              "phases of the complex displacement per unit track amplitude, z = Re(Z e^{iwt})")
    fig.save(os.path.join(d, "fig03.svg"))


# --- Figure 4 -------------------------------------------------------------------------------

def fig04(d):
    fig = Figure(980, 820, "Figure 4: effect of the mass of the middle unit m_eq2")
    R = {M: P.frf_curve(os.path.join(d, "raw", "frf_rigid_m%d.csv" % M))[:2] for M in range(1, 8)}
    E = {M: P.frf_curve(os.path.join(d, "raw", "frf_elastic_m%d.csv" % M))[:2] for M in range(1, 8)}
    yl = ylim_of(list(R.values()))
    cols = family(7)
    a = fig.axes(90, 50, 620, 300, xlim=(3, 25), ylim=yl, xlabel=FREQ, ylabel=DISP,
                 title="(a) every unit rigid: FRF at the centre")
    for M, c in zip(range(1, 8), cols):
        a.line(*R[M], color=c, label="m_eq2 = %d t" % M)
    a.legend(x=730, y=50)
    yl2 = ylim_of(list(E.values()) + [R[7]])
    b = fig.axes(90, 440, 620, 300, xlim=(3, 25), ylim=yl2, xlabel=FREQ, ylabel=DISP,
                 title="(b) every unit elastic at 8 Hz: FRF at the centre")
    for M, c in zip(range(1, 8), cols):
        b.line(*E[M], color=c, label="m_eq2 = %d t" % M)
    b.line(*R[7], color="#000", width=1.6, dash="7,4", label="rigid, m_eq2 = 7 t")
    b.legend(x=730, y=440)
    note(fig, "eqtune frf, problems/paper.cfg with --set equipment.eq2.mass_kg=... "
              "(eq1, eq3 1 t); (a) with every unit --set ...mount=rigid")
    fig.save(os.path.join(d, "fig04.svg"))


# --- Figure 5 -------------------------------------------------------------------------------

def fig05(d):
    A = P.frf_curves(os.path.join(d, "raw", "frf_eq3_10.csv"))
    B = P.frf_curves(os.path.join(d, "raw", "frf_eq3_4.csv"))
    fig = Figure(960, 700, "Figure 5: moving eq3 from 10 m to 4 m, seen at four response points")
    names = [(12.5, "(a) centre, 12.5 m"), (9.0, "(b) 9 m from the left end"),
             (6.0, "(c) 6 m"), (3.0, "(d) 3 m")]
    for k, (x, t) in enumerate(names):
        col, row = k % 2, k // 2
        yl = ylim_of([A[x][:2], B[x][:2]])
        ax = fig.axes(90 + col * 460, 60 + row * 310, 360, 220, xlim=(3, 20), ylim=yl,
                      xlabel=FREQ, ylabel="|H| displacement / track [-]",
                      title=t)
        ax.line(A[x][0], A[x][1], color=TAB10[0], width=1.6, label="eq3 at 10 m (Table 2)")
        ax.line(B[x][0], B[x][1], color=TAB10[3], width=1.6, label="eq3 moved to 4 m")
        ax.legend("upper right", size=9.5)
    note(fig, "eqtune frf --at 12.5,9,6,3, problems/paper.cfg (all units elastic at 8 Hz) "
              "and --set equipment.eq3.position_m=4; |H| = body displacement / track amplitude")
    fig.save(os.path.join(d, "fig05.svg"))


# --- Figure 6 -------------------------------------------------------------------------------

def fig06(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    curves = P.frf_curves(os.path.join(d, "raw", "frf_all.csv"))
    ef, ev, ex = P.envelope(os.path.join(d, "raw", "envelope.csv"))
    fig = Figure(960, 560, "Figure 6: response curves of all points and their upper envelope")
    yl = nice_limits(0, max(ev) * 1.05)
    ax = fig.axes(90, 50, 640, 420, xlim=(3, 25), ylim=yl, xlabel=FREQ, ylabel=DISP)
    xs = sorted(curves)
    for x in xs:
        ax.line(curves[x][0], curves[x][1], color="#9a9a9a", width=0.5, opacity=0.55, tol=0.4)
    ax.legend_items.append(("line", "%d response points, every %g m" %
                            (len(xs), xs[1] - xs[0]), "#9a9a9a", 1, None))
    for x, c, lab in ((0.0, TAB10[1], "x = 0 m (left end)"),
                      (12.5, TAB10[2], "x = 12.5 m (centre)")):
        ax.line(curves[x][0], curves[x][1], color=c, width=1.2, label=lab)
    ax.line(ef, ev, color="#1f4fd8", width=2.6, dash="10,4,2,4", label="upper envelope")
    for key in ("peak1", "peak2"):
        p = s[key]
        ax.markers([p["frequency_Hz"]], [p["value"]], color="#1f4fd8", r=3.5)
        fig.text(ax.px(p["frequency_Hz"]) + 7, ax.py(p["value"]) - 3,
                 "%s %.2f Hz, %.3f at x = %g m" % (key, p["frequency_Hz"], p["value"],
                                                    p["position_m"]), size=10)
    ax.legend(x=745, y=50, size=10)
    note(fig, "eqtune frf --at (all points, 0.05 Hz grid) and eqtune envelope / peaks "
              "(0.01 Hz grid), problems/paper.cfg (all units elastic at 8 Hz)")
    fig.save(os.path.join(d, "fig06.svg"))


# --- Figures 7, 8 ---------------------------------------------------------------------------

def fig07(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    fig = Figure(960, 560, "Figure 7: envelope as eq1 and eq3 move symmetrically away from "
                           "the centre")
    envs = [P.envelope(os.path.join(d, "raw", "envelope_d%d.csv" % c["d_m"]))
            for c in s["cases"]]
    yl = nice_limits(0, max(max(e[1]) for e in envs) * 1.05)
    ax = fig.axes(90, 50, 640, 420, xlim=(3, 20), ylim=yl, xlabel=FREQ, ylabel=ENV)
    cols = family(len(envs))
    for c, e, col in zip(s["cases"], envs, cols):
        ax.line(e[0], e[1], color=col, width=1.5,
                label="d = %d m: eq1 %d m, eq3 %d m" % (c["d_m"], c["eq1_m"], c["eq3_m"]))
        pk = [p for p in (c["peak1"], c["peak2"], c["new_peak"]) if p]
        ax.markers([p["frequency_Hz"] for p in pk], [p["value"] for p in pk], color=col, r=2.5)
    ax.legend(x=745, y=50, size=10, title="eq1 = 15+d, eq3 = 10-d")
    note(fig, "eqtune envelope / peaks, problems/paper.cfg with --set equipment.eq1.position_m, "
              "eq3.position_m; dots: peak1, peak2 and the new peak between them")
    fig.save(os.path.join(d, "fig07.svg"))


def fig08(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    fig = Figure(960, 1040, "Figure 8: envelope against the position of eq3, eq1 fixed")
    X3 = list(range(10, 1, -1))
    cols = family(len(X3))
    allv = []
    env = {}
    for X1 in (17, 19, 21):
        for x3 in X3:
            e = P.envelope(os.path.join(d, "raw", "envelope_x1_%d_x3_%d.csv" % (X1, x3)))
            env[X1, x3] = e
            allv.append(max(e[1]))
    yl = nice_limits(0, max(allv) * 1.05)
    for k, X1 in enumerate((17, 19, 21)):
        ax = fig.axes(90, 50 + k * 325, 640, 250, xlim=(3, 20), ylim=yl, xlabel=FREQ,
                      ylabel="E(f) [-]", title="(%s) eq1 at %d m" % ("abc"[k], X1))
        for x3, col in zip(X3, cols):
            e = env[X1, x3]
            ax.line(e[0], e[1], color=col, width=1.4, label="eq3 at %d m" % x3)
        for c in s["cases"]:
            if c["eq1_m"] != X1:
                continue
            col = cols[X3.index(c["eq3_m"])]
            pk = [p for p in (c["peak1"], c["peak2"], c["new_peak"]) if p]
            ax.markers([p["frequency_Hz"] for p in pk], [p["value"] for p in pk], color=col,
                       r=2.3)
        ax.legend(x=745, y=50 + k * 325, size=9.5)
    note(fig, "eqtune envelope / peaks, problems/paper.cfg with --set equipment.eq1.position_m, "
              "eq3.position_m; E(f) = max over the body of |H(x, f)|; dots: envelope peaks")
    fig.save(os.path.join(d, "fig08.svg"))


# --- Figures 9-11 ---------------------------------------------------------------------------

def fig09(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    g = s["grid"]
    x1s = sorted({r["eq1_m"] for r in g})
    x3s = sorted({r["eq3_m"] for r in g})
    look = {(r["eq1_m"], r["eq3_m"]): r for r in g}
    fig = Figure(1010, 505, "Figure 9: envelope peaks for every position of eq1 and eq3")
    for k, key in enumerate(("peak1", "peak2")):
        Z = [[P.peak_value(look[x1, x3][key]) for x1 in x1s] for x3 in x3s]
        vals = [v for row in Z for v in row if v is not None]
        vmin, vmax = nice_limits(min(vals), max(vals))
        ax = fig.axes(80 + k * 500, 60, 340, 340, xlim=(x1s[0] - 0.5, x1s[-1] + 0.5),
                      ylim=(x3s[0] - 0.5, x3s[-1] + 0.5), xlabel="position of eq1 [m]",
                      ylabel="position of eq3 [m]", grid=False,
                      xticks=(x1s, 1), yticks=(x3s, 1),
                      title="(%s) %s of the envelope [-]" % ("ab"[k], "first peak" if k == 0
                                                             else "second peak"))
        ax.heat(x1s, x3s, Z, vmin, vmax, annotate=lambda v: "%.3f" % v)
        fig.colorbar(80 + k * 500 + 355, 60, 16, 340, vmin, vmax,
                     "%s height [-]" % key)
    note(fig, "sweep.py (eqtune sweep, or eqtune peaks point by point), problems/paper.cfg "
              "(all units elastic at 8 Hz); Table 2 places eq1 at 15 m and eq3 at 10 m "
              "(top-left cell); bogies at 21.5 and 3.5 m", y=478)
    note(fig, "peak1/peak2: the two most prominent envelope peaks, in frequency order "
              "(interface spec section 1)", y=494)
    fig.save(os.path.join(d, "fig09.svg"))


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
    fig = Figure(1000, 760, "Figure 10: envelope peaks against the mass configuration and the "
                            "symmetric distance d")
    for k, key in enumerate(("peak1", "peak2")):
        Z = [[P.peak_value(look[dd, c][key]) for c in cases] for dd in ds]
        # colour scale over the cells where peak2 is the upper split peak (the few "x" cells
        # are clipped to the top colour)
        vals = [P.peak_value(look[dd, c][key]) for dd in ds for c in cases
                if key == "peak1" or not is_middle(look[dd, c][key], 8.0)]
        vmin, vmax = nice_limits(min(vals), max(vals))
        y0 = 60 + k * 330
        ax = fig.axes(80, y0, 760, 230, xlim=(0.5, cases[-1] + 0.5),
                      ylim=cell_span(ds), grid=False,
                      xticks=(cases, 1), yticks=(ds, 1),
                      xticklabels=lambda c: "%d" % c if c % 6 == 1 or c % 6 == 0 else "",
                      ylabel="d [m] (eq1 15+d, eq3 10-d)",
                      title="(a) first peak of the envelope" if k == 0 else
                      "(b) second peak of the envelope (x: peak2 is the middle peak, "
                      "colour clipped)")
        mark = None
        if key == "peak2":
            mark = lambda i, j: is_middle(look[ds[j], cases[i]]["peak2"], 8.0)
        ax.heat(cases, ds, Z, vmin, vmax, mark=mark, mark_shape="x")
        for c in range(7, 36, 6):
            X = ax.px(c - 0.5)
            fig.raw('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="white" '
                    'stroke-width="1.5"/>' % (X, y0, X, y0 + 230))
        for i3 in range(6):
            fig.text(ax.px(6 * i3 + 3.5), y0 + 230 + 30, "m_eq3 = %g t" % (0.5 * (i3 + 1)),
                     size=10, anchor="middle", color="#333")
        fig.text(80 + 380, y0 + 230 + 48, "mass case (m_eq1 = 0.5 ... 3 t within each group "
                 "of six)", size=12, anchor="middle")
        fig.colorbar(855, y0, 16, 230, vmin, vmax, "%s height [-]" % key)
    note(fig, "sweep.py --vary eq3.mass_kg=500:3000:500 --vary eq1.mass_kg=500:3000:500 at "
              "each d, problems/paper.cfg (all units elastic at 8 Hz, eq2 5 t)", y=730)
    note(fig, "x: there the spec's peak2 (second most prominent) is the new middle peak, "
              "below 9.5 Hz, more prominent than the upper split peak near 12 Hz", y=746)
    fig.save(os.path.join(d, "fig10.svg"))


def fig11(d):
    s = P.read_json(os.path.join(d, "summary.json"))
    g = P.read_grid(os.path.join(d, "grid.csv"))
    ms = sorted({r["m_side_t"] for r in g})
    show = [m for m in ms if m in (0.5, 1.5, 3.0)] or ms[:3]
    fs = sorted({r["f_eq_Hz"] for r in g})
    ds = sorted({r["d_m"] for r in g})
    look = {(r["d_m"], r["m_side_t"], r["f_eq_Hz"]): r for r in g}
    base = s["baseline"]
    fig = Figure(1140, 730, "Figure 11: envelope peaks against suspension frequency, distance "
                            "and mass (slices at three side-unit masses)")
    for k, key in enumerate(("peak1", "peak2")):
        vals = [P.peak_value(r[key]) for r in g if r[key] and r["m_side_t"] in show]
        vmin, vmax = nice_limits(0, max(vals))
        b = base[key]["value"]
        for j, m in enumerate(show):
            x0, y0 = 80 + j * 325, 70 + k * 330
            ax = fig.axes(x0, y0, 270, 230, xlim=cell_span(fs),
                          ylim=cell_span(ds), grid=False, yticks=(ds, 1),
                          xlabel="suspension frequency f_eq [Hz]",
                          ylabel="d [m] (eq1 15+d, eq3 10-d)" if j == 0 else "",
                          title="(%s) %s, m_eq1 = m_eq3 = %g t" % ("abcdef"[3 * k + j],
                                                                   key, m))
            Z = [[P.peak_value(look[dd, m, f][key]) if (dd, m, f) in look else None
                  for f in fs] for dd in ds]
            mid = (lambda i, jj, m=m: key == "peak2" and
                   is_middle(look[ds[jj], m, fs[i]]["peak2"], fs[i]))
            ax.heat(fs, ds, Z, vmin, vmax,
                    mark=lambda i, jj, Z=Z, b=b, mid=mid: (Z[jj][i] is None or Z[jj][i] < b)
                    and not mid(i, jj))
            if key == "peak2":
                ax.heat(fs, ds, Z, vmin, vmax, cells=False, mark_shape="x",
                        mark=lambda i, jj, m=m: is_middle(look[ds[jj], m, fs[i]]["peak2"],
                                                          fs[i]))
        fig.colorbar(80 + 3 * 325 - 25, 70 + k * 330, 16, 230, vmin, vmax,
                     "%s height [-]" % key)
    note(fig, "sweep.py --vary eq1,eq3.mass_kg --vary '*.frequency_Hz' at each d, "
              "problems/paper.cfg (f_eq common to all three units)", y=698)
    note(fig, "dots: peak below its value in the paper's initial design (d = 0, 1 t, 8 Hz: "
              "peak1 %.3f, peak2 %.4f); grey: no second peak; x: peak2 is the new middle "
              "peak (below f_eq + %.1f Hz)" % (base["peak1"]["value"], base["peak2"]["value"],
                                              MIDDLE_HZ), y=714)
    fig.save(os.path.join(d, "fig11.svg"))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    globals()[sys.argv[1]](sys.argv[2])


if __name__ == "__main__":
    main()
