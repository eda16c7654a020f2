"""Python dicts from the library's C structs, with the field names of the command's JSON
(docs/cli.md): one builder per document part, used by the Problem methods in __init__.py."""
import math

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
    """envelope_max, peak1, peak2 of an eqtune_envelope_summary (null peaks are None)."""
    return {"envelope_max": r.envelope_max,
            "peak1": peak(r.peak1) if r.has_peak1 else None,
            "peak2": peak(r.peak2) if r.has_peak2 else None}


def _same_peak(a, b):
    return a.frequency_Hz == b.frequency_Hz and a.value == b.value


def _g(v, digits):
    return "%.*g" % (digits, v)


def format_real(x):
    """A number for a message as the library writes it (eqt_format_real, util/format.c):
    the shortest %g that reads back as x, every integer digit of moderate numbers kept."""
    digits = 1
    while digits < 17:
        s = "%.*g" % (digits, x)
        if not math.isfinite(x) or float(s) == x:
            break
        digits += 1
    a = abs(x)
    if 1.0 <= a < 1e6:
        integer_digits, t = 1, a
        while t >= 10.0:
            t /= 10.0
            integer_digits += 1
        digits = max(digits, integer_digits)
    return "%.*g" % (digits, x)


def format_number(x):
    """A number as the command's data output writes it (eqt_format_number): %.15g, %.16g
    or %.17g, the first that reads back as x; "0" for zero."""
    if x == 0.0:
        return "0"
    for prec in (15, 16, 17):
        s = "%.*g" % (prec, x)
        if prec == 17 or float(s) == x:
            return s


def _rigid_modes_below(model, f_Hz):
    """The body's rigid-body modes (bounce, pitch) below f_Hz (src/cli/band_edge.c)."""
    count = 8
    freq = ffi.new("double[]", count)
    found = ffi.new("size_t *")
    if lib.eqtune_modes(model, count, f_Hz, freq, found, ffi.NULL) != lib.EQTUNE_OK or found[0] == 0:
        return []
    n = found[0]
    info = ffi.new("eqtune_mode_info[]", n)
    units = lib.eqtune_model_vehicle(model).equipment_count
    unit_energy = ffi.new("double[]", max(units, 1) * n)
    out = []
    if lib.eqtune_modes_describe(model, n, freq, info, unit_energy, ffi.NULL) == lib.EQTUNE_OK:
        for k in range(n):
            if len(out) < 2 and info[k].kind in (lib.EQTUNE_MODE_BODY_BOUNCE,
                                                 lib.EQTUNE_MODE_BODY_PITCH):
                out.append(info[k].frequency_Hz)
    return out


def _first_valley(ws, f0, f1, step):
    """The first local minimum of the envelope above f0 on the step grid (below f1), or NaN;
    the grid and its chunks as the command builds them, so that the values are the same."""
    chunk = 256
    f = ffi.new("double[]", chunk)
    E = ffi.new("double[]", chunk)
    pos = ffi.new("double[]", chunk)
    prev = prev_f = math.nan
    start = f0
    while start < f1:
        n = 0
        while n < chunk and start + float(n) * step <= f1:
            f[n] = start + float(n) * step
            n += 1
        if n == 0 or lib.eqtune_envelope_at(ws, n, f, E, pos, ffi.NULL) != lib.EQTUNE_OK:
            return math.nan
        for i in range(n):
            if not math.isnan(prev) and E[i] > prev:
                return prev_f
            prev, prev_f = E[i], f[i]
        start += float(n) * step
    return math.nan


def band_edge_find(model, ws, an, r):
    # an: a pointer eqtune_analysis *
    """The band-edge rule's finding (src/cli/band_edge.c, band_edge_find): envelope_max at a
    band edge, the rigid-body modes below the band and the band that would start past the
    envelope's first minimum above them (remedy_low_Hz, NaN when none is found)."""
    fm = r.envelope_max_frequency_Hz
    f = {"at_edge": fm == an.band_Hz[0] or fm == an.band_Hz[1], "lower": False, "edge_Hz": 0.0,
         "value": 0.0, "rigid_Hz": [], "remedy_low_Hz": math.nan}
    if not f["at_edge"]:
        return f
    f.update(lower=fm == an.band_Hz[0], edge_Hz=fm, value=r.envelope_max)
    if not f["lower"]:
        return f
    f["rigid_Hz"] = _rigid_modes_below(model, an.band_Hz[1])
    start = an.band_Hz[0]
    for fr in f["rigid_Hz"]:
        start = max(start, fr)
    npts = ffi.new("size_t *")
    points = lib.eqtune_envelope_ws_points(ws, npts)
    own = ffi.new("eqtune_envelope_ws **")
    if lib.eqtune_envelope_ws_create_at(model, an, npts[0], points, own, ffi.NULL) != lib.EQTUNE_OK:
        return f
    try:
        valley = _first_valley(own[0], start, an.band_Hz[1], an.step_Hz)
    finally:
        lib.eqtune_envelope_ws_destroy(own[0])
    if math.isnan(valley):
        return f
    F = math.ceil(valley * 10.0 - 1e-9) / 10.0
    if not F < an.band_Hz[1]:
        return f
    a2 = ffi.new("eqtune_analysis *", an[0])
    a2.band_Hz[0] = F
    if a2.step_Hz > a2.band_Hz[1] - a2.band_Hz[0]:
        return f
    w2 = ffi.new("eqtune_envelope_ws **")
    r2 = ffi.new("eqtune_envelope_summary *")
    if lib.eqtune_envelope_ws_create_at(model, a2, npts[0], points, w2, ffi.NULL) == lib.EQTUNE_OK:
        if (lib.eqtune_envelope_summarize(w2[0], r2, ffi.NULL, ffi.NULL) == lib.EQTUNE_OK
                and r2.envelope_max_frequency_Hz != F):
            f["remedy_low_Hz"] = F
    lib.eqtune_envelope_ws_destroy(w2[0])
    return f


