"""Writes the C source of eqtune._eqtune_ffi (cffi, API mode) for CMake to compile.

    python3 build_ffi.py CDEF.h OUTPUT.c

CDEF.h is the public API as gen_cdef.py writes it from include/eqtune/*.h at build time; the
binding's own helper (eqtune_py_frf, below) and free() are declared here. The generated source
includes the real headers, so the compiler checks every declaration and struct layout."""
import sys

import cffi

# The binding's own part: free() for the arrays the library returns, and the helper below (the
# complex response at point_count points for each of nf frequencies, point k of frequency i at
# h[2 (k nf + i)]: the layout of a NumPy complex array of shape (points, frequencies); one C
# loop, the GIL released once).
BINDING_CDEF = """
void free(void *);
eqtune_status eqtune_py_frf(eqtune_solver *solver, size_t nf, const double *frequency_Hz,
                            eqtune_quantity quantity, size_t point_count, double *h, eqtune_error *err);
"""
ffi = cffi.FFI()
with open(sys.argv[1]) as f:
    ffi.cdef(f.read() + BINDING_CDEF)
SOURCE = r"""
#include <signal.h>
#include <stdlib.h>
#include "eqtune/eqtune.h"

static eqtune_status eqtune_py_frf(eqtune_solver *solver, size_t nf, const double *frequency_Hz,
                                   eqtune_quantity quantity, size_t point_count, double *h,
                                   eqtune_error *err) {
  double *one = malloc((point_count ? 2 * point_count : 1) * sizeof *one);
  if (!one) return eqtune_error_set(err, EQTUNE_ENOMEM, "out of memory");
  eqtune_status st = EQTUNE_OK;
  for (size_t i = 0; i < nf && st == EQTUNE_OK; i++) {
    st = eqtune_solver_frf(solver, frequency_Hz[i], quantity, one, err);
    for (size_t k = 0; k < point_count && st == EQTUNE_OK; k++) {
      h[2 * (k * nf + i)] = one[2 * k];
      h[2 * (k * nf + i) + 1] = one[2 * k + 1];
    }
  }
  free(one);
  return st;
}
"""
ffi.set_source("eqtune._eqtune_ffi", SOURCE)
ffi.emit_c_code(sys.argv[2])
