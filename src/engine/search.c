/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** search.c — the candidate test, LANES candidates at a time.
**
** A particle's search for its next collision tests every particle of the
** cells around it (events.c).  Tested one by one, each candidate takes
** three data-dependent branches (approaching?  missing?  sooner than the
** best so far?), and a third of the time goes to the ones the processor
** guesses wrong.  Here the candidates of a cell come as structure-of-arrays
** chunks (cells.c), and a chunk is tested whole: every lane computes its
** contact time, the lanes that cannot meet become NaN by selection, not by
** branching, and one comparison with the bound gives a bit mask of the few
** lanes worth a second look — almost always none.
**
** The contact time.  With r and v the candidate's position and velocity
** relative to the prober at the prober's clock, d the sum of the radii,
**     rv = r.v,  c = r.r - d^2,  v2 = v.v,  disc = rv^2 - v2 c;
** the pair can meet only if rv < 0 (approaching) and disc >= 0 (aimed
** within d), and then after dt = c / (sqrt(disc) - rv), the sooner root in
** the form that loses no digits when the disks are close; a pair already
** touching or overlapping by round-off (c <= 0) meets at once, dt = 0.
**
** Two searches use it.  The one every search takes (search_*_least)
** computes every lane's time, root and all, and keeps in each lane the
** soonest (time, number) it has seen: no branch at all between the
** chunks, and one reduction at the end.  The other tests the cheap
** conditions first and looks at the few lanes that pass one by one
** (take): it refuses a contact through a separator, so events.c sends a
** search through it again in the rare case that the soonest contact of
** the first is one.
**
** Four versions of the one computation: portable C, SSE2, AVX2 and
** AVX-512.
** Each does the same operations in the same order — additions,
** multiplications, one square root and one division, all correctly
** rounded, and never a fused multiply-add (the engine is compiled with
** -ffp-contract=off) — so that every path gives the same times to the last
** bit, and a run is the same whatever the processor.  The path is chosen
** once, at the first search, from what the processor offers, or forced
** (dm_simd_select, the environment variable DEMON_SIMD).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define SEARCH_X86 1
#include <immintrin.h>
#else
#define SEARCH_X86 0
#endif

/* ** The portable path ************************************************** */

/* One lane, in two stages as the vector paths do it: the tests that need
   no square root first (approaching, aimed within d, and not certainly
   later than the bound: before the closest approach, bound v2 < -rv, the
   gap still open at the bound), then the root of those that pass.
   `falling` is a constant at each call, so without gravity its terms
   vanish rather than being multiplied by zero. */
/* What every lane computes before its tests (lane_terms), as the vector
   paths do it. */
typedef struct {
  double rv, cc, v2, disc;
} lane_terms;

static inline lane_terms lane_terms_of(const chunk *c, int l, const probe *pr, double ax,
                                       double ay, const int falling) {
  double t0 = pr->t0;
  double rx = (c->x[l] + c->vx[l] * t0) - ax;
  double ry = falling ? (c->y[l] + (c->vy[l] - pr->half_gt) * t0) - ay
                      : (c->y[l] + c->vy[l] * t0) - ay;
  double vx = c->vx[l] - pr->avx;
  double vy = falling ? (c->vy[l] - pr->gt) - pr->avy : c->vy[l] - pr->avy;
  double rv = rx * vx + ry * vy;
  double d = pr->r + c->r[l];
  double cc = (rx * rx + ry * ry) - d * d;
  double v2 = vx * vx + vy * vy;
  double disc = rv * rv - v2 * cc;
  lane_terms w = {rv, cc, v2, disc};
  return w;
}

/* The lane's contact time, NaN if it never meets the prober. */
static inline double lane_meets(lane_terms w) {
  if (!(w.rv < 0) || !(w.disc >= 0)) return NAN;     /* NaN lanes fail all */
  return w.cc <= 0 ? 0 : w.cc / (sqrt(w.disc) - w.rv);
}