def _needs_comfort(kind):
    return bool(lib.eqtune_objective_kind_needs(kind) & lib.EQTUNE_NEEDS_COMFORT)


def band_edge_sets_objective(spec, an, r):
    # spec, r: the structs (eqtune_objective_spec, eqtune_envelope_summary) themselves
    """Whether the objective's value is envelope_max at a band edge (band_edge_sets_objective)."""
    fm = r.envelope_max_frequency_Hz
    if fm != an.band_Hz[0] and fm != an.band_Hz[1]:
        return False
    if lib.eqtune_objective_kind_info_of(spec.kind) == ffi.NULL or _needs_comfort(spec.kind):
        return False
    if spec.kind == lib.EQTUNE_OBJECTIVE_WEIGHTED:
        return not r.has_peak1 and not r.has_peak2
    return lib.eqtune_objective_value(ffi.addressof(spec), ffi.addressof(r)) == r.envelope_max


def band_edge_sentence(f, an, kind):
    """The band-edge rule's sentence with its remedy (band_edge_sentence)."""
    v = "" if math.isnan(f["value"]) else "%.6g " % f["value"]
    e = format_real(f["edge_Hz"])
    hi = format_real(an.band_Hz[1])
    rigid = f["rigid_Hz"]
    if f["lower"] and len(rigid) == 2:
        cause = ("the tail of the body's rigid-body bounce and pitch (%.3g and %.3g Hz) below the "
                 "band" % (rigid[0], rigid[1]))
    elif f["lower"] and len(rigid) == 1:
        cause = "the tail of the body's rigid-body mode at %.3g Hz below the band" % rigid[0]
    else:
        cause = "the tail of a resonance %s the band" % ("below" if f["lower"] else "above")
    remedy = ""
    if not math.isnan(f["remedy_low_Hz"]):
        remedy = (", or --set analysis.band_Hz=[%s,%s] (the band from the envelope's first "
                  "minimum above them)" % (format_real(f["remedy_low_Hz"]), hi))
    if kind == lib.EQTUNE_OBJECTIVE_ENVELOPE_MAX:
        return ("envelope_max %slies at the band edge %s Hz: it is %s, and an objective set by it "
                "hardly depends on the layout or the mounts; use --set optimize.objective=peak_max "
                "(the highest peak inside the band)%s" % (v, e, cause, remedy))
    return ("envelope_max %slies at the band edge %s Hz: it is %s; the objective %s does not use it"
            % (v, e, cause, text(lib.eqtune_objective_kind_name(kind))))


def warnings(analysis, r, peaks, edge, kind, max_count=8):
    """The envelope's warnings as the command writes them (src/cli/session.c,
    envelope_warnings): the band-edge rule (not for a comfort objective), and peaks higher
    than peak1/peak2 that the pairing rule does not count."""
    out = []
    if edge["at_edge"] and not _needs_comfort(kind):
        out.append(band_edge_sentence(edge, analysis, kind))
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


def search_tail(d, out, conflicts, design_peaks, mounts_):
    """constraints, violated, conflicts, peaks, warnings, start, mounts (opt_common.c)."""
    return {"constraints": constraints(out.constraint_count, out.constraints),
            "violated": violated(out.constraint_count, out.constraints),
            "conflicts": conflicts,
            "peaks": design_peaks["peaks"], "warnings": design_peaks["warnings"],
            "start": point(d, out.start), "mounts": mounts_}


def _percent(recommended, estimate):
    """(recommended - estimate) / estimate in per cent (src/cli/fixed_point.c)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return number(float(100.0 * (np.float64(recommended) - estimate) / np.float64(estimate)))


def fixed_point(f, e):
    """One unit's entry of "fixed_point": the estimate f (eqtune_fixed_point) and the
    recommendation e (the unit at the design), with how far apart they are."""
    return {"mass_ratio": f.mass_ratio, "frequency_Hz": f.frequency_Hz,
            "damping_ratio": f.damping_ratio, "bending_Hz": f.bending_Hz,
            "modal_mass_kg": f.modal_mass_kg, "recommended_frequency_Hz": e.frequency_Hz,
            "frequency_difference_percent": _percent(e.frequency_Hz, f.frequency_Hz),
            "recommended_damping_ratio": e.damping_ratio,
            "damping_difference_percent": _percent(e.damping_ratio, f.damping_ratio)}


def number(x):
    """x as the command's JSON gives it: None for NaN and infinities (null)."""
    return x if math.isfinite(x) else None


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


