/* C11's CMPLX for compilers that glibc's <complex.h> does not give it to.
 *
 * glibc defines CMPLX only for GCC >= 4.7 (it tests __GNUC_PREREQ (4, 7)); clang announces
 * itself as GCC 4.2, so with clang CMPLX is an undeclared function and the link fails. Clang
 * has the same __builtin_complex that glibc uses for GCC. CMakeLists.txt force-includes this
 * file (-include) only when a test program shows that CMPLX is missing; it defines nothing
 * else and includes nothing, so no source sees a different <complex.h>. */
#ifndef EQTUNE_CMPLX_COMPAT_H
#define EQTUNE_CMPLX_COMPAT_H
#ifndef CMPLX
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif
#endif
