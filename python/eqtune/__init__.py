"""eqtune from Python: a thin layer over the C library libeqtune (docs/python.md).

    import eqtune
    with eqtune.load("problems/paper.cfg") as p:
        print(p.peaks()["peak1"])
        h = p.frf([0.0, 12.5], [5.0, 9.0])        # complex, shape (2, 2)
        p.set("equipment.eq1.position_m", 17)
        print(p.evaluate("envelope_max"))

Results are plain dicts with the keys of the command's JSON (`eqtune COMMAND --format json`),
NumPy arrays for the arrays of numbers. Errors raise eqtune.Error or its subclasses BadInput
(the command's exit status 2), Infeasible (3) and Interrupted (Ctrl-C during a search). Every
call that computes releases the GIL (cffi does around each C call), so threads run in
parallel; a Problem may be used by several threads at once, except for set() and close().
"""
import math
import os
import tempfile
import threading
import weakref

import numpy as np

from . import _results as _r
from ._eqtune_ffi import ffi, lib
from ._vehicle import Body, Bogies, Damping, Equipment, Excitation, Suspension, Vehicle, problem_text

__all__ = ["Error", "BadInput", "Infeasible", "Interrupted", "Problem", "load", "build",
           "objective_kinds", "version", "Vehicle", "Body", "Damping", "Bogies", "Suspension",
           "Equipment", "Excitation"]


class Error(Exception):
    """An eqtune failure; `message` is the library's one sentence, `code` its status name."""

    def __init__(self, message, code=None, result=None):
        super().__init__(message)
        self.message = message
        self.code = code
        #: the result computed before the failure, when there is one (Infeasible, Interrupted)
        self.result = result


class BadInput(Error):
    """Invalid problem file, override or argument (the command's exit status 2); the message
    names the file, the line where known, the key, what was found and what is expected."""


class Infeasible(Error):
    """No design satisfies the constraints (exit status 3); `result` holds the document the
    command prints in that case (with "feasible": false and the violated constraints)."""


class Interrupted(Error, KeyboardInterrupt):
    """A search stopped by Ctrl-C (SIGINT); `result` holds the best design so far. Also a
    KeyboardInterrupt, so that `except KeyboardInterrupt` still catches it."""


_STATUS_NAMES = {}
for _name in ("EQTUNE_OK", "EQTUNE_EINVAL", "EQTUNE_ENOMEM", "EQTUNE_EIO", "EQTUNE_ENUMERIC",
              "EQTUNE_ELAPACK", "EQTUNE_EPARSE", "EQTUNE_EINFEASIBLE", "EQTUNE_EINTERRUPTED"):
    _STATUS_NAMES[getattr(lib, _name)] = _name[len("EQTUNE_"):].lower()
_BAD_INPUT = {lib.EQTUNE_EINVAL, lib.EQTUNE_EPARSE, lib.EQTUNE_EIO}


def _raise(status, err, prefix=""):
    msg = prefix + (_r.text(err.msg) or _r.text(lib.eqtune_strerror(status)))
    code = _STATUS_NAMES.get(status, str(status))
    if status in _BAD_INPUT:
        raise BadInput(msg, code)
    if status == lib.EQTUNE_EINFEASIBLE:
        raise Infeasible(msg, code)
    if status == lib.EQTUNE_EINTERRUPTED:
        raise Interrupted(msg, code)
    raise Error(msg, code)


def _check(status, err, prefix=""):
    if status != lib.EQTUNE_OK:
        _raise(status, err, prefix)


def version():
    """The library's version, e.g. "0.1.0"."""
    return _r.text(lib.eqtune_version())


def objective_kinds():
    """The objective table: {name: description}, in the library's order (every kind that
    evaluate() and the problem file's optimize.objective accept)."""
    kinds = {}
    k = 0
    while True:
        if lib.eqtune_objective_kind_info_of(k) == ffi.NULL:
            return kinds
        kinds[_r.text(lib.eqtune_objective_kind_name(k))] = _r.text(
            lib.eqtune_objective_kind_description(k))
        k += 1


def _override_text(key, value):
    """KEY=VALUE for --set: numbers as the shortest decimal that reads back as the same
    double, booleans true/false, sequences as [a, b, ...]; a str is passed as written (libconfig
    syntax, a bare word being a string, as on the command line)."""
    def fmt(v):
        if isinstance(v, (bool, np.bool_)):
            return "true" if v else "false"
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        if isinstance(v, (float, np.floating)):
            return repr(float(v))
        if isinstance(v, str):
            return v
        if isinstance(v, (list, tuple, np.ndarray)):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        raise BadInput("override %s: found a %s, expected a number, a bool, a str or a list"
                       % (key, type(v).__name__), "einval")
    if not isinstance(key, str) or not key:
        raise BadInput("override key: found %r, expected a dotted key such as "
                       "\"equipment.eq1.position_m\"" % (key,), "einval")
    return "%s=%s" % (key, fmt(value))


def _load_problem(path, overrides):
    err = ffi.new("eqtune_error *")
    out = ffi.new("eqtune_problem **")
    keep = [ffi.new("char[]", o.encode()) for o in overrides]
    arr = ffi.new("const char *[]", keep) if keep else ffi.NULL
    st = lib.eqtune_problem_load(path.encode(), len(keep), arr, out, err)
    _check(st, err)
    return ffi.gc(out[0], lib.eqtune_problem_destroy)


def load(path, overrides=None):
    """Load and validate a problem file; `overrides` a dict {KEY: value} with the keys of
    `--set` (applied in order, before validation). Raises BadInput with the command's message."""
    p = Problem.__new__(Problem)
    p._path = str(path)
    p._overrides = [_override_text(k, v) for k, v in (overrides or {}).items()]
    p._lock = threading.Lock()
    p._ptr = _load_problem(p._path, p._overrides)
    return p


def build(vehicle, analysis=None, optimize=None, track=None, comfort=None, overrides=None):
    """A problem from a Vehicle built in Python (dataclasses with the problem file's keys) and
    the other sections as dicts of their keys, e.g. analysis={"band_Hz": [3, 25]}. It is
    written as a problem file (Problem.text; in a temporary file that lives as long as the
    Problem) and loaded like any other, so the library's defaults and rules apply and a
    BadInput message names the line of that text."""
    try:
        text = problem_text(vehicle, analysis=analysis, optimize=optimize, track=track,
                            comfort=comfort)
    except ValueError as e:
        raise BadInput(str(e), "einval") from None
    fd, path = tempfile.mkstemp(prefix="eqtune-vehicle-", suffix=".cfg")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        p = load(path, overrides)
    except BaseException:
        os.unlink(path)
        raise
    p.text = text
    weakref.finalize(p, os.unlink, path)
    return p


def _doubles(values, name, lo=None, hi=None, what="numbers"):
    """A 1-D float64 array of finite values within [lo, hi]; BadInput naming `name` else."""
    try:
        a = np.ascontiguousarray(np.atleast_1d(np.asarray(values, dtype=np.float64)))
    except (TypeError, ValueError):
        raise BadInput("%s: found %r, expected %s" % (name, values, what), "einval") from None
    if a.ndim != 1 or a.size == 0:
        raise BadInput("%s: found an array of shape %s, expected a non-empty list of %s"
                       % (name, a.shape, what), "einval")
    ok = np.isfinite(a)
    if lo is not None:
        ok &= (a >= lo) & (a <= hi)
    if not ok.all():
        v = a[np.argmin(ok)]
        rng = " (%s to %s)" % (_r._g(lo, 6), _r._g(hi, 6)) if lo is not None else ""
        raise BadInput("%s: found %s, expected %s%s" % (name, _r._g(v, 6), what, rng), "einval")
    return a