/* The same, NaN also if it is certainly later than the bound. */
static inline double lane_time(const chunk *c, int l, const probe *pr, double ax, double ay,
                               const int falling) {
  lane_terms w = lane_terms_of(c, l, pr, ax, ay, falling);
  double b = pr->bound;
  int later = b * w.v2 < -w.rv && ((w.v2 * b + 2 * w.rv) * b + w.cc) > 0;
  return later ? NAN : lane_meets(w);
}

static inline unsigned chunk_scalar(const chunk *c, const probe *pr, double sx, double sy,
                                    double dt[LANES], const int falling) {
  double ax = pr->ax - sx, ay = pr->ay - sy;
  unsigned mask = 0;
  for (int l = 0; l < c->n; l++) {   /* the lanes in use: the others are NaN */
    dt[l] = lane_time(c, l, pr, ax, ay, falling);
    mask |= (unsigned)(dt[l] <= pr->bound) << l;
  }
  return mask;
}

/* The lanes of chunk c that a test found no later than the bound: each is
   taken if it is sooner than the best so far, or as soon and of a lower
   number, and not through a separator.  Ties go to the lower number
   whatever order the lanes come in, so the result does not depend on where
   in its cell a particle is filed, nor on the width of the vector.  A
   candidate as soon as the event the particle already has does not replace
   it. */
static inline void take(const dm_sim *s, probe *pr, const chunk *c, unsigned mask,
                        const double dt[LANES], double sx, double sy) {
  for (int l = 0; l < LANES; l++) {
    if (!(mask >> l & 1u)) continue;
    double t = dt[l];
    int32_t j = c->id[l];
    if (!(t < INFINITY) || j == pr->self) continue;   /* (its own lane: r = 0, never taken) */
    if (!(t < pr->bound || (t == pr->bound && pr->best >= 0 && j < pr->best))) continue;
    if (s->nsep > 0 && ev_blocked(s, &s->b[pr->self], &s->b[j], sx, sy, t)) continue;
    pr->bound = t;
    pr->best = j;
  }
}

/* Every chunk of a set of cells tested by KERNEL(chunk, pr, sx, sy, ...):
   each cell's home first (there always is one), then the chunks linked
   after it.  The regular sets away from the sides are walked by loops of
   fixed length, with no shift to subtract (the constant zeros vanish
   from the arithmetic: x - 0 is x exactly); a listed set with shifts
   subtracts each cell's. */
#define CELL_CHUNKS(pool, first, SX, SY, KERNEL, ...)                                       \
  do {                                                                                      \
    int32_t h_ = (first);                                                                   \
    do {                                                                                    \
      KERNEL(&(pool)[h_], pr, SX, SY, __VA_ARGS__);                                         \
      h_ = (pool)[h_].next;                                                                 \
    } while (h_ >= 0);                                                                      \
  } while (0)

#define EACH_CHUNK(g, cs, KERNEL, ...)                                                      \
  do {                                                                                      \
    const chunk *pool_ = (g)->chunks;                                                       \
    if ((cs)->form == CELLS_BLOCK) {                                                        \
      for (int r = 0; r < 3; r++)                                                           \
        for (int c = 0; c < 3; c++)                                                         \
          CELL_CHUNKS(pool_, (cs)->cell[0] + r * (cs)->stride + c, 0.0, 0.0, KERNEL,        \
                      __VA_ARGS__);                                                         \
    } else if ((cs)->form == CELLS_LINE) {                                                  \
      for (int r = 0; r < 3; r++)                                                           \
        CELL_CHUNKS(pool_, (cs)->cell[0] + r * (cs)->stride, 0.0, 0.0, KERNEL, __VA_ARGS__);\
    } else if (!(cs)->shifted) {                                                            \
      for (int k = 0; k < (cs)->n; k++)                                                     \
        CELL_CHUNKS(pool_, (cs)->cell[k], 0.0, 0.0, KERNEL, __VA_ARGS__);                   \
    } else {                                                                                \
      for (int k = 0; k < (cs)->n; k++)                                                     \
        CELL_CHUNKS(pool_, (cs)->cell[k], (cs)->sx[k], (cs)->sy[k], KERNEL, __VA_ARGS__);   \
    }                                                                                       \
  } while (0)

