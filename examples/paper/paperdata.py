"""Shared helpers for the paper's studies (examples/paper/): reading eqtune's CSV/JSON output
and finding the peaks of a point frequency response.  Python 3 standard library only.

Two kinds of peaks appear in the studies:

* Envelope peaks (Figures 6-11) are eqtune's own: `eqtune peaks` / `sweep` report every local
  maximum of the envelope refined to 1e-4 Hz with its prominence, and peak1/peak2 as the two
  most prominent (interface spec section 1).  Nothing here recomputes them.
* Peaks of the response at one point (Figures 2, 4, 5: the paper reads these off the curves at
  the body centre, 9 m, 6 m, 3 m).  eqtune has no command for them, so `local_maxima` finds
  every local maximum of |H| on the frequency grid and refines it by the parabola through the
  three samples around it.  The paper's "first peak" and "second peak" are the two halves of
  the first-bending resonance: `split_peaks` takes the highest local maximum below and above
  the first bending frequency of the vehicle with every unit rigid (9.235 Hz for Table 2, from
  `eqtune modes`, which fig02/04/05.sh store in raw/modes_rigid.json).
"""
import csv
import json
import math
import os


def read_json(path):
    with open(path) as f:
        return json.load(f)


def rounded(x, digits=10):
    """x with every float rounded to `digits` significant digits (summaries stay small; the
    raw eqtune output keeps every digit)."""
    if isinstance(x, float):
        return float("%.*g" % (digits, x)) if math.isfinite(x) else x
    if isinstance(x, dict):
        return {k: rounded(v, digits) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [rounded(v, digits) for v in x]
    return x


def write_json(path, doc):
    """A summary: one top-level key per line; a list of objects one element per line."""
    doc = rounded(doc)
    out = ["{"]
    items = list(doc.items())
    for i, (k, v) in enumerate(items):
        end = "," if i < len(items) - 1 else ""
        if isinstance(v, list) and v and isinstance(v[0], dict):
            out.append(" %s: [" % json.dumps(k))
            out += ["  %s%s" % (json.dumps(e), "," if j < len(v) - 1 else "")
                    for j, e in enumerate(v)]
            out.append(" ]" + end)
        elif isinstance(v, dict) and len(json.dumps(v)) > 100:
            out.append(" %s: {" % json.dumps(k))
            sub = list(v.items())
            out += ["  %s: %s%s" % (json.dumps(a), json.dumps(b), "," if j < len(sub) - 1 else "")
                    for j, (a, b) in enumerate(sub)]
            out.append(" }" + end)
        else:
            out.append(" %s: %s%s" % (json.dumps(k), json.dumps(v), end))
    out.append("}")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, path)


