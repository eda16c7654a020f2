/* The grid kernel of solver.c (see "the grid kernel" there), written once for a lane width
 * and included once per width: GK_NL lanes of a 4-lane block per vector (4 for AVX2, 2 for the
 * x86-64 baseline, whose 16 registers hold 2 doubles each: 32-byte vectors there would live in
 * memory). Every lane goes through the same operations in the same order at either width, so
 * both builds give the same bytes.
 *
 * Defined by the includer: GK_NL (4 or 2), GK_T (vector of GK_NL doubles), GK_TL (vector of
 * GK_NL long long), GK_FN (the function's name), GK_SCAN (the scan's name), GK_ATTR (its
 * attributes). */

#if GK_NL == 4
#define GK_SPLAT(x) ((GK_T){(x), (x), (x), (x)})
#else
#define GK_SPLAT(x) ((GK_T){(x), (x)})
#endif
#define GK_LOAD(p) __extension__({ GK_T v_; memcpy(&v_, (p), sizeof v_); v_; })
#define GK_STORE(p, v) do { const GK_T t_ = (v); memcpy((p), &t_, sizeof t_); } while (0)
/* (xr, xi) ← (xr, xi)·(yr, yi), the factors splats or lanes */
#define GK_CMUL(xr, xi, yr, yi)                          \
  do {                                                  \
    const GK_T t_ = (xr) * (yr) - (xi) * (yi);          \
    (xi) = (xr) * (yi) + (xi) * (yr);                   \
    (xr) = t_;                                          \
  } while (0)
/* lanes where mask is set from `b`, the others from `a`, bitwise */
#define GK_BLEND(a, b, mask) ((GK_T)(((GK_TL)(a) & ~(mask)) | ((GK_TL)(b) & (mask))))

/* mode: 0 store z, 1 store |z|² (a constant at each call). part: 0 all four chains in one pass;
 * 1 only the left ones, leaving l1 + l2 in the z rows; 2 only the right ones, adding them to
 * what part 1 left (the sum is (l1 + l2) + (r1 + r2) either way). lane0: the first of the
 * block's lanes this call computes (0, or 2 with GK_NL = 2). */