/* The search over a set of cells, chunk by chunk, written once for every
   path: KERNEL is the path's chunk test. */
#define TAKE_CHUNK(c, pr, sx, sy, KERNEL, FALLING)                                          \
  do {                                                                                      \
    double dt[LANES];                                                                       \
    unsigned mask = KERNEL(c, pr, sx, sy, dt, FALLING);                                     \
    if (mask) take(s, pr, c, mask, dt, sx, sy);                                             \
  } while (0)
#define SEARCH_LOOP(ATTR, NAME, KERNEL, FALLING)                                            \
  ATTR static void NAME(const dm_sim *s, probe *pr, const cell_set *cs) {                  \
    const cellgrid *g = &s->cells;                                                          \
    EACH_CHUNK(g, cs, TAKE_CHUNK, KERNEL, FALLING);                                         \
  }

SEARCH_LOOP(, flat_scalar, chunk_scalar, 0)
SEARCH_LOOP(, falling_scalar, chunk_scalar, 1)

/* ** Every lane's time, and a running minimum ****************************
** A chunk often holds a lane that passes the first stage (in a dense gas
** nearly always; in any gas while the bound is still the particle's
** wall), so that stage's branch is a guess the processor often gets
** wrong, and take()'s loop over the lanes another.  Here every lane's
** time is computed, root and all, and each lane keeps the soonest (time,
** number) it has seen: the chunks follow one another with no branch at
** all, and one reduction at the end gives the soonest of the whole
** search — the least (time, number), the event the particle already has
** winning a tie, as take() keeps it.  Measured on the bench workloads it
** is faster than the two stages dilute too (docs/performance.md). */

/* The soonest of the lanes' bests, if sooner than the probe's. */
static inline void take_least(probe *pr, const double t[LANES], const double id[LANES]) {
  double bt = pr->bound, bid = pr->best;
  for (int l = 0; l < LANES; l++)
    if (t[l] < bt || (t[l] == bt && id[l] < bid)) {
      bt = t[l];
      bid = id[l];
    }
  if (bid != pr->best) {
    pr->bound = bt;
    pr->best = (int32_t)bid;
  }
}

static inline void chunk_least_scalar(const chunk *c, const probe *pr, double sx, double sy,
                                      double bt[LANES], double bid[LANES], const int falling) {
  double ax = pr->ax - sx, ay = pr->ay - sy;
  for (int l = 0; l < c->n; l++) {
    double t = lane_meets(lane_terms_of(c, l, pr, ax, ay, falling)), id = c->id[l];
    if (t < bt[l] || (t == bt[l] && id < bid[l])) {
      bt[l] = t;
      bid[l] = id;
    }
  }
}

#define SEARCH_LEAST_SCALAR(NAME, FALLING)                                                  \
  static void NAME(const dm_sim *s, probe *pr, const cell_set *cs) {                       \
    const cellgrid *g = &s->cells;                                                          \
    double bt[LANES], bid[LANES];                                                           \
    for (int l = 0; l < LANES; l++) bt[l] = pr->bound, bid[l] = pr->best;                   \
    EACH_CHUNK(g, cs, chunk_least_scalar, bt, bid, FALLING);                                \
    take_least(pr, bt, bid);                                                                \
  }

SEARCH_LEAST_SCALAR(flat_least_scalar, 0)
SEARCH_LEAST_SCALAR(falling_least_scalar, 1)

/* ** AVX2: the four lanes of a chunk in one register ******************** */
#if SEARCH_X86
#define AVX2 __attribute__((target("avx2")))
#define AVX512 __attribute__((target("avx512f,avx512vl,avx512dq")))
#define ALWAYS_INLINE __attribute__((always_inline)) inline

/* What both vector paths compute before their comparisons: lane_time's
   quantities, operation for operation. */
typedef struct {
  __m256d rv, cc, disc;    /* r.v, r.r - d^2, rv^2 - v2 cc */
  __m256d bv2, nrv, gap;   /* bound v2, -rv, the gap at the bound */
} terms;

