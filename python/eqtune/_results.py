"""Python dicts from the library's C structs, with the field names of the command's JSON
(docs/cli.md): one builder per document part, used by the Problem methods in __init__.py."""
import numpy as np

from ._eqtune_ffi import ffi, lib


def text(chars):
    """A NUL-terminated char array or char * as str."""
    return ffi.string(chars).decode("utf-8", "replace")


def array(cdata, n):
    """n doubles from C as a new NumPy array (one copy, no per-element Python work)."""
    if n == 0:
        return np.empty(0)
    return np.frombuffer(ffi.buffer(cdata, n * ffi.sizeof("double")), dtype=np.float64).copy()


def peak(p):
    return {"frequency_Hz": p.frequency_Hz, "value": p.value, "position_m": p.position_m,
            "prominence": p.prominence}


def peak_pair(r):
    """envelope_max, peak1, peak2 of an eqtune_objective_result (null peaks are None)."""
    return {"envelope_max": r.envelope_max,
            "peak1": peak(r.peak1) if r.has_peak1 else None,
            "peak2": peak(r.peak2) if r.has_peak2 else None}


def _same_peak(a, b):
    return a.frequency_Hz == b.frequency_Hz and a.value == b.value


def _g(v, digits):
    return "%.*g" % (digits, v)


def warnings(analysis, r, peaks, max_count=8):
    """The envelope's warnings as the command writes them (src/cli/session.c,
    envelope_warnings): envelope_max at a band edge, and peaks higher than peak1/peak2 that
    the pairing rule does not count."""
    out = []
    f = r.envelope_max_frequency_Hz
    if f == analysis.band_Hz[0] or f == analysis.band_Hz[1]:
        out.append("envelope_max %s lies at the band edge %s Hz: it belongs to a resonance "
                   "outside the band (an objective set by it hardly depends on the layout)"
                   % (_g(r.envelope_max, 6), _g(f, 6)))
    unlisted = 0
    bending = analysis.peak_pair == _PEAK_PAIR_BENDING_SPLIT
    for k in range(r.peak_count):
        p = peaks[k]
        if (r.has_peak1 and _same_peak(p, r.peak1)) or (r.has_peak2 and _same_peak(p, r.peak2)):
            continue
        over1 = bool(r.has_peak1 and p.value > r.peak1.value)
        over2 = bool(r.has_peak2 and p.value > r.peak2.value)
        if not over1 and not over2:
            continue
        if len(out) >= max_count:
            unlisted += 1
            continue
        which = "peak1 and peak2" if over1 and over2 else "peak1" if over1 else "peak2"
        if bending:
            out.append("the peak at %.4f Hz (%s) is higher than %s but not counted as "
                       "peak1/peak2 (analysis.peak_pair = bending_split: the highest below and "
                       "above the first bending frequency)" % (p.frequency_Hz, _g(p.value, 6), which))
        else:
            out.append("the peak at %.4f Hz (%s) is higher than %s but less prominent, so it is "
                       "not counted as peak1/peak2 (prominence %s)"
                       % (p.frequency_Hz, _g(p.value, 6), which, _g(p.prominence, 3)))
    if unlisted > 0 and max_count > 0:
        out[max_count - 1] = ("%d more peaks are higher than peak1 or peak2 but not counted as "
                              "peak1/peak2 (every peak is listed by `eqtune peaks`)" % (unlisted + 1))
    return out


_pp = ffi.new("eqtune_peak_pair *")
_PEAK_PAIR_BENDING_SPLIT = _pp[0] if lib.eqtune_peak_pair_from_name(b"bending_split", _pp) else -1


def design(d, x):
    """{"TARGET": value} of design x, keys as written in the problem file."""
    return {text(lib.eqtune_design_variable(d, i).target): x[i]
            for i in range(lib.eqtune_design_dimension(d))}


def point(d, p):
    """An eqtune_design_point as the command writes `start` and each alternative."""
    out = {"value": p.value, "design": design(d, p.x)}
    out.update(peak_pair(p.result))
    out["feasible"] = bool(p.feasible)
    return out


def constraints(n, values):
    return [{"name": text(values[k].name), "slack": values[k].slack, "unit": text(values[k].unit),
             "satisfied": bool(lib.eqtune_constraints_satisfied(1, ffi.addressof(values[k])))}
            for k in range(n)]


def violated(n, values):
    return [text(values[k].name) for k in range(n)
            if not lib.eqtune_constraints_satisfied(1, ffi.addressof(values[k]))]


def outcome_head(objective, d, out, feasible):
    res = {"objective": objective, "value": out.best.value, "design": design(d, out.best.x)}
    res.update(peak_pair(out.best.result))
    res.update({"feasible": bool(feasible), "evaluations": out.evaluations,
                "interrupted": bool(out.interrupted)})
    return res


def search_tail(d, out, conflicts, design_peaks):
    """constraints, violated, conflicts, peaks, warnings, start (opt_common.c)."""
    return {"constraints": constraints(out.constraint_count, out.constraints),
            "violated": violated(out.constraint_count, out.constraints),
            "conflicts": conflicts,
            "peaks": design_peaks["peaks"], "warnings": design_peaks["warnings"],
            "start": point(d, out.start)}


def _mount_side(e):
    if e is None:
        return None
    mv = lib.eqtune_equipment_mount_values(e)
    by_k = e.spring == lib.EQTUNE_SPRING_BY_STIFFNESS
    return {"stated": "stiffness_N_m" if by_k else "frequency_Hz",
            "frequency_Hz": mv.frequency_Hz, "stiffness_N_m": mv.stiffness_N_m,
            "damping_ratio": mv.damping_ratio, "damping_Ns_m": mv.damping_Ns_m}


def mounts(before, after):
    """"mounts" of the search documents: one entry per unit elastic on either side (as given,
    at the design), both forms of each mount (eqtune_equipment_mount_values)."""
    def elastic(v, j):
        if j < v.equipment_count and v.equipment[j].mount == lib.EQTUNE_MOUNT_ELASTIC:
            return ffi.addressof(v.equipment[j])
        return None
    out = []
    for j in range(max(before.equipment_count, after.equipment_count)):
        b, a = elastic(before, j), elastic(after, j)
        if a is None and b is None:
            continue
        out.append({"unit": text((a if a is not None else b).name), "before": _mount_side(b),
                    "after": _mount_side(a)})
    return out