static GK_ATTR void GK_FN(grid_job *j, const int mode, const int part, const int lane0) {
  const int do_left = part != 2, do_right = part != 1;
  const size_t nb = j->nb, nseg = j->nseg;
  const size_t *const seg_begin = j->seg_begin;
  const double *const init = j->init;
  double *const zre = j->zre, *const zim = j->zim, *const m2o = j->m2;
  const GK_T b1r = GK_SPLAT(j->beta[0][0]), b1i = GK_SPLAT(j->beta[0][1]);
  const GK_T b2r = GK_SPLAT(j->beta[1][0]), b2i = GK_SPLAT(j->beta[1][1]);
  const GK_T c1r = GK_SPLAT(j->beta_inv[0][0]), c1i = GK_SPLAT(j->beta_inv[0][1]);
  const GK_T c2r = GK_SPLAT(j->beta_inv[1][0]), c2i = GK_SPLAT(j->beta_inv[1][1]);
  /* the powers at each block's lane 0, α1^{4b}, α2^{4b} (left) and α1^{−4b}, α2^{−4b} (right),
   * as a fifth chain: what a segment starting in block b needs (α^{K−4b} = α^K·α^{−4b}); with
   * 2 lanes a call carries the pair it needs */
#if GK_NL == 4
  const GK_T sr = {j->beta[0][0], j->beta[1][0], j->beta_inv[0][0], j->beta_inv[1][0]};
  const GK_T si = {j->beta[0][1], j->beta[1][1], j->beta_inv[0][1], j->beta_inv[1][1]};
  const GK_TL lane = {0, 1, 2, 3};
  enum { PL1 = 0, PL2 = 1, PR1 = 2, PR2 = 3 };
#else
  const GK_T sr = part == 1 ? (GK_T){j->beta[0][0], j->beta[1][0]}
                            : (GK_T){j->beta_inv[0][0], j->beta_inv[1][0]};
  const GK_T si = part == 1 ? (GK_T){j->beta[0][1], j->beta[1][1]}
                            : (GK_T){j->beta_inv[0][1], j->beta_inv[1][1]};
  const GK_TL lane = {lane0, lane0 + 1};
  enum { PL1 = 0, PL2 = 1, PR1 = 0, PR2 = 1 };
#endif
  GK_T pr = GK_SPLAT(1.0), pi = GK_SPLAT(0.0);
  /* the chains: left family 1, 2, right family 1, 2 */
  GK_T l1r = GK_SPLAT(0.0), l1i = l1r, l2r = l1r, l2i = l1r, r1r = l1r, r1i = l1r, r2r = l1r, r2i = l1r;
  size_t seg = 0;
  while (seg < nseg && seg_begin[seg] == seg_begin[seg + 1]) seg++; /* empty segments */
  /* one block's output from its 8 lane vectors (z = (left 1 + left 2) + (right 1 + right 2)) */
#define GK_OUT(b_, xl1r, xl1i, xl2r, xl2i, xr1r, xr1i, xr2r, xr2i)                             \
  do {                                                                                          \
    const size_t k0_ = 4 * (size_t)(b_) + (size_t)lane0;                                        \
    if (part == 1) {                                                                            \
      GK_STORE(zre + k0_, (xl1r) + (xl2r));                                                     \
      GK_STORE(zim + k0_, (xl1i) + (xl2i));                                                     \
    } else {                                                                                    \
      const GK_T sl_r = part == 2 ? GK_LOAD(zre + k0_) : (xl1r) + (xl2r);                       \
      const GK_T sl_i = part == 2 ? GK_LOAD(zim + k0_) : (xl1i) + (xl2i);                       \
      const GK_T zr_ = sl_r + ((xr1r) + (xr2r));                                                \
      const GK_T zi_ = sl_i + ((xr1i) + (xr2i));                                                \
      if (mode == 0) {                                                                          \
        GK_STORE(zre + k0_, zr_);                                                               \
        GK_STORE(zim + k0_, zi_);                                                               \
      } else {                                                                                  \
        GK_STORE(m2o + k0_, zr_ * zr_ + zi_ * zi_);                                             \
      }                                                                                         \
    }                                                                                           \
  } while (0)
#define GK_STEP()                                    \
  do {                                               \
    if (do_left) {                                   \
      GK_CMUL(l1r, l1i, b1r, b1i);                   \
      GK_CMUL(l2r, l2i, b2r, b2i);                   \
    }                                                \
    if (do_right) {                                  \
      GK_CMUL(r1r, r1i, c1r, c1i);                   \
      GK_CMUL(r2r, r2i, c2r, c2i);                   \
    }                                                \
    GK_CMUL(pr, pi, sr, si);                         \
  } while (0)
  size_t b = 0;
  while (b < nb) {
    /* a block where segments start: their chains, blended in from their first lane */
    GK_T vl1r = l1r, vl1i = l1i, vl2r = l2r, vl2i = l2i;
    GK_T vr1r = r1r, vr1i = r1i, vr2r = r2r, vr2i = r2i;
    while (seg < nseg && seg_begin[seg] / 4 == b) {
      const double *in = &init[8 * seg];
      const GK_TL mask = lane >= (long long)(seg_begin[seg] % 4);
      /* lane-0 values a·α^{4b} and (b·α^K)·α^{−4b}, then ⊗ (α^0..α^3) and (α^0..α^−3) */
      if (do_left) {
        const double s1r = in[0] * pr[PL1] - in[1] * pi[PL1], s1i = in[0] * pi[PL1] + in[1] * pr[PL1];
        const double s2r = in[2] * pr[PL2] - in[3] * pi[PL2], s2i = in[2] * pi[PL2] + in[3] * pr[PL2];
        l1r = GK_LOAD(j->pw[0] + lane0); l1i = GK_LOAD(j->pw[0] + 4 + lane0);
        l2r = GK_LOAD(j->pw[1] + lane0); l2i = GK_LOAD(j->pw[1] + 4 + lane0);
        GK_CMUL(l1r, l1i, GK_SPLAT(s1r), GK_SPLAT(s1i));
        GK_CMUL(l2r, l2i, GK_SPLAT(s2r), GK_SPLAT(s2i));
        vl1r = GK_BLEND(vl1r, l1r, mask); vl1i = GK_BLEND(vl1i, l1i, mask);
        vl2r = GK_BLEND(vl2r, l2r, mask); vl2i = GK_BLEND(vl2i, l2i, mask);
      }
      if (do_right) {
        const double s3r = in[4] * pr[PR1] - in[5] * pi[PR1], s3i = in[4] * pi[PR1] + in[5] * pr[PR1];
        const double s4r = in[6] * pr[PR2] - in[7] * pi[PR2], s4i = in[6] * pi[PR2] + in[7] * pr[PR2];
        r1r = GK_LOAD(j->pwinv[0] + lane0); r1i = GK_LOAD(j->pwinv[0] + 4 + lane0);
        r2r = GK_LOAD(j->pwinv[1] + lane0); r2i = GK_LOAD(j->pwinv[1] + 4 + lane0);
        GK_CMUL(r1r, r1i, GK_SPLAT(s3r), GK_SPLAT(s3i));
        GK_CMUL(r2r, r2i, GK_SPLAT(s4r), GK_SPLAT(s4i));
        vr1r = GK_BLEND(vr1r, r1r, mask); vr1i = GK_BLEND(vr1i, r1i, mask);
        vr2r = GK_BLEND(vr2r, r2r, mask); vr2i = GK_BLEND(vr2i, r2i, mask);
      }
      seg++;
      while (seg < nseg && seg_begin[seg] == seg_begin[seg + 1]) seg++;
    }
    GK_OUT(b, vl1r, vl1i, vl2r, vl2i, vr1r, vr1i, vr2r, vr2i);
    GK_STEP();
    b++;
    /* the blocks up to the next segment start: the chains alone */
    const size_t stop = seg < nseg ? seg_begin[seg] / 4 : nb;
    for (; b < stop; b++) {
      GK_OUT(b, l1r, l1i, l2r, l2i, r1r, r1i, r2r, r2i);
      GK_STEP();
    }
  }
#undef GK_OUT
#undef GK_STEP
}