AVX2 static ALWAYS_INLINE terms chunk_terms(const chunk *c, const probe *pr, double sx,
                                            double sy, const int falling) {
  terms w;
  __m256d x = _mm256_load_pd(c->x), y = _mm256_load_pd(c->y);
  __m256d vxq = _mm256_load_pd(c->vx), vyq = _mm256_load_pd(c->vy);
  __m256d t0 = _mm256_set1_pd(pr->t0);
  __m256d rx = _mm256_sub_pd(_mm256_add_pd(x, _mm256_mul_pd(vxq, t0)), _mm256_set1_pd(pr->ax - sx));
  __m256d ry, vy;
  if (falling) {
    __m256d fall = _mm256_sub_pd(vyq, _mm256_set1_pd(pr->half_gt));
    ry = _mm256_sub_pd(_mm256_add_pd(y, _mm256_mul_pd(fall, t0)), _mm256_set1_pd(pr->ay - sy));
    vy = _mm256_sub_pd(_mm256_sub_pd(vyq, _mm256_set1_pd(pr->gt)), _mm256_set1_pd(pr->avy));
  } else {
    ry = _mm256_sub_pd(_mm256_add_pd(y, _mm256_mul_pd(vyq, t0)), _mm256_set1_pd(pr->ay - sy));
    vy = _mm256_sub_pd(vyq, _mm256_set1_pd(pr->avy));
  }
  __m256d vx = _mm256_sub_pd(vxq, _mm256_set1_pd(pr->avx));
  w.rv = _mm256_add_pd(_mm256_mul_pd(rx, vx), _mm256_mul_pd(ry, vy));
  __m256d d = _mm256_add_pd(_mm256_set1_pd(pr->r), _mm256_load_pd(c->r));
  w.cc = _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry)),
                       _mm256_mul_pd(d, d));
  __m256d v2 = _mm256_add_pd(_mm256_mul_pd(vx, vx), _mm256_mul_pd(vy, vy));
  w.disc = _mm256_sub_pd(_mm256_mul_pd(w.rv, w.rv), _mm256_mul_pd(v2, w.cc));
  __m256d b = _mm256_set1_pd(pr->bound);
  w.bv2 = _mm256_mul_pd(b, v2);
  w.nrv = _mm256_sub_pd(_mm256_setzero_pd(), w.rv);
  w.gap = _mm256_add_pd(
      _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(v2, b), _mm256_mul_pd(_mm256_set1_pd(2), w.rv)), b),
      w.cc);
  return w;
}

AVX2 static ALWAYS_INLINE unsigned chunk_avx2(const chunk *c, const probe *pr, double sx,
                                              double sy, double dt[LANES], const int falling) {
  const __m256d zero = _mm256_setzero_pd();
  terms w = chunk_terms(c, pr, sx, sy, falling);
  __m256d later = _mm256_and_pd(_mm256_cmp_pd(w.bv2, w.nrv, _CMP_LT_OQ),
                                _mm256_cmp_pd(w.gap, zero, _CMP_GT_OQ));
  __m256d meets = _mm256_andnot_pd(later, _mm256_and_pd(_mm256_cmp_pd(w.rv, zero, _CMP_LT_OQ),
                                                        _mm256_cmp_pd(w.disc, zero, _CMP_GE_OQ)));
  if (_mm256_testz_pd(meets, meets)) return 0;     /* no lane can be sooner: no root */
  __m256d root = _mm256_div_pd(w.cc, _mm256_sub_pd(_mm256_sqrt_pd(w.disc), w.rv));
  root = _mm256_blendv_pd(root, zero, _mm256_cmp_pd(w.cc, zero, _CMP_LE_OQ));   /* touching */
  root = _mm256_blendv_pd(_mm256_set1_pd(NAN), root, meets);
  _mm256_storeu_pd(dt, root);
  return (unsigned)_mm256_movemask_pd(
      _mm256_cmp_pd(root, _mm256_set1_pd(pr->bound), _CMP_LE_OQ));
}