class _Owned:
    """C objects created by one call, destroyed when it ends (whatever happens)."""

    def __init__(self):
        self.items = []

    def add(self, ptr, destroy):
        self.items.append((ptr, destroy))
        return ptr

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for ptr, destroy in reversed(self.items):
            destroy(ptr)
        self.items.clear()


def _interruptible(work):
    """Run work(stop) where stop is the library's interrupt hook (a sig_atomic_t the searches
    poll, as the command's signal flag). In the main thread the work runs on a helper thread
    so that the main thread stays free to receive SIGINT: KeyboardInterrupt there sets the flag
    and waits for the search to stop at its next evaluation. Returns (work's value,
    interrupted)."""
    stop = ffi.new("sig_atomic_t *")
    if threading.current_thread() is not threading.main_thread():
        return work(stop), False
    box = {}
    done = threading.Event()

    def run():
        try:
            box["value"] = work(stop)
        except BaseException as e:  # re-raised in the caller's thread
            box["error"] = e
        finally:
            done.set()

    t = threading.Thread(target=run, name="eqtune-search", daemon=True)
    t.start()
    interrupted = False
    # wait on an Event, not on Thread.join: a join interrupted by KeyboardInterrupt may report
    # the thread finished while it still runs (and still uses the C objects)
    while not done.is_set():
        try:
            done.wait()
        except KeyboardInterrupt:
            interrupted = True
            stop[0] = 1
    t.join()
    if "error" in box:
        raise box["error"]
    return box["value"], interrupted or bool(stop[0])


_PARETO_SHOWN = 20  # designs spread along the front for people, as the command's table


def _at_bound(v, x):
    """Where a recommendation x sits against variable v's bounds, to 1e-3 of the range (the
    range scan's precision): 0 inside, 1 at the lower bound, 2 at the upper (tune_cmd.c)."""
    eps = 1e-3 * (v.max - v.min)
    return 1 if x <= v.min + eps else 2 if x >= v.max - eps else 0