def _design_text(d, x):
    """The design's variables as the command's table prints them ("%.6g"): designs with the
    same text are the same design for a reader (src/cli/pareto_cmd.c)."""
    return " ".join("%.6g" % x[v] for v in range(lib.eqtune_design_dimension(d)))


def front_view(front, d, objectives, analysis, max_shown):
    """The front for people (src/cli/pareto_cmd.c): designs that print as the previous
    distinct one merged, the knee (eqtune_pareto_knee), up to max_shown spread evenly along the
    front plus the knee (eqtune_pareto_spread), the neighbours whose peak1/peak2 is not the
    same peak (eqtune_pareto_peak_jumps). Returns {"distinct": count, "knee": index,
    "shown": int array, "jumps": unsigned array}."""
    nf = front.count
    use = ffi.new("int[]", max(nf, 1))
    shown = ffi.new("int[]", max(nf, 1))
    jumps = ffi.new("unsigned[]", max(nf, 1))
    fv = ffi.new("double[]", max(2 * nf, 1))
    n_distinct = 0
    prev = None
    for i in range(nf):
        fv[2 * i] = front.points[i].f[0]
        fv[2 * i + 1] = front.points[i].f[1]
        cur = _design_text(d, front.points[i].x)
        use[i] = 1 if i == 0 or cur != prev else 0
        if use[i]:
            n_distinct += 1
            prev = cur
    knee = lib.eqtune_pareto_knee(nf, fv, use) if nf else 0
    lib.eqtune_pareto_spread(nf, fv, use, max_shown, shown)
    if nf:
        shown[knee] = 1
    mask = 0
    for k in objectives:
        if k == lib.EQTUNE_OBJECTIVE_PEAK1:
            mask |= 1
        if k == lib.EQTUNE_OBJECTIVE_PEAK2:
            mask |= 2
        if k == lib.EQTUNE_OBJECTIVE_WEIGHTED:
            mask |= 3
    if nf:
        lib.eqtune_pareto_peak_jumps(front, d, analysis.band_Hz[1] - analysis.band_Hz[0], mask, jumps)
    return {"distinct": n_distinct, "knee": knee, "shown": shown, "jumps": jumps}


def whatif_command(path, d, x):
    """"eqtune whatif PROBLEM --set equipment.UNIT.PARAM=VALUE ...": design x as overrides of
    the problem file, every unit a target sets, each value the shortest text that reads back
    as the same number (src/cli/pareto_cmd.c, whatif_command)."""
    plain = path != "" and all(c.isascii() and (c.isalnum() or c in "_-./+,") for c in path)
    out = ("eqtune whatif %s" if plain else "eqtune whatif '%s'") % path
    base = lib.eqtune_design_base(d)
    count = ffi.new("size_t *")
    for v in range(lib.eqtune_design_dimension(d)):
        units = lib.eqtune_design_units(d, v, count)
        num = format_number(x[v])
        param = text(lib.eqtune_param_name(lib.eqtune_design_param(d, v)))
        for u in range(count[0]):
            out += " --set equipment.%s.%s=%s" % (text(base.equipment[units[u]].name), param, num)
    return out


def robust_reported(k, optimised, comfort):
    """Whether `eqtune robust` reports objective kind k (robust_cmd.c): the envelope kinds, the
    optimised one, the comfort ones when computed; "weighted" only when optimised."""
    if k == optimised:
        return True
    if lib.eqtune_objective_kind_needs(k) & lib.EQTUNE_NEEDS_COMFORT:
        return bool(comfort)
    return k != lib.EQTUNE_OBJECTIVE_WEIGHTED


def robust_summary(column):
    """min, p05, p50, p95, max, mean, std of one kind's samples, with the library's statistics
    (NumPy's pairwise sums, linear quantiles), as `eqtune robust`'s quantiles."""
    n = len(column)
    col = ffi.new("double[]", [float(x) for x in column])
    scratch = ffi.new("double[]", n)
    mean = lib.eqtune_sample_mean(col, n)
    std = lib.eqtune_sample_std(col, n, scratch)
    sorted_ = [float(x) for x in column]
    if any(math.isnan(x) for x in sorted_):
        # the command's insertion sort, whose order NaN (a missing peak) decides
        for i in range(1, n):
            x = sorted_[i]
            j = i
            while j > 0 and sorted_[j - 1] > x:
                sorted_[j] = sorted_[j - 1]
                j -= 1
            sorted_[j] = x
    else:
        sorted_.sort()  # stable, as the insertion sort: the same sequence
    s = ffi.new("double[]", sorted_)
    return {"min": number(s[0]), "p05": number(lib.eqtune_quantile_sorted(s, n, 0.05)),
            "p50": number(lib.eqtune_quantile_sorted(s, n, 0.5)),
            "p95": number(lib.eqtune_quantile_sorted(s, n, 0.95)), "max": number(s[n - 1]),
            "mean": number(mean), "std": number(std)}