SEARCH_LOOP(AVX2, flat_avx2, chunk_avx2, 0)
SEARCH_LOOP(AVX2, falling_avx2, chunk_avx2, 1)

/* Touching.  A pair touching or overlapping by round-off (cc <= 0) meets at once,
   dt = 0 (lane_meets).  Where the lane meets (rv < 0, disc >= 0) the
   divisor sqrt(disc) - rv is at least -rv > 0, so the quotient has the
   sign of cc: max(quotient, +0) is the quotient where cc > 0 and +0
   where cc <= 0 (x86's max gives its second operand for -0 and +0), the
   same number as lane_meets in one instruction.  Where the lane does not
   meet the quotient may be anything, NaN included; the mask discards it. */

/* The dense gas's running minimum (above), four lanes at once: the lanes'
   best times and numbers in two registers, the numbers as doubles (exact
   below 2^53) so that one comparison orders them. */
typedef struct {
  __m256d t, id;
} least;

AVX2 static ALWAYS_INLINE void chunk_least_avx2(const chunk *c, const probe *pr, double sx,
                                                double sy, least *m, const int falling) {
  const __m256d zero = _mm256_setzero_pd();
  terms w = chunk_terms(c, pr, sx, sy, falling);
  __m256d meets = _mm256_and_pd(_mm256_cmp_pd(w.rv, zero, _CMP_LT_OQ),
                                _mm256_cmp_pd(w.disc, zero, _CMP_GE_OQ));
  __m256d root = _mm256_div_pd(w.cc, _mm256_sub_pd(_mm256_sqrt_pd(w.disc), w.rv));
  root = _mm256_max_pd(root, zero);                /* touching (above) */
  __m256d t = _mm256_blendv_pd(_mm256_set1_pd(NAN), root, meets);
  __m256d id = _mm256_cvtepi32_pd(_mm_load_si128((const __m128i *)c->id));
  __m256d better = _mm256_or_pd(
      _mm256_cmp_pd(t, m->t, _CMP_LT_OQ),
      _mm256_and_pd(_mm256_cmp_pd(t, m->t, _CMP_EQ_OQ), _mm256_cmp_pd(id, m->id, _CMP_LT_OQ)));
  m->t = _mm256_blendv_pd(m->t, t, better);
  m->id = _mm256_blendv_pd(m->id, id, better);
}

AVX512 static ALWAYS_INLINE void chunk_least_avx512(const chunk *c, const probe *pr, double sx,
                                                    double sy, least *m, const int falling) {
  const __m256d zero = _mm256_setzero_pd();
  terms w = chunk_terms(c, pr, sx, sy, falling);
  __mmask8 meets = _mm256_cmp_pd_mask(w.rv, zero, _CMP_LT_OQ) &
                   _mm256_cmp_pd_mask(w.disc, zero, _CMP_GE_OQ);
  __m256d root = _mm256_div_pd(w.cc, _mm256_sub_pd(_mm256_sqrt_pd(w.disc), w.rv));
  root = _mm256_max_pd(root, zero);                /* touching (above) */
  __m256d id = _mm256_cvtepi32_pd(_mm_load_si128((const __m128i *)c->id));
  __mmask8 better = meets & (_mm256_cmp_pd_mask(root, m->t, _CMP_LT_OQ) |
                             (_mm256_cmp_pd_mask(root, m->t, _CMP_EQ_OQ) &
                              _mm256_cmp_pd_mask(id, m->id, _CMP_LT_OQ)));
  m->t = _mm256_mask_mov_pd(m->t, better, root);
  m->id = _mm256_mask_mov_pd(m->id, better, id);
}

/* The least of four (time, number) pairs into the probe, without a
   branch: the least time in every lane, then the least number among the
   lanes that have it.  The lanes started at the probe's own (bound, best),
   so the result is never worse than what the probe had. */
static inline __m256d AVX2 min_across(__m256d v) {
  v = _mm256_min_pd(v, _mm256_permute4x64_pd(v, 0x4e));   /* halves swapped */
  return _mm256_min_pd(v, _mm256_permute_pd(v, 0x5));      /* pairs swapped */
}