/* The envelope's tie rule over m2[0..n), point by point in x order (as a plain scan would
 * decide), skipping 16 values at a time when none can beat the current best. */
static GK_ATTR size_t GK_SCAN(const double *m2o, size_t n, double *best_out) {
  double best = -1.0, thr = best * (1.0 + 2e-12);
  size_t best_k = 0, k = 0;
  for (; k + 16 <= n; k += 16) {
    const GK_T t = GK_SPLAT(thr);
    GK_TL gt = GK_LOAD(m2o + k) > t;
    for (int q = GK_NL; q < 16; q += GK_NL) gt |= GK_LOAD(m2o + k + q) > t;
#if GK_NL == 4
    if (!((gt[0] | gt[1]) | (gt[2] | gt[3]))) continue;
#else
    if (!(gt[0] | gt[1])) continue;
#endif
    for (size_t q = k; q < k + 16; q++)
      if (m2o[q] > thr) { best = m2o[q]; best_k = q; thr = best * (1.0 + 2e-12); }
  }
  for (; k < n; k++)
    if (m2o[k] > thr) { best = m2o[k]; best_k = k; thr = best * (1.0 + 2e-12); }
  *best_out = best;
  return best_k;
}

#undef GK_SPLAT
#undef GK_LOAD
#undef GK_STORE
#undef GK_CMUL
#undef GK_BLEND