class Problem:
    """A loaded problem file (eqtune.load). Use it as a context manager, or call close(), to
    free it at once; otherwise the garbage collector frees it."""

    def __init__(self, path, overrides=None):
        other = load(path, overrides)
        self.__dict__.update(other.__dict__)
        other._ptr = None

    # ---- life cycle ---------------------------------------------------------------------------

    def close(self):
        """Free the C problem now (the object is unusable afterwards)."""
        with self._lock:
            if self._ptr is not None:
                ffi.release(self._ptr)
                self._ptr = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _p(self):
        p = self._ptr
        if p is None:
            raise Error("the problem is closed", "einval")
        return p

    @property
    def path(self):
        return self._path

    @property
    def overrides(self):
        """The KEY=VALUE overrides applied so far, in order."""
        return list(self._overrides)

    def set(self, key, value):
        """As `--set KEY=VALUE`, on this object: the file is read again with every override so
        far plus this one. On BadInput the problem stays as it was."""
        text = _override_text(key, value)
        with self._lock:
            new = _load_problem(self._path, self._overrides + [text])
            self._overrides.append(text)
            old, self._ptr = self._ptr, new
        if old is not None:
            ffi.release(old)

    # ---- building blocks ------------------------------------------------------------------------

    def _model(self, own, p, vehicle=None):
        err = ffi.new("eqtune_error *")
        m = ffi.new("eqtune_model **")
        v = vehicle if vehicle is not None else ffi.addressof(p, "vehicle")
        _check(lib.eqtune_model_create(v, m, err), err, self._prefix(p))
        return own.add(m[0], lib.eqtune_model_destroy)

    def _ws(self, own, p, model):
        err = ffi.new("eqtune_error *")
        w = ffi.new("eqtune_envelope_ws **")
        _check(lib.eqtune_envelope_ws_create(model, ffi.addressof(p, "analysis"), w, err), err,
               self._prefix(p))
        return own.add(w[0], lib.eqtune_envelope_ws_destroy)

    @staticmethod
    def _prefix(p):
        return _r.text(p.path) + ": "

    def _peaks_of(self, p, vehicle=None, kind=None):
        """(peaks, peak1, peak2, envelope_max, scan, evaluations, warnings of a vehicle; the
        band-edge finding). kind: the objective the warnings are for (default the optimize
        section's, else envelope_max, as the command's peaks)."""
        if kind is None:
            kind = lib.EQTUNE_OBJECTIVE_ENVELOPE_MAX
            k = ffi.new("eqtune_objective_kind *")
            if p.optimize.present and lib.eqtune_objective_kind_from_name(p.optimize.objective, k):
                kind = k[0]
        err = ffi.new("eqtune_error *")
        r = ffi.new("eqtune_envelope_summary *")
        peaks = ffi.new("const eqtune_peak **")
        an = ffi.addressof(p, "analysis")
        with _Owned() as own:
            model = self._model(own, p, vehicle)
            ws = self._ws(own, p, model)
            _check(lib.eqtune_envelope_summarize(ws, r, peaks, err), err, self._prefix(p))
            edge = _r.band_edge_find(model, ws, an, r)
            out = {"peaks": [_r.peak(peaks[0][k]) for k in range(r.peak_count)]}
            out.update(_r.peak_pair(r))
            # the command writes envelope_max after the pair
            out["envelope_max"] = out.pop("envelope_max")
            out["scan"] = _r.text(lib.eqtune_scan_name(p.analysis.scan))
            out["evaluations"] = r.evaluations
            out["warnings"] = _r.warnings(an, r[0], peaks[0], edge, kind)
        return out, edge

    # ---- the commands ---------------------------------------------------------------------------

    def peaks(self):
        """The envelope's peaks (`eqtune peaks`): {"peaks": [...], "peak1", "peak2",
        "envelope_max", "scan", "evaluations", "warnings"}."""
        return self._peaks_of(self._p())[0]

    def envelope(self, freq_Hz=None):
        """The upper envelope over the body (`eqtune envelope [--freq ...]`): {"frequency_Hz",
        "value", "position_m"} as arrays; default the band grid."""
        p = self._p()
        err = ffi.new("eqtune_error *")
        with _Owned() as own:
            ws = self._ws(own, p, self._model(own, p))
            if freq_Hz is None:
                n = ffi.new("size_t *")
                grid = lib.eqtune_envelope_ws_grid(ws, n)
                f = _r.array(grid, n[0])
            else:
                f = _doubles(freq_Hz, "freq_Hz", 1e-3, 1e4, "frequencies in Hz")
            value = np.empty(f.size)
            pos = np.empty(f.size)
            _check(lib.eqtune_envelope_at(ws, f.size, ffi.from_buffer("double[]", f),
                                          ffi.from_buffer("double[]", value),
                                          ffi.from_buffer("double[]", pos), err), err,
                   self._prefix(p))
        return {"frequency_Hz": f, "value": value, "position_m": pos}

    def frf(self, x_m, freq_Hz):
        """The complex response H(x, f) in the problem's quantity (analysis.quantity), per
        unit track amplitude: a complex array of shape (len(x_m), len(freq_Hz))."""
        p = self._p()
        L = p.vehicle.body.length_m
        x = _doubles(x_m, "x_m", 0.0, L, "positions on the body in m")
        f = _doubles(freq_Hz, "freq_Hz", 1e-3, 1e4, "frequencies in Hz")
        err = ffi.new("eqtune_error *")
        h = np.empty((x.size, f.size), dtype=np.complex128)
        with _Owned() as own:
            model = self._model(own, p)
            s = ffi.new("eqtune_solver **")
            _check(lib.eqtune_solver_create(model, x.size, ffi.from_buffer("double[]", x), s, err),
                   err, self._prefix(p))
            solver = own.add(s[0], lib.eqtune_solver_destroy)
            _check(lib.eqtune_py_frf(solver, f.size, ffi.from_buffer("double[]", f),
                                     p.analysis.quantity, x.size, ffi.from_buffer("double[]", h),
                                     err), err, self._prefix(p))
        return h

    def modes(self, count=None, max_Hz=None):
        """Undamped natural frequencies with their labels and kinetic-energy shares (`eqtune
        modes [--count N] [--max-Hz F]`): {"frequencies_Hz": array, "modes": [...]}."""
        p = self._p()
        count = 10 if count is None else count
        if not isinstance(count, (int, np.integer)) or isinstance(count, bool) or not 1 <= count <= 1000:
            raise BadInput("count: found %r, expected an integer from 1 to 1000" % (count,), "einval")
        max_Hz = 0.0 if max_Hz is None else float(max_Hz)
        if not (math.isfinite(max_Hz) and max_Hz >= 0):
            raise BadInput("max_Hz: found %r, expected a frequency > 0 in Hz" % (max_Hz,), "einval")
        err = ffi.new("eqtune_error *")
        fr = ffi.new("double[]", int(count))
        found = ffi.new("size_t *")
        v = p.vehicle
        nu = v.equipment_count
        names = [_r.text(v.equipment[j].name) for j in range(nu)]
        with _Owned() as own:
            model = self._model(own, p)
            _check(lib.eqtune_modes(model, int(count), max_Hz, fr, found, err), err, self._prefix(p))
            n = found[0]
            info = ffi.new("eqtune_mode_info[]", max(n, 1))
            unit_energy = ffi.new("double[]", max(n * nu, 1))
            if n:
                _check(lib.eqtune_modes_describe(model, n, fr, info, unit_energy, err), err,
                       self._prefix(p))
            modes = []
            named = ffi.new("size_t[]", max(nu, 1))
            for i in range(n):
                m = info[i]
                share = {"body": m.energy_body, "bogie1": m.energy_bogie[0],
                         "bogie2": m.energy_bogie[1]}
                for j in range(nu):
                    share[names[j]] = m.energy_unit[j]
                nn = lib.eqtune_mode_named_units(model, ffi.addressof(info[i]), named)
                size = lib.eqtune_mode_label(model, ffi.addressof(info[i]), ffi.NULL, 0) + 1
                label = ffi.new("char[]", size)
                lib.eqtune_mode_label(model, ffi.addressof(info[i]), label, size)
                modes.append({"frequency_Hz": fr[i],
                              "kind": _r.text(lib.eqtune_mode_kind_name(m.kind)),
                              "order": m.order, "unit": names[m.unit] if m.unit >= 0 else None,
                              "units": [names[named[k]] for k in range(nn)],
                              "label": _r.text(label), "energy_share": share})
        return {"frequencies_Hz": _r.array(fr, n), "modes": modes}

    def comfort(self, speeds_kmh=None):
        """Ride comfort under the track spectrum (`eqtune comfort [--speeds ...]`, interface
        spec §4): {"spectrum", "points_m", "results": [per speed], "worst"}."""
        if speeds_kmh is not None:
            s = _doubles(speeds_kmh, "speeds_kmh", 1e-3, 1e4, "speeds in km/h")
            with self._lock:
                ptr = _load_problem(self._path, self._overrides +
                                    [_override_text("comfort.speeds_kmh", list(s))])
            try:
                return self._comfort(ptr)
            finally:
                ffi.release(ptr)
        return self._comfort(self._p())

    def _comfort(self, p):
        pre = self._prefix(p)
        if not p.has_track:
            raise BadInput(pre + "track: found nothing, expected a section track = { spectrum = "
                           "\"german_low\"; } for the comfort command", "einval")
        issue = ffi.new("eqtune_issue *")
        if not lib.eqtune_comfort_check(ffi.addressof(p, "comfort"),
                                        ffi.addressof(p.vehicle, "excitation"), issue):
            raise BadInput(pre + "%s: found %s, expected %s" % (_r.text(issue.key),
                           _r.text(issue.found), _r.text(issue.expected)), "einval")
        # the comfort points: the analysis' response points, or the seats (comfort.points)
        vehicle, step = ffi.addressof(p, "vehicle"), p.analysis.response_step_m
        n = lib.eqtune_comfort_points(ffi.addressof(p, "comfort"), vehicle, step, ffi.NULL)
        x = ffi.new("double[]", max(n, 1))
        lib.eqtune_comfort_points(ffi.addressof(p, "comfort"), vehicle, step, x)
        err = ffi.new("eqtune_error *")
        res = ffi.new("const eqtune_comfort_result **")
        with _Owned() as own:
            t = ffi.new("eqtune_track **")
            _check(lib.eqtune_track_create(ffi.addressof(p, "track"), t, err), err, pre)
            track = own.add(t[0], lib.eqtune_track_destroy)
            # the spectrum's breaks, where the comfort quadrature splits its pieces (comfort.h)
            spec = ffi.new("eqtune_comfort_spec *", p.comfort)
            nb = lib.eqtune_track_breaks_n_per_m(track, 0, ffi.NULL)
            breaks = ffi.new("double[]", max(nb, 1))
            lib.eqtune_track_breaks_n_per_m(track, nb, breaks)
            spec.spectrum_break_count = nb
            spec.spectrum_breaks_n_per_m = breaks
            support = ffi.new("double[2]")
            lib.eqtune_track_support_n_per_m(track, support)
            w = ffi.new("eqtune_comfort_ws **")
            _check(lib.eqtune_comfort_ws_create(spec,
                                                ffi.addressof(p.vehicle, "excitation"), n, x,
                                                ffi.addressof(lib, "eqtune_track_psd_cb"), track,
                                                support, w, err), err, pre)
            ws = own.add(w[0], lib.eqtune_comfort_ws_destroy)
            lib.eqtune_comfort_ws_set_strokes(ws, 1)  # the mounts' strokes, as the command
            _check(lib.eqtune_comfort_eval(ws, ffi.addressof(p, "vehicle"), res, err), err, pre)
            r = res[0]
            names = []
            while True:
                nm = lib.eqtune_comfort_index_name(len(names))
                if nm == ffi.NULL:
                    break
                names.append(_r.text(nm))
            ni, npt = len(names), r.point_count
            values = _r.array(r.values, r.speed_count * ni * npt).reshape(r.speed_count, ni, npt)
            results = []
            for s in range(r.speed_count):
                row = {"speed_kmh": r.speeds_kmh[s]}
                for i, nm in enumerate(names):
                    row[nm] = values[s, i].copy()
                row["worst"] = {nm: {"value": r.per_speed[s * ni + i].value,
                                     "position_m": r.per_speed[s * ni + i].position_m}
                                for i, nm in enumerate(names)}
                results.append(row)
            doc = {"spectrum": _r.text(lib.eqtune_spectrum_name(p.track.kind)),
                   "points_m": _r.array(r.points_m, npt), "results": results,
                   "worst": {nm: {"value": r.worst[i].value, "position_m": r.worst[i].position_m,
                                  "speed_kmh": r.worst[i].speed_kmh}
                             for i, nm in enumerate(names)}}
            # each elastic unit's static deflection and 3-sigma mount stroke (mm) per speed
            v = p.vehicle
            mounts = []
            for u in range(min(v.equipment_count, r.unit_count)):
                e = v.equipment[u]
                if e.mount != lib.EQTUNE_MOUNT_ELASTIC:
                    continue
                rms = _r.array(r.stroke_rms_m, r.speed_count * r.unit_count)
                mounts.append({"name": _r.text(e.name), "frequency_Hz": e.frequency_Hz,
                               "static_deflection_mm": lib.eqtune_static_deflection_mm(e.frequency_Hz),
                               "stroke_mm": 3000.0 * rms[u::r.unit_count]})
            if any(v.equipment[j].mount == lib.EQTUNE_MOUNT_ELASTIC for j in range(v.equipment_count)):
                doc["mounts"] = mounts
            return doc

    # ---- objectives -----------------------------------------------------------------------------

    def _settings(self, p):
        err = ffi.new("eqtune_error *")
        s = ffi.new("eqtune_optimizer_settings *")
        _check(lib.eqtune_problem_optimizer_settings(p, s, err), err)
        return s

    @staticmethod
    def _kind(kind):
        k = ffi.new("eqtune_objective_kind *")
        if not isinstance(kind, str) or not lib.eqtune_objective_kind_from_name(kind.encode(), k):
            raise BadInput("objective kind: found %r, expected one of %s"
                           % (kind, ", ".join(objective_kinds())), "einval")
        return k[0]

    def evaluate(self, kind=None):
        """The value of the objective `kind` (a name of objective_kinds(); default the problem's
        optimize.objective) for the design as it is: one eqtune_objective_evaluate call."""
        p = self._p()
        s = self._settings(p)
        spec = ffi.addressof(s, "objective")
        if kind is not None:
            spec.kind = self._kind(kind)
        value = ffi.new("double *")
        err = ffi.new("eqtune_error *")
        _check(lib.eqtune_objective_evaluate(ffi.addressof(p, "vehicle"), ffi.addressof(p, "analysis"),
                                             spec, value, ffi.NULL, err), err, self._prefix(p))
        return value[0]

    # ---- optimisation ---------------------------------------------------------------------------

    def _design(self, own, p, frequencies_only):
        """The design variables as the command builds them (src/cli/opt_common.c): all of the
        optimize section's, or for tune its frequency_Hz ones, else one frequency shared by
        every elastic unit (2-20 Hz)."""
        pre = self._prefix(p)
        o = p.optimize
        keep = []
        for i in range(o.variable_count):
            v = o.variables[i]
            if frequencies_only:
                param = ffi.new("eqtune_param *")
                units = ffi.new("size_t[]", max(p.vehicle.equipment_count, 1))
                count = ffi.new("size_t *")
                ok = lib.eqtune_target_resolve(ffi.addressof(p, "vehicle"), v.target, param, units,
                                               count, ffi.NULL)
                if not (ok and param[0] == lib.EQTUNE_PARAM_FREQUENCY):
                    continue
            keep.append((bytes(ffi.string(v.target)), v.min, v.max))
        if not keep and frequencies_only:
            elastic = any(p.vehicle.equipment[j].mount == lib.EQTUNE_MOUNT_ELASTIC
                          for j in range(p.vehicle.equipment_count))
            if not elastic:
                raise BadInput(pre + "tune: the vehicle has no elastically mounted unit to tune",
                               "einval")
            keep.append((b"*.frequency_Hz", 2.0, 20.0))
        if not keep:
            raise BadInput(pre + "optimize.variables: found none, expected at least one design "
                           "variable, e.g. variables = ( { target = \"eq1.position_m\"; min = "
                           "13.5; max = 20.5; } );", "einval")
        vars_ = ffi.new("eqtune_variable_spec[]", len(keep))
        for i, (t, lo, hi) in enumerate(keep):
            vars_[i].target = t
            vars_[i].min = lo
            vars_[i].max = hi
        err = ffi.new("eqtune_error *")
        d = ffi.new("eqtune_design **")
        _check(lib.eqtune_design_create(ffi.addressof(p, "vehicle"), len(keep), vars_, d, err), err,
               pre + "optimize.variables: ")
        return own.add(d[0], lib.eqtune_design_destroy)

    def _search_settings(self, own, p, threads):
        pre = self._prefix(p)
        s = self._settings(p)
        for key, name in (("global", s.global_algorithm), ("local", s.local_algorithm)):
            if name[0] != b"\0" and not lib.eqtune_algorithm_known(name):
                raise BadInput(pre + "optimize.algorithm.%s: found \"%s\", expected an NLopt "
                               "algorithm name (see eqtune optimize --help)" % (key, _r.text(name)),
                               "einval")
        if not isinstance(threads, (int, np.integer)) or isinstance(threads, bool) or threads < 0:
            raise BadInput("threads: found %r, expected an integer >= 0 (0: every processor)"
                           % (threads,), "einval")
        s.threads = lib.eqtune_sweep_threads(int(threads)) if threads != 1 else 1
        if s.objective.robust != ffi.NULL:
            # a robust problem's threads take the samples of each design, the search's designs
            # one at a time, as the command's do (docs/performance.md): on a copy of the robust
            # objective owned by this call, so that the problem shared by threads is not written
            ro = ffi.new("eqtune_robust_objective *", s.objective.robust[0])
            own.add(ro, lambda _ptr: None)
            ro.spec.threads = s.threads
            s.objective.robust = ro
            s.threads = 1
        return s

    def _design_peaks(self, p, d, x, kind):
        """The peaks and warnings of design x (for objective kind) and its band-edge finding."""
        eq = ffi.new("eqtune_equipment[]", max(p.vehicle.equipment_count, 1))
        v = ffi.new("eqtune_vehicle *")
        lib.eqtune_design_apply(d, x, v, eq)
        return self._peaks_of(p, v, kind)

    @staticmethod
    def _mounts(d, x):
        """"mounts": each unit elastic as given or at design x, both sides' mount values."""
        base = lib.eqtune_design_base(d)
        eq = ffi.new("eqtune_equipment[]", max(base.equipment_count, 1))
        v = ffi.new("eqtune_vehicle *")
        lib.eqtune_design_apply(d, x, v, eq)
        return _r.mounts(base, v)

    def _fixed_points(self, p, d, x):
        """"fixed_point": the tuned-absorber estimate of each elastic unit of design x
        (eqtune_fixed_point_estimate) beside its mount (src/cli/fixed_point.c)."""
        base = lib.eqtune_design_base(d)
        eq = ffi.new("eqtune_equipment[]", max(base.equipment_count, 1))
        v = ffi.new("eqtune_vehicle *")
        lib.eqtune_design_apply(d, x, v, eq)
        est = ffi.new("eqtune_fixed_point *")
        err = ffi.new("eqtune_error *")
        out = {}
        for j in range(base.equipment_count):
            e = eq[j]
            if e.mount != lib.EQTUNE_MOUNT_ELASTIC:
                continue
            name = _r.text(e.name)
            _check(lib.eqtune_fixed_point_estimate(v, j, est, err), err,
                   "%sthe fixed-point estimate of %s: " % (self._prefix(p), name))
            out[name] = _r.fixed_point(est[0], e)
        return out

    def _search(self, p, d, s, stop):
        """precheck, then the search (the command's opt_precheck_and_search)."""
        msg = ffi.new("char[]", 2048)
        n_conflicts = lib.eqtune_constraints_precheck(ffi.addressof(s, "constraints"), d, msg, 2048)
        run = ffi.new("eqtune_optimizer_settings *", s[0])
        if n_conflicts:
            run.global_algorithm = b""
            run.local_algorithm = b"LN_COBYLA"
            run.max_evaluations = 1
        run.stop = stop
        out = ffi.gc(ffi.new("eqtune_optimizer_outcome *"), lib.eqtune_optimizer_outcome_free)
        err = ffi.new("eqtune_error *")
        _check(lib.eqtune_optimize(d, ffi.addressof(p, "analysis"), run, out, err), err,
               self._prefix(p))
        return out, (_r.text(msg) if n_conflicts else None)

    @staticmethod
    def _finish(result, interrupted, feasible, pre, what):
        if interrupted:
            raise Interrupted(pre + "interrupted after %d evaluations: %s"
                              % (result.get("evaluations", 0), what), "einterrupted", result)
        if not feasible:
            why = result.get("conflicts") or "; ".join(result.get("violated", []))
            raise Infeasible(pre + "no design satisfies the constraints: " + why, "einfeasible",
                             result)
        return result

    def _robust_block(self, p, s, d, x, kinds):
        """The command's "robust" member for design x (src/cli/robust_block.c) with
        optimize.robust, else None: the statistic, the samples, each case's robust value of the
        kinds, their worst case or weighted mean, and the design's own (nominal) value; with two
        kinds (pareto) each value is a pair in the order of "objectives"."""
        if not p.robust:
            return None
        pre = self._prefix(p) + "the robust value of the design: "
        err = ffi.new("eqtune_error *")
        eq = ffi.new("eqtune_equipment[]", max(p.vehicle.equipment_count, 1))
        v = ffi.new("eqtune_vehicle *")
        lib.eqtune_design_apply(d, x, v, eq)
        nominal = []
        for k in kinds:
            spec = ffi.new("eqtune_objective_spec *", s.objective)
            spec.kind = k
            spec.robust = ffi.NULL  # the design's own value, without cases and scatter
            value = ffi.new("double *")
            _check(lib.eqtune_objective_evaluate(v, ffi.addressof(p, "analysis"), spec, value, ffi.NULL, err),
                   err, pre)
            nominal.append(value[0])
        out = ffi.new("eqtune_robust_result **")
        _check(lib.eqtune_robust_evaluate_design(s.objective.robust, v, out, err), err, pre)
        r = ffi.gc(out[0], lib.eqtune_robust_result_destroy)
        spec = ffi.addressof(p.robust_objective, "spec")

        def values(vals):
            return vals[0] if len(kinds) == 1 else np.array(vals)
        return {"statistic": _r.text(p.statistic.name), "samples": r.samples,
                "cases": [{"name": _r.text(p.cases[c].name),
                           "value": values([r.cases[c].robust[k] for k in kinds])}
                          for c in range(r.case_count)],
                "value": values([lib.eqtune_robust_over_cases(spec, r, k) for k in kinds]),
                "nominal": values(nominal)}

    def optimize(self, threads=1):
        """The optimize section's search (`eqtune optimize`): the command's JSON document as a
        dict. Raises Infeasible (result attached) when no design satisfies the constraints,
        Interrupted (best so far attached) on Ctrl-C. threads: for the independent searches of
        "auto", or with optimize.robust the samples of each design (the result does not depend
        on it; 0 = every processor)."""
        p = self._p()
        pre = self._prefix(p)
        with _Owned() as own:
            d = self._design(own, p, False)
            s = self._search_settings(own, p, threads)
            (out, conflicts), stopped = _interruptible(lambda stop: self._search(p, d, s, stop))
            feasible = bool(out.best.feasible) and conflicts is None
            nc = out.constraint_count
            start_c = ffi.new("eqtune_constraint_value[]", max(nc, 1))
            eq = ffi.new("eqtune_equipment[]", max(p.vehicle.equipment_count, 1))
            v = ffi.new("eqtune_vehicle *")
            lib.eqtune_design_apply(d, out.start.x, v, eq)
            lib.eqtune_constraints_eval(ffi.addressof(s, "constraints"), v, start_c)
            kind = s.objective.kind
            design_peaks, edge = self._design_peaks(p, d, out.best.x, kind)
            an = ffi.addressof(p, "analysis")
            # an optimum set by the band edge is no recommendation (docs/model.md);
            # alternatives all within 1 % of the best: the objective hardly depends on the
            # variables there
            by_edge = feasible and _r.band_edge_sets_objective(s.objective, an, out.best.result)
            spread = 0.0
            for a in range(out.alternative_count):
                rel = (out.alternatives[a].value - out.best.value) / abs(out.best.value)
                if rel > spread:
                    spread = rel
            flat = feasible and out.alternative_count > 0 and spread <= 0.01
            varies_frequency = any(lib.eqtune_design_param(d, i) == lib.EQTUNE_PARAM_FREQUENCY
                                   for i in range(lib.eqtune_design_dimension(d)))
            res = _r.outcome_head(_r.text(lib.eqtune_objective_kind_name(kind)), d, out, feasible)
            if varies_frequency:
                res["fixed_point"] = self._fixed_points(p, d, out.best.x)
            res.update(_r.search_tail(d, out, conflicts, design_peaks, self._mounts(d, out.best.x)))
            res["start_violated"] = _r.violated(nc, start_c)
            res["alternatives"] = [_r.point(d, out.alternatives[a]) for a in range(out.alternative_count)]
            res["recommendation"] = feasible and not by_edge and not out.interrupted
            res["band_edge"] = _r.band_edge_sentence(edge, an, kind) if by_edge else None
            res["flat"] = flat
            res["algorithm"] = "not run (conflicts)" if conflicts else _r.text(out.stages)
            robust = self._robust_block(p, s, d, out.best.x, [kind])
            if robust is not None:
                res["robust"] = robust
        return self._finish(res, bool(out.interrupted) or stopped, feasible, pre,
                            "the result is the best design so far")

    @staticmethod
    def _tolerance(kind, tolerance_pct, best):
        """How tune applies its tolerance (src/cli/tune_cmd.c, tolerance_of): on the objective,
        or for Sperling's Wz (which goes as the acceleration to the power 0.3) on the weighted
        acceleration; the comfort rms kinds are accelerations themselves. Returns (fraction,
        exponent, on, threshold)."""
        fraction, exponent, on = tolerance_pct / 100.0, 1.0, "objective"
        if kind == lib.EQTUNE_OBJECTIVE_SPERLING_MAX:
            exponent, on = 0.3, "acceleration"
        elif kind in (lib.EQTUNE_OBJECTIVE_WB_RMS_MAX, lib.EQTUNE_OBJECTIVE_WK_RMS_MAX):
            on = "acceleration"
        return fraction, exponent, on, best * (1.0 + fraction) ** exponent

    @staticmethod
    def _service_limits(s, d):
        """The service limits of the problem alone, prepared for tune's fixed layout: the range
        stops where one stops holding (tune_cmd.c, service_limits_of)."""
        c = s.constraints
        only = ffi.new("eqtune_constraint_spec *", lib.eqtune_constraint_spec_default())
        only.footprints_on_body = 0
        only.max_static_deflection_mm = c.max_static_deflection_mm
        only.max_mount_stroke_mm = c.max_mount_stroke_mm
        only.min_bending_frequency_Hz = c.min_bending_frequency_Hz
        only.stroke_settings = c.stroke_settings
        only.cases = c.cases
        lib.eqtune_constraints_prepare(only, d)
        return only

    @staticmethod
    def _tune_notes(d, out, lo, hi, have_ranges, tol_text):
        """The notes of a recommendation (tune_cmd.c, tune_notes): optima and range ends at a
        bound, other local optima within 1 % of the best. Returns (notes, flat)."""
        notes = []
        note_max = 12
        n = lib.eqtune_design_dimension(d)
        for i in range(n if have_ranges else 0):
            v = lib.eqtune_design_variable(d, i)
            target = _r.text(v.target)
            mn, mx = _r.format_real(v.min), _r.format_real(v.max)
            xb = _at_bound(v, out.best.x[i])
            if xb and len(notes) < note_max:
                notes.append("%s: the optimum is at the %s bound %s Hz: widen the range "
                             "(optimize.variables)" % (target, "lower" if xb == 1 else "upper",
                                                       mn if xb == 1 else mx))
            if lo[i] == v.min and hi[i] == v.max and not xb:
                if len(notes) < note_max:
                    notes.append("%s: the objective stays within %s %% over the whole range %s-%s "
                                 "Hz: it hardly depends on this frequency" % (target, tol_text, mn, mx))
                continue
            if lo[i] == v.min and xb != 1 and len(notes) < note_max:
                notes.append("%s: the range's low end is at the lower bound %s Hz: widen the range"
                             % (target, mn))
            if hi[i] == v.max and xb != 2 and len(notes) < note_max:
                notes.append("%s: the range's high end is at the upper bound %s Hz: widen the range"
                             % (target, mx))
        others = close = 0
        worst = 0.0
        for a in range(1, out.local_optimum_count):
            if not out.local_optima[a].feasible:
                continue
            others += 1
            rel = (out.local_optima[a].value - out.best.value) / abs(out.best.value)
            if rel <= 0.01:
                close += 1
            if rel > worst:
                worst = rel
        flat = others > 0 and close == others
        if flat and len(notes) < note_max:
            notes.append("the %d other local optim%s %s within %s %% of the best: the objective "
                         "hardly depends on the frequencies there"
                         % (others, "um" if others == 1 else "a", "is" if others == 1 else "are",
                            _r._g(100.0 * worst, 2)))
        return notes, flat

    def tune(self, threads=1, tolerance_pct=5.0):
        """Recommended suspension frequencies with their ranges (`eqtune tune [--tolerance
        PCT]`): the command's JSON document as a dict ("ranges": {TARGET: {"recommended",
        "low", "high", ...}}, the objective within tolerance_pct % of the optimum, for
        Sperling's Wz in the weighted acceleration, and the service limits holding). Raises
        Infeasible or Interrupted as optimize()."""
        p = self._p()
        pre = self._prefix(p)
        if (isinstance(tolerance_pct, bool) or not isinstance(tolerance_pct, (int, float, np.integer, np.floating))
                or not math.isfinite(tolerance_pct) or not 0 < tolerance_pct <= 100):
            raise BadInput("tolerance_pct: found %r, expected a percentage of the objective, more "
                           "than 0 and at most 100" % (tolerance_pct,), "einval")
        tolerance_pct = float(tolerance_pct)
        with _Owned() as own:
            d = self._design(own, p, True)
            s = self._search_settings(own, p, threads)
            n = lib.eqtune_design_dimension(d)
            kind = s.objective.kind
            an = ffi.addressof(p, "analysis")
            lo, hi = ffi.new("double[]", max(n, 1)), ffi.new("double[]", max(n, 1))

            def work(stop):
                out, conflicts = self._search(p, d, s, stop)
                feasible = bool(out.best.feasible) and conflicts is None
                # ranges only around a feasible optimum that the search reached
                have_ranges = feasible and not out.interrupted
                tol = self._tolerance(kind, tolerance_pct, out.best.value)
                limits = self._service_limits(s, d)
                err = ffi.new("eqtune_error *")
                for i in range(n if have_ranges else 0):
                    st = lib.eqtune_tune_range_limited(d, an, ffi.addressof(s, "objective"), limits,
                                                       out.best.x, i, tol[3], stop, lo + i, hi + i,
                                                       err)
                    if st == lib.EQTUNE_EINTERRUPTED:
                        out.interrupted = 1
                        have_ranges = False
                        break
                    _check(st, err, pre)
                return out, conflicts, feasible, have_ranges, tol

            (out, conflicts, feasible, have_ranges, tol), stopped = _interruptible(work)
            design_peaks, edge = self._design_peaks(p, d, out.best.x, kind)
            fixed = self._fixed_points(p, d, out.best.x)
            by_edge = feasible and _r.band_edge_sets_objective(s.objective, an, out.best.result)
            notes, flat = self._tune_notes(d, out, lo, hi, have_ranges,
                                           _r.format_real(tolerance_pct))
            res = _r.outcome_head(_r.text(lib.eqtune_objective_kind_name(kind)), d, out, feasible)
            res["fixed_point"] = fixed
            res["tolerance"] = tol[0]
            res["tolerance_on"] = tol[2]
            res["threshold"] = _r.number(tol[3]) if have_ranges else None
            ranges = None
            if have_ranges:
                ranges = {}
                for i in range(n):
                    v = lib.eqtune_design_variable(d, i)
                    xb = _at_bound(v, out.best.x[i])
                    ranges[_r.text(v.target)] = {
                        "recommended": out.best.x[i], "low": lo[i], "high": hi[i],
                        "recommended_at_bound": {1: "lower", 2: "upper"}.get(xb),
                        "low_at_bound": lo[i] == v.min, "high_at_bound": hi[i] == v.max}
            res["ranges"] = ranges
            res["recommendation"] = have_ranges and not by_edge
            res["band_edge"] = _r.band_edge_sentence(edge, an, kind) if by_edge else None
            res["flat"] = flat
            res["notes"] = notes
            res.update(_r.search_tail(d, out, conflicts, design_peaks, self._mounts(d, out.best.x)))
            res["algorithm"] = "not run (conflicts)" if conflicts else _r.text(out.stages)
            robust = self._robust_block(p, s, d, out.best.x, [kind])
            if robust is not None:
                res["robust"] = robust
        return self._finish(res, bool(out.interrupted) or stopped, feasible, pre,
                            "no recommendation")

    def pareto(self, threads=1, design=None):
        """The front of optimize.pareto.objectives (default peak1, peak2) over the design
        (`eqtune pareto [--design N]`): {"front": [{"design", OBJ1, OBJ2, "number", "shown",
        "knee", "peak_jump"}], "hypervolume", "reference_point", "objectives", "feasible", ...,
        "distinct", "knee", "chosen", "whatif"}; design: the number N of the front's design for
        "chosen" and "whatif" instead of the knee. Raises Infeasible / Interrupted."""
        p = self._p()
        pre = self._prefix(p)
        if design is not None and (isinstance(design, bool) or not isinstance(design, (int, np.integer))
                                   or design < 1):
            raise BadInput("design: found %r, expected a design of the front, an integer >= 1 "
                           "(the # column)" % (design,), "einval")
        with _Owned() as own:
            d = self._design(own, p, False)
            s = self._search_settings(own, p, threads)
            ps = ffi.new("eqtune_pareto_settings *", lib.eqtune_pareto_settings_default())
            ps.search = s[0]
            names = [_r.text(p.optimize.pareto_objectives[k]) for k in range(2)]
            for k in range(2):
                ps.objectives[k] = self._kind(names[k])
            msg = ffi.new("char[]", 2048)
            n_conflicts = lib.eqtune_constraints_precheck(ffi.addressof(s, "constraints"), d, msg, 2048)
            front = ffi.gc(ffi.new("eqtune_pareto_front *"), lib.eqtune_pareto_front_free)
            stopped = False
            if n_conflicts == 0:
                def work(stop):
                    ps.search.stop = stop
                    err = ffi.new("eqtune_error *")
                    _check(lib.eqtune_pareto_search(d, ffi.addressof(p, "analysis"), ps, front, err),
                           err, pre)
                _, stopped = _interruptible(work)
            interrupted = bool(front.interrupted) or stopped
            conflicts = _r.text(msg) if n_conflicts else None
            feasible = n_conflicts == 0 and front.count > 0
            view = _r.front_view(front, d, ps.objectives, p.analysis, _PARETO_SHOWN)
            nf = front.count
            if design is not None and feasible and design > nf:
                raise BadInput(pre + "design: found %d, expected a design of the front, 1 to %d "
                               "(the # column)" % (design, nf), "einval")
            knee = view["knee"]
            chosen = design - 1 if design is not None and feasible else knee
            shown = view["shown"]
            if nf:
                shown[chosen] = 1
            jumps = view["jumps"]
            # optimize.robust: every front design's robust values of both objectives
            robust = ([self._robust_block(p, s, d, front.points[i].x, list(ps.objectives))
                       for i in range(nf)] if feasible else [None] * nf)
            res = {"front": [{"design": _r.design(d, front.points[i].x),
                              names[0]: front.points[i].f[0], names[1]: front.points[i].f[1],
                              "number": i + 1, "shown": bool(shown[i]), "knee": i == knee,
                              "peak_jump": [nm for bit, nm in ((1, "peak1"), (2, "peak2"))
                                            if jumps[i] & bit],
                              **({"robust": robust[i]} if robust[i] is not None else {})}
                             for i in range(nf)],
                   "hypervolume": front.hypervolume,
                   "reference_point": np.array([front.reference[0], front.reference[1]]),
                   "objectives": names, "feasible": feasible, "evaluations": front.evaluations,
                   "feasible_evaluations": front.feasible_evaluations, "interrupted": interrupted,
                   "conflicts": conflicts,
                   "algorithm": "not run (conflicts)" if n_conflicts else _r.text(front.stages),
                   "distinct": view["distinct"],
                   "knee": knee + 1 if feasible else None,
                   "chosen": chosen + 1 if feasible else None,
                   "whatif": (_r.whatif_command(_r.text(p.path), d, front.points[chosen].x)
                              if feasible else None)}
        if interrupted:
            raise Interrupted(pre + "interrupted after %d evaluations: the front so far"
                              % front.evaluations, "einterrupted", res)
        if not feasible:
            raise Infeasible(pre + "no design satisfies the constraints" +
                             (": " + conflicts if conflicts else ""), "einfeasible", res)
        return res

    # ---- operating cases and scatter ------------------------------------------------------------

    def robust(self, threads=1):
        """The design as it is under the problem's operating cases and scatter (`eqtune robust`,
        interface spec §5): {"statistic", "samples", "objective", "cases_mode", "cases": [{"name",
        "weight", "set", "nominal": {KIND: v}, "robust": {KIND: v}, "quantiles": {KIND: {"min",
        "p05", "p50", "p95", "max", "mean", "std"}}, "sensitivity": [{"parameter", "spearman"}],
        "samples": [{"factors": {KEY: f}, "values": {KEY: v}, KIND: v}]}], "value"}; KIND over
        envelope_max, peak1, peak2, the optimised kind and, with a track and a speed, the
        comfort kinds. threads: for the samples (0: every processor); the result is the same for
        any count. One eqtune_robust_evaluate call; the summaries as src/cli/robust_cmd.c."""
        p = self._p()
        pre = self._prefix(p)
        if not isinstance(threads, (int, np.integer)) or isinstance(threads, bool) or threads < 0:
            raise BadInput("threads: found %r, expected an integer >= 0 (0: every processor)"
                           % (threads,), "einval")
        objective = ffi.new("eqtune_objective_spec *")
        objective.kind = lib.EQTUNE_OBJECTIVE_ENVELOPE_MAX
        objective.weights = [1.0, 1.0]
        if p.optimize.present:
            objective.kind = self._kind(_r.text(p.optimize.objective))
            objective.weights = [p.optimize.weights[0], p.optimize.weights[1]]
        # the comfort kinds too when the problem can compute them (a track and a speed)
        if p.has_track and (p.comfort.speed_count > 0 or not p.vehicle.excitation.coherent):
            objective.track = ffi.addressof(p, "track")
            objective.comfort = ffi.addressof(p, "comfort")
        sc = ffi.addressof(p, "scatter") if p.has_scatter else ffi.NULL
        n = sc.samples if p.has_scatter else 0
        np_ = sc.param_count if p.has_scatter else 0
        spec = ffi.new("eqtune_robust_spec *")
        spec.case_count = p.case_count
        spec.cases = p.cases
        spec.cases_mean = p.cases_mean
        spec.scatter = sc
        spec.statistic = p.statistic
        spec.analysis = ffi.addressof(p, "analysis")
        spec.objective = objective
        spec.threads = lib.eqtune_sweep_threads(int(threads))
        err = ffi.new("eqtune_error *")
        out = ffi.new("eqtune_robust_result **")
        _check(lib.eqtune_robust_evaluate(spec, ffi.NULL, ffi.NULL, out, err), err, pre)
        r = ffi.gc(out[0], lib.eqtune_robust_result_destroy)
        opt_kind = objective.kind
        nk = lib.EQTUNE_OBJECTIVE_COUNT
        kinds = [(k, _r.text(lib.eqtune_objective_kind_name(k))) for k in range(nk)
                 if _r.robust_reported(k, opt_kind, r.has_comfort)]
        dc = r.draw_count
        factors = np.frombuffer(ffi.buffer(r.factors, n * dc * 8), dtype=np.float64).reshape(n, dc) \
            if n else np.zeros((0, 0))
        params = [sc.params[k] for k in range(np_)]
        keys = [_r.text(q.key) for q in params]
        draws = [q.draw for q in params]
        ne = p.vehicle.equipment_count
        scratch = ffi.new("double[]", 4 * n + 4)
        index = ffi.new("size_t[]", n + 1)
        cases = []
        for c in range(r.case_count):
            cr = r.cases[c]
            cs = p.cases[c]
            values = np.frombuffer(ffi.buffer(cr.values, n * nk * 8), dtype=np.float64).reshape(n, nk) \
                if n else np.zeros((0, nk))
            # the scattered values of each sample: exactly what the evaluation multiplied
            vals = []
            v = ffi.new("eqtune_vehicle *")
            eq = ffi.new("eqtune_equipment[]", ne + 1)
            for i in range(n):
                v[0] = cs.vehicle
                if ne:
                    ffi.memmove(eq, cs.vehicle.equipment, ne * ffi.sizeof("eqtune_equipment"))
                v.equipment = eq
                lib.eqtune_scatter_apply(sc, r.factors + i * dc, v, eq)
                vals.append([lib.eqtune_vehicle_field_of(v, eq, q.field, q.unit)[0] for q in params])
            # sensitivity: each parameter's factor against the optimised kind (Spearman)
            rank = []
            for k in range(np_):
                f = ffi.new("double[]", factors[:, draws[k]].tolist())
                y = ffi.new("double[]", values[:, opt_kind].tolist())
                rank.append((k, lib.eqtune_spearman(f, y, n, scratch, index)))
            rank.sort(key=lambda t: (1.0 if math.isnan(t[1]) else -abs(t[1]), t[0]))
            quantiles = {}
            for k, name in kinds if n else ():
                quantiles[name] = _r.robust_summary(values[:, k])
            sets = p.case_sets[c]
            cases.append({
                "name": _r.text(cs.name), "weight": cs.weight,
                "set": [_r.text(sets.entries[k]) for k in range(sets.count)],
                "nominal": {name: _r.number(cr.nominal[k]) for k, name in kinds},
                "robust": {name: _r.number(cr.robust[k]) for k, name in kinds},
                "quantiles": quantiles,
                "sensitivity": [{"parameter": keys[k], "spearman": _r.number(rho)} for k, rho in rank],
                "samples": [dict([("factors", {keys[k]: float(factors[i, draws[k]]) for k in range(np_)}),
                                  ("values", {keys[k]: vals[i][k] for k in range(np_)})] +
                                 [(name, _r.number(float(values[i, k]))) for k, name in kinds])
                            for i in range(n)]})
        return {"statistic": _r.text(p.statistic.name), "samples": n,
                "objective": _r.text(lib.eqtune_objective_kind_name(opt_kind)),
                "cases_mode": "mean" if p.cases_mean else "max", "cases": cases,
                "value": _r.number(r.value)}

    # ---- sweeps ---------------------------------------------------------------------------------

    def sweep(self, vary, threads=1):
        """The envelope peaks over a grid (`eqtune sweep --vary ...`). `vary`: {TARGET: values}
        (a sequence of numbers, or "START:STOP:STEP" / "v1,v2" as for --vary), up to five, the
        last varying fastest. Returns a dict of equal-length arrays, one per column of the
        command's CSV (the targets, envelope_max, peak1_frequency_Hz, peak1, peak1_position_m,
        peak2_*, feasible, and with an optimize section "objective", the value of its
        optimize.objective; a missing peak is NaN): pandas.DataFrame(result) takes it as it
        is."""
        p = self._p()
        pre = self._prefix(p)
        if not isinstance(vary, dict) or not vary:
            raise BadInput("vary: found %r, expected a dict {TARGET: values} with 1 to 5 entries"
                           % (vary,), "einval")
        err = ffi.new("eqtune_error *")
        axes = ffi.new("eqtune_sweep_axis[]", len(vary))
        parsed = 0
        try:
            for a, (target, values) in enumerate(vary.items()):
                if isinstance(values, str):
                    text_ = values
                else:
                    text_ = ",".join(repr(float(v)) for v in _doubles(values, "vary[%r]" % target))
                st = lib.eqtune_sweep_axis_parse(("%s=%s" % (target, text_)).encode(),
                                                 ffi.addressof(axes[a]), err)
                _check(st, err, "vary %s: " % target)
                parsed = a + 1
            spec = ffi.new("eqtune_sweep_spec *", lib.eqtune_sweep_spec_default())
            spec.vehicle = ffi.addressof(p, "vehicle")
            spec.analysis = ffi.addressof(p, "analysis")
            s = self._settings(p)
            if p.optimize.present:
                spec.constraints = ffi.addressof(s, "constraints")
                spec.objective = ffi.addressof(s, "objective")
            spec.axis_count = len(vary)
            spec.axes = axes
            sw = ffi.new("eqtune_sweep **")
            _check(lib.eqtune_sweep_create(spec, sw, err), err, pre + "sweep: vary: ")
            sweep = ffi.gc(sw[0], lib.eqtune_sweep_destroy)
            nrows = lib.eqtune_sweep_row_count(sweep)
            nthreads = lib.eqtune_sweep_threads(int(threads))
            rows = ffi.new("eqtune_sweep_row[]", nrows)

            def work(stop):
                block = 64 * max(nthreads, 1)
                e = ffi.new("eqtune_error *")
                for i0 in range(0, nrows, block):
                    if stop[0]:
                        return i0
                    i1 = min(i0 + block, nrows)
                    _check(lib.eqtune_sweep_eval(sweep, i0, i1, nthreads, rows + i0, ffi.NULL, e),
                           e, pre)
                return nrows

            done, stopped = _interruptible(work)
            cols = {}
            for a, target in enumerate(vary):
                cols[target] = np.array([rows[i].values[a] for i in range(done)])
            get = {
                "envelope_max": lambda r: r.envelope_max,
                "peak1_frequency_Hz": lambda r: r.peak1.frequency_Hz if r.has_peak1 else math.nan,
                "peak1": lambda r: r.peak1.value if r.has_peak1 else math.nan,
                "peak1_position_m": lambda r: r.peak1.position_m if r.has_peak1 else math.nan,
                "peak2_frequency_Hz": lambda r: r.peak2.frequency_Hz if r.has_peak2 else math.nan,
                "peak2": lambda r: r.peak2.value if r.has_peak2 else math.nan,
                "peak2_position_m": lambda r: r.peak2.position_m if r.has_peak2 else math.nan,
            }
            for name, fn in get.items():
                cols[name] = np.array([fn(rows[i].result) for i in range(done)])
            cols["feasible"] = np.array([bool(rows[i].feasible) for i in range(done)], dtype=bool)
            if p.optimize.present:  # the optimize section's objective (its kind: "objective" of
                cols["objective"] = np.array([rows[i].objective for i in range(done)])  # the JSON)
        finally:
            for a in range(parsed):
                lib.eqtune_sweep_axis_free(ffi.addressof(axes[a]))
        if stopped and done < nrows:
            raise Interrupted(pre + "sweep interrupted after %d of %d rows" % (done, nrows),
                              "einterrupted", cols)
        return cols