AVX2 static ALWAYS_INLINE void least_reduce(probe *pr, least m) {
  __m256d t = min_across(m.t);
  __m256d id = _mm256_blendv_pd(_mm256_set1_pd(INFINITY), m.id,
                                _mm256_cmp_pd(m.t, t, _CMP_EQ_OQ));
  double best = _mm256_cvtsd_f64(min_across(id));
  pr->bound = _mm256_cvtsd_f64(t);
  pr->best = (int32_t)best;
}

#define SEARCH_LEAST(ATTR, NAME, KERNEL, FALLING)                                           \
  ATTR static void NAME(const dm_sim *s, probe *pr, const cell_set *cs) {                  \
    const cellgrid *g = &s->cells;                                                          \
    least m = {_mm256_set1_pd(pr->bound), _mm256_set1_pd(pr->best)};                       \
    EACH_CHUNK(g, cs, KERNEL, &m, FALLING);                                                 \
    least_reduce(pr, m);                                                                    \
  }

SEARCH_LEAST(AVX2, flat_least_avx2, chunk_least_avx2, 0)
SEARCH_LEAST(AVX2, falling_least_avx2, chunk_least_avx2, 1)

/* ** SSE2: the four lanes of a chunk in two registers ********************
** Every x86-64 processor has SSE2, so a processor without AVX2 still tests
** two lanes at once: the running minimum above, operation for operation,
** on each half of the chunk in turn.  SSE2 has no blend: a selection is
** (m & a) | (~m & b). */
#define SSE2 __attribute__((target("sse2")))

typedef struct {
  __m128d t[2], id[2];
} least_halves;

SSE2 static ALWAYS_INLINE __m128d pick_sse2(__m128d mask, __m128d a, __m128d b) {
  return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}

SSE2 static ALWAYS_INLINE void chunk_least_sse2(const chunk *c, const probe *pr, double sx,
                                                double sy, least_halves *m, const int falling) {
  const __m128d zero = _mm_setzero_pd();
  const __m128d t0 = _mm_set1_pd(pr->t0), ax = _mm_set1_pd(pr->ax - sx),
                ay = _mm_set1_pd(pr->ay - sy);
  for (int h = 0; h < (c->n + 1) / 2; h++) {   /* the halves in use: the others are NaN */
    __m128d x = _mm_load_pd(c->x + 2 * h), y = _mm_load_pd(c->y + 2 * h);
    __m128d vxq = _mm_load_pd(c->vx + 2 * h), vyq = _mm_load_pd(c->vy + 2 * h);
    __m128d rx = _mm_sub_pd(_mm_add_pd(x, _mm_mul_pd(vxq, t0)), ax);
    __m128d ry, vy;
    if (falling) {
      __m128d fall = _mm_sub_pd(vyq, _mm_set1_pd(pr->half_gt));
      ry = _mm_sub_pd(_mm_add_pd(y, _mm_mul_pd(fall, t0)), ay);
      vy = _mm_sub_pd(_mm_sub_pd(vyq, _mm_set1_pd(pr->gt)), _mm_set1_pd(pr->avy));
    } else {
      ry = _mm_sub_pd(_mm_add_pd(y, _mm_mul_pd(vyq, t0)), ay);
      vy = _mm_sub_pd(vyq, _mm_set1_pd(pr->avy));
    }
    __m128d vx = _mm_sub_pd(vxq, _mm_set1_pd(pr->avx));
    __m128d rv = _mm_add_pd(_mm_mul_pd(rx, vx), _mm_mul_pd(ry, vy));
    __m128d d = _mm_add_pd(_mm_set1_pd(pr->r), _mm_load_pd(c->r + 2 * h));
    __m128d cc = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(rx, rx), _mm_mul_pd(ry, ry)), _mm_mul_pd(d, d));
    __m128d v2 = _mm_add_pd(_mm_mul_pd(vx, vx), _mm_mul_pd(vy, vy));
    __m128d disc = _mm_sub_pd(_mm_mul_pd(rv, rv), _mm_mul_pd(v2, cc));
    __m128d meets = _mm_and_pd(_mm_cmplt_pd(rv, zero), _mm_cmpge_pd(disc, zero));
    __m128d root = _mm_div_pd(cc, _mm_sub_pd(_mm_sqrt_pd(disc), rv));
    root = _mm_max_pd(root, zero);                 /* touching (above) */
    __m128d t = pick_sse2(meets, root, _mm_set1_pd(NAN));
    __m128d id = _mm_cvtepi32_pd(_mm_loadl_epi64((const __m128i *)(c->id + 2 * h)));
    __m128d better = _mm_or_pd(_mm_cmplt_pd(t, m->t[h]),
                               _mm_and_pd(_mm_cmpeq_pd(t, m->t[h]), _mm_cmplt_pd(id, m->id[h])));
    m->t[h] = pick_sse2(better, t, m->t[h]);
    m->id[h] = pick_sse2(better, id, m->id[h]);
  }
}