def read_csv(path):
    """Rows of a CSV with a header, numbers converted where they parse."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = {}
            for k, v in row.items():
                try:
                    r[k] = float(v)
                except (TypeError, ValueError):
                    r[k] = v
            out.append(r)
    return out


def write_csv(path, header, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(v) for v in r])
    os.replace(tmp, path)


def fmt(v):
    if isinstance(v, float):
        if v != v:
            return ""
        return "%.6g" % v
    return "" if v is None else str(v)


def frf_curves(path):
    """eqtune frf --format csv (without --components) -> {x_m: (freqs, mags, phases)}."""
    curves = {}
    for r in read_csv(path):
        c = curves.setdefault(r["x_m"], ([], [], []))
        c[0].append(r["frequency_Hz"])
        c[1].append(r["magnitude"])
        c[2].append(r["phase_deg"])
    return curves


def frf_curve(path, x=None):
    curves = frf_curves(path)
    if x is None:
        (x,) = curves.keys()
    return curves[x]


def envelope(path):
    """eqtune envelope --format csv -> (freqs, values, positions)."""
    rows = read_csv(path)
    return ([r["frequency_Hz"] for r in rows], [r["value"] for r in rows],
            [r["position_m"] for r in rows])


GRID_PEAK_COLUMNS = ["peak1_Hz", "peak1", "peak2_Hz", "peak2", "envelope_max"]


def write_grid(path, keys, rows):
    """A sweep grid as CSV: the columns `keys`, then peak1/peak2 (frequency, value; empty
    where the peak is missing) and envelope_max."""
    out = []
    for g in rows:
        r = [g[k] for k in keys]
        for k in ("peak1", "peak2"):
            p = g[k]
            r += [None, None] if p is None else [p["frequency_Hz"], p["value"]]
        r.append(g["envelope_max"])
        out.append(r)
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(keys + GRID_PEAK_COLUMNS)
        for r in out:
            w.writerow(["" if v is None else ("%.10g" % v if isinstance(v, float) else v)
                        for v in r])
    os.replace(tmp, path)


def read_grid(path):
    """The rows of write_grid, with peak1/peak2 as {"frequency_Hz", "value"} or None."""
    rows = []
    for r in read_csv(path):
        g = {k: v for k, v in r.items() if k not in GRID_PEAK_COLUMNS}
        for k in ("peak1", "peak2"):
            g[k] = (None if r[k] == "" else
                    {"frequency_Hz": r[k + "_Hz"], "value": r[k]})
        g["envelope_max"] = r["envelope_max"]
        rows.append(g)
    return rows


def local_maxima(f, m):
    """Every interior local maximum of m(f), refined by a parabola: [(f*, m*), ...]."""
    out = []
    for i in range(1, len(m) - 1):
        if m[i] > m[i - 1] and m[i] >= m[i + 1]:
            a, b, c = m[i - 1], m[i], m[i + 1]
            den = a - 2 * b + c
            d = 0.5 * (a - c) / den if den != 0 else 0.0
            h = 0.5 * (f[i + 1] - f[i - 1])
            out.append((f[i] + d * h, b - 0.25 * (a - c) * d))
    return out


def local_minima(f, m):
    return [(x, -y) for x, y in local_maxima(f, [-v for v in m])]


def split_peaks(f, m, f_split):
    """(first, second): the highest local maximum below / above f_split, each (f, value) or
    None."""
    mx = local_maxima(f, m)
    lo = [p for p in mx if p[0] < f_split]
    hi = [p for p in mx if p[0] >= f_split]
    return (max(lo, key=lambda p: p[1]) if lo else None,
            max(hi, key=lambda p: p[1]) if hi else None)


def highest_peak(f, m):
    mx = local_maxima(f, m)
    return max(mx, key=lambda p: p[1]) if mx else None


def rigid_bending_Hz(figdir):
    """The first bending frequency with every unit rigid (5th mode: bounce, pitch, two bogie
    modes, then bending), from the figure's raw/modes_rigid.json."""
    return read_json(os.path.join(figdir, "raw", "modes_rigid.json"))["frequencies_Hz"][4]


def wrap180(d):
    return (d + 180.0) % 360.0 - 180.0


def interp(x, xs, ys):
    """Linear interpolation of ys(xs) at x (xs ascending)."""
    if x <= xs[0]:
        return ys[0]
    for i in range(1, len(xs)):
        if x <= xs[i]:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return ys[-1]


def crossings(xs, ys, level):
    """x where ys(xs) crosses level (linear interpolation), with the direction (+1 up)."""
    out = []
    for i in range(1, len(xs)):
        a, b = ys[i - 1] - level, ys[i] - level
        if a == 0:
            continue
        if a * b < 0 or b == 0:
            t = a / (a - b)
            out.append((xs[i - 1] + t * (xs[i] - xs[i - 1]), 1 if b > a else -1))
    return out


def peak_value(p):
    return None if p is None else p["value"]


def isclose(a, b, rel=1e-9, abs_=0.0):
    return math.isclose(a, b, rel_tol=rel, abs_tol=abs_)
