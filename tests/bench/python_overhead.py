"""What the Python binding costs over the C library, for the paper vehicle (problems/paper.cfg).

    PYTHONPATH=BUILD/python python3 tests/bench/python_overhead.py [ROUNDS]

(BUILD configured with -DEQTUNE_PYTHON=ON.) Not a test: it prints figures for
docs/performance.md.

1. evaluate: Problem.evaluate("envelope_max") against the C call it makes,
   eqtune_objective_evaluate, called with arguments prepared once (through cffi, whose own
   cost per call, measured on eqtune_version(), is printed too: it is what separates the
   second figure from a C program's); and the Python work evaluate() does around the call
   alone (the settings of the problem, the kind's lookup, the output records), which is the
   overhead without the noise of timing two 0.5 ms calls on a shared machine.
2. frf: Problem.frf at the 251 response points and the 2201 band frequencies (a NumPy complex
   array of 552 451 values) against the C loop it runs (eqtune_solver_frf per frequency on a
   solver built once), into a buffer written before and into new memory (the page faults of
   8.8 MB, which any new result pays): what building the model and solver and checking the
   arguments add.

Each figure is the minimum over ROUNDS (default 7) rounds, the Python and C measurements
interleaved, so that the load of a shared machine affects both alike."""
import os
import sys
import time

import numpy as np

import eqtune
from eqtune._eqtune_ffi import ffi, lib

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = os.path.join(HERE, "..", "..", "problems", "paper.cfg")


def per_call(fn, n):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    p = eqtune.load(PAPER)
    ptr = p._p()
    settings = p._settings(ptr)
    spec = ffi.addressof(settings, "objective")
    spec.kind = p._kind("envelope_max")
    value = ffi.new("double *")
    err = ffi.new("eqtune_error *")
    vehicle, analysis = ffi.addressof(ptr, "vehicle"), ffi.addressof(ptr, "analysis")

    def c_evaluate():
        if lib.eqtune_objective_evaluate(vehicle, analysis, spec, value, ffi.NULL, err) != 0:
            raise RuntimeError(ffi.string(err.msg))

    def py_evaluate():
        p.evaluate("envelope_max")

    c_evaluate()
    assert value[0] == p.evaluate("envelope_max")
    n = 200
    py, c = [], []
    for _ in range(rounds):
        py.append(per_call(py_evaluate, n))
        c.append(per_call(c_evaluate, n))
    ffi_call = min(per_call(lib.eqtune_version, 100000) for _ in range(rounds))

    def py_work():  # what evaluate() does in Python around the C call
        q = p._p()
        p._settings(q).objective.kind = p._kind("envelope_max")
        ffi.new("double *")
        ffi.new("eqtune_error *")
        ffi.addressof(q, "vehicle")
        ffi.addressof(q, "analysis")
    work = min(per_call(py_work, 20000) for _ in range(rounds))
    py_t, c_t = min(py), min(c)
    print("evaluate, paper vehicle (envelope_max, adaptive scan), min of %d rounds of %d calls:"
          % (rounds, n))
    print("  Problem.evaluate()            %9.1f us" % (py_t * 1e6))
    print("  eqtune_objective_evaluate     %9.1f us   (a cffi call itself: %.2f us)"
          % (c_t * 1e6, ffi_call * 1e6))
    print("  difference                    %9.1f us = %+.1f %% (the machine's noise included)"
          % ((py_t - c_t) * 1e6, 100 * (py_t - c_t) / c_t))
    print("  Python work around the call   %9.1f us = %+.1f %% of the C call"
          % (work * 1e6, 100 * work / c_t))

    # frf at the response points over the band grid
    L = ptr.vehicle.body.length_m
    npts = lib.eqtune_response_points(L, ptr.analysis.response_step_m, ffi.NULL)
    x = np.empty(npts)
    lib.eqtune_response_points(L, ptr.analysis.response_step_m, ffi.from_buffer("double[]", x))
    f = p.envelope()["frequency_Hz"]
    m = ffi.new("eqtune_model **")
    assert lib.eqtune_model_create(vehicle, m, err) == 0
    s = ffi.new("eqtune_solver **")
    assert lib.eqtune_solver_create(m[0], npts, ffi.from_buffer("double[]", x), s, err) == 0
    h = np.empty((npts, f.size), dtype=np.complex128)
    fb, hb = ffi.from_buffer("double[]", f), ffi.from_buffer("double[]", h)

    def c_frf():
        assert lib.eqtune_py_frf(s[0], f.size, fb, ptr.analysis.quantity, npts, hb, err) == 0

    def c_frf_new():  # into new memory, as a result to keep must be
        out = np.empty((npts, f.size), dtype=np.complex128)
        assert lib.eqtune_py_frf(s[0], f.size, fb, ptr.analysis.quantity, npts,
                                 ffi.from_buffer("double[]", out), err) == 0

    c_frf()
    assert np.array_equal(p.frf(x, f), h)
    pyf, cf, cn = [], [], []
    for _ in range(rounds):
        pyf.append(per_call(lambda: p.frf(x, f), 3))
        cf.append(per_call(c_frf, 3))
        cn.append(per_call(c_frf_new, 3))
    pyf_t, cf_t, cn_t = min(pyf), min(cf), min(cn)
    print("frf, %d points x %d frequencies (%d complex values), min of %d rounds of 3 calls:"
          % (npts, f.size, npts * f.size, rounds))
    print("  Problem.frf()                 %9.2f ms (%.2f us per frequency)"
          % (pyf_t * 1e3, pyf_t * 1e6 / f.size))
    print("  C loop of eqtune_solver_frf   %9.2f ms (%.2f us per frequency)"
          % (cf_t * 1e3, cf_t * 1e6 / f.size))
    print("  the same into new memory      %9.2f ms (%.2f us per frequency)"
          % (cn_t * 1e3, cn_t * 1e6 / f.size))
    print("  overhead over new memory      %9.2f ms = %+.1f %%"
          % ((pyf_t - cn_t) * 1e3, 100 * (pyf_t - cn_t) / cn_t))
    lib.eqtune_solver_destroy(s[0])
    lib.eqtune_model_destroy(m[0])
    p.close()


if __name__ == "__main__":
    main()