/* The least (time, number) of the four lanes into the probe, as
   least_reduce does it. */
SSE2 static ALWAYS_INLINE void least_reduce_sse2(probe *pr, least_halves m) {
  __m128d t = _mm_min_pd(m.t[0], m.t[1]);
  t = _mm_min_pd(t, _mm_shuffle_pd(t, t, 1));
  __m128d inf = _mm_set1_pd(INFINITY);
  __m128d id = _mm_min_pd(pick_sse2(_mm_cmpeq_pd(m.t[0], t), m.id[0], inf),
                          pick_sse2(_mm_cmpeq_pd(m.t[1], t), m.id[1], inf));
  id = _mm_min_pd(id, _mm_shuffle_pd(id, id, 1));
  pr->bound = _mm_cvtsd_f64(t);
  pr->best = (int32_t)_mm_cvtsd_f64(id);
}

#define SEARCH_LEAST_SSE2(NAME, FALLING)                                                    \
  SSE2 static void NAME(const dm_sim *s, probe *pr, const cell_set *cs) {                  \
    const cellgrid *g = &s->cells;                                                          \
    least_halves m;                                                                         \
    m.t[0] = m.t[1] = _mm_set1_pd(pr->bound);                                               \
    m.id[0] = m.id[1] = _mm_set1_pd(pr->best);                                              \
    EACH_CHUNK(g, cs, chunk_least_sse2, &m, FALLING);                                       \
    least_reduce_sse2(pr, m);                                                               \
  }

SEARCH_LEAST_SSE2(flat_least_sse2, 0)
SEARCH_LEAST_SSE2(falling_least_sse2, 1)

/* ** AVX-512: the same on 256-bit registers, with mask registers ********
** A chunk is four lanes, so the wider registers would be half empty; what
** AVX-512 brings is its masks: the comparisons give bits directly and the
** selections are masked moves. */
AVX512 static ALWAYS_INLINE unsigned chunk_avx512(const chunk *c, const probe *pr, double sx,
                                                  double sy, double dt[LANES],
                                                  const int falling) {
  const __m256d zero = _mm256_setzero_pd();
  terms w = chunk_terms(c, pr, sx, sy, falling);
  __mmask8 later = _mm256_cmp_pd_mask(w.bv2, w.nrv, _CMP_LT_OQ) &
                   _mm256_cmp_pd_mask(w.gap, zero, _CMP_GT_OQ);
  __mmask8 meets = _mm256_cmp_pd_mask(w.rv, zero, _CMP_LT_OQ) &
                   _mm256_cmp_pd_mask(w.disc, zero, _CMP_GE_OQ) & (__mmask8)~later;
  if (!meets) return 0;                            /* no lane can be sooner: no root */
  __m256d root = _mm256_div_pd(w.cc, _mm256_sub_pd(_mm256_sqrt_pd(w.disc), w.rv));
  root = _mm256_mask_mov_pd(root, _mm256_cmp_pd_mask(w.cc, zero, _CMP_LE_OQ), zero);
  root = _mm256_mask_mov_pd(_mm256_set1_pd(NAN), meets, root);
  _mm256_storeu_pd(dt, root);
  return (unsigned)_mm256_cmp_pd_mask(root, _mm256_set1_pd(pr->bound), _CMP_LE_OQ);
}

SEARCH_LOOP(AVX512, flat_avx512, chunk_avx512, 0)
SEARCH_LOOP(AVX512, falling_avx512, chunk_avx512, 1)
SEARCH_LEAST(AVX512, flat_least_avx512, chunk_least_avx512, 0)
SEARCH_LEAST(AVX512, falling_least_avx512, chunk_least_avx512, 1)
#endif

/* ** Choosing the path *************************************************** */

typedef struct {
  const char *name;
  search_fn flat, falling, flat_least, falling_least;
} search_path;

static const search_path paths[] = {
#if SEARCH_X86
  {"avx512", flat_avx512, falling_avx512, flat_least_avx512, falling_least_avx512},
  {"avx2", flat_avx2, falling_avx2, flat_least_avx2, falling_least_avx2},
  {"sse2", flat_scalar, falling_scalar, flat_least_sse2, falling_least_sse2},
#endif
  {"scalar", flat_scalar, falling_scalar, flat_least_scalar, falling_least_scalar},
};
enum { NPATHS = sizeof paths / sizeof paths[0] };

static int path_runs_here(int k) {
#if SEARCH_X86
  if (!strcmp(paths[k].name, "avx512"))
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512dq");
  if (!strcmp(paths[k].name, "avx2")) return __builtin_cpu_supports("avx2");
  if (!strcmp(paths[k].name, "sse2")) return __builtin_cpu_supports("sse2");
#endif
  (void)k;
  return 1;
}

static int chosen = -1;

static void first_flat(const dm_sim *s, probe *pr, const cell_set *cs);
static void first_falling(const dm_sim *s, probe *pr, const cell_set *cs);
static void first_flat_least(const dm_sim *s, probe *pr, const cell_set *cs);
static void first_falling_least(const dm_sim *s, probe *pr, const cell_set *cs);
search_fn search_flat = first_flat, search_falling = first_falling;
search_fn search_flat_least = first_flat_least, search_falling_least = first_falling_least;

static void use_path(int k) {
  chosen = k;
  search_flat = paths[k].flat;
  search_falling = paths[k].falling;
  search_flat_least = paths[k].flat_least;
  search_falling_least = paths[k].falling_least;
}

/* The best path this processor runs, unless DEMON_SIMD names another. */
static void choose_path(void) {
  if (chosen >= 0) return;
  const char *forced = getenv("DEMON_SIMD");
  if (forced && *forced && dm_simd_select(forced) == DM_OK) return;
  for (int k = 0; k < NPATHS; k++)
    if (path_runs_here(k)) {
      use_path(k);
      return;
    }
}

/* The pointers start here: the first search chooses, then searches. */
#define FIRST(NAME, POINTER)                                                                \
  static void NAME(const dm_sim *s, probe *pr, const cell_set *cs) {                       \
    choose_path();                                                                          \
    POINTER(s, pr, cs);                                                                     \
  }
FIRST(first_flat, search_flat)
FIRST(first_falling, search_falling)
FIRST(first_flat_least, search_flat_least)
FIRST(first_falling_least, search_falling_least)

dm_status dm_simd_select(const char *name) {
  for (int k = 0; k < NPATHS; k++)
    if (!strcmp(paths[k].name, name)) {
      if (!path_runs_here(k)) return DM_EINVAL;
      use_path(k);
      return DM_OK;
    }
  return DM_EINVAL;
}

const char *dm_simd_name(void) {
  choose_path();
  return paths[chosen].name;
}

int dm_simd_paths(const char **names, int max) {
  int n = 0;
  for (int k = 0; k < NPATHS && n < max; k++)
    if (path_runs_here(k)) names[n++] = paths[k].name;
  return n;
}

/* The names of the table, "avx512, avx2, scalar": for messages. */
const char *dm_simd_known(void) {
  static char known[64];
  if (!known[0])
    for (int k = 0; k < NPATHS; k++)
      snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s", k ? ", " : "",
               paths[k].name);
  return known;
}
