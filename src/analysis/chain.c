/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** chain.c — the exact solver for birth–death chains on a 2-D lattice.
**
** Every question asked of the chain is a linear system with the matrix
** A = -Q (Q the generator), states ordered layer by layer: A is block
** tridiagonal, its diagonal blocks (one layer) tridiagonal, its
** off-diagonal blocks couple (i, j) only to (i +- 1, j).  A mean first-passage
** time solves A x = 1 off the target (x = 0 on it: the target's rows are
** replaced by those of the identity); the stationary law solves pi A = 0;
** an entrance law solves w A = mu.
**
** Block elimination from the top layer down: S_n1 = A_n1,n1 and
**     S_i = A_i,i - A_i,i+1 S_i+1^-1 A_i+1,i,
** each S_i kept as its LU factors; the sweeps for x and w then take one
** solve per layer with each.  A layer of m states costs about 4/3 m^3
** operations and m^2 doubles.
**
** Accuracy.  A is a (weakly) diagonally dominant M-matrix: off-diagonal
** entries <= 0, row sums ("margins") >= 0.  Written in its off-diagonal
** entries and its margins, Gaussian elimination without pivoting never
** subtracts two positive numbers: the Schur complement's off-diagonals
** grow in magnitude, its margins grow, and each diagonal entry is
** recomputed as margin + |off-diagonals| rather than updated (the idea of
** Grassmann, Taksar & Heyman, Oper. Res. 33, 1107 (1985), here applied to
** the blocks as well as inside them).  The solves then meet only sums of
** non-negative terms, so every computed number, however small, has a
** relative error of a few units of rounding per operation along its way:
** pi is as accurate at 1e-250 as at 1e-2 (tests/lua/chain_exact.lua).
** The stationary law of layer 0 is GTH's own: the last pivot is an exact
** zero and the law is read from L.  Layers are scaled by powers of two
** (exactly) as the sweep goes up and the exponents kept, and pi's
** logarithm is available, so that nothing overflows and nothing above the
** smallest double underflows.
**
** A 1-D chain (n2 = 0) has blocks of one state: S_i is then the rate
** down1(i) and pi(i+1)/pi(i) = up1(i)/down1(i+1), the product formula.
*/
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_matrix.h>
#include "chain_internal.h"

#define LN2 0.69314718055994530942             /* log 2 */

/* ** The chain ********************************************************** */

static const char *const rate_names[4] = {"up1", "down1", "up2", "down2"};

/* Is the jump of kind k from (i, j) one that leaves the lattice? */
static int leaves_lattice(const mc_spec *sp, int k, int i, int j) {
  switch (k) {
  case 0: return i == sp->n1;
  case 1: return i == 0;
  case 2: return j == sp->n2;
  default: return j == 0;
  }
}

/* A number for a message: "nan" rather than the C library's "-nan". */
static double shown(double x) { return isnan(x) ? NAN : x; }

static mc_status check_rates(const mc_spec *sp, char *err, size_t errlen) {
  const double *rates[4] = {sp->up1, sp->down1, sp->up2, sp->down2};
  for (int k = 0; k < 4; k++) {
    if (!rates[k]) return mc_fail(MC_EINVAL, err, errlen, "%s: missing", rate_names[k]);
    for (int i = 0; i <= sp->n1; i++)
      for (int j = 0; j <= sp->n2; j++) {
        long at = (long)i * (sp->n2 + 1) + j;
        double r = rates[k][at];
        if (!isfinite(r) || r < 0)
          return mc_fail(MC_EINVAL, err, errlen,
                         "%s[%ld], state (%d, %d): expected a finite rate >= 0, got %g",
                         rate_names[k], at + 1, i, j, shown(r));
        if (r != 0 && leaves_lattice(sp, k, i, j))
          return mc_fail(MC_EINVAL, err, errlen,
                         "%s[%ld], state (%d, %d): the jump leaves the lattice, so its rate "
                         "must be 0, got %g", rate_names[k], at + 1, i, j, r);
      }
  }
  return MC_OK;
}

static mc_status check_windows(const mc_spec *sp, char *err, size_t errlen) {
  if ((sp->jlo == NULL) != (sp->jhi == NULL))
    return mc_fail(MC_EINVAL, err, errlen, "jlo and jhi: give both or neither");
  if (!sp->jlo) return MC_OK;
  for (int i = 0; i <= sp->n1; i++) {
    if (sp->jlo[i] < 0 || sp->jlo[i] > sp->n2)
      return mc_fail(MC_EINVAL, err, errlen, "jlo[%d] (layer i = %d): expected 0..%d, got %d",
                     i + 1, i, sp->n2, sp->jlo[i]);
    if (sp->jhi[i] < sp->jlo[i] || sp->jhi[i] > sp->n2)
      return mc_fail(MC_EINVAL, err, errlen,
                     "jhi[%d] (layer i = %d): expected jlo[%d] = %d .. %d, got %d", i + 1, i,
                     i + 1, sp->jlo[i], sp->n2, sp->jhi[i]);
  }
  return MC_OK;
}

void mc_free(mc_chain *c) {
  if (!c) return;
  util_free(c->jlo);
  util_free(c->jhi);
  util_free(c->first);
  util_free(c->up1);
  util_free(c->down1);
  util_free(c->up2);
  util_free(c->down2);
  util_free(c);
}

/* The rates per numbered state, a jump out of the windows dropped. */
static void copy_rates(mc_chain *c, const mc_spec *sp) {
  for (int i = 0; i <= c->n1; i++)
    MC_FOR_LAYER(c, i, s, j) {
      long at = mc_lattice_index(c, i, (int)j);
      c->up1[s] = mc_window_has(c, i + 1, (int)j) ? sp->up1[at] : 0;
      c->down1[s] = mc_window_has(c, i - 1, (int)j) ? sp->down1[at] : 0;
      c->up2[s] = j < c->jhi[i] ? sp->up2[at] : 0;
      c->down2[s] = j > c->jlo[i] ? sp->down2[at] : 0;
    }
}

mc_chain *mc_new(const mc_spec *sp, mc_status *st, char *err, size_t errlen) {
  if (sp->n1 < 0 || sp->n2 < 0 || sp->n1 > 100000 || sp->n2 > 100000 ||
      (double)(sp->n1 + 1) * (sp->n2 + 1) > 1e7) {
    *st = mc_fail(MC_EINVAL, err, errlen, "n1 = %d, n2 = %d: expected 0..100000 each and at "
                  "most 1e7 states", sp->n1, sp->n2);
    return NULL;
  }
  if ((*st = check_windows(sp, err, errlen)) || (*st = check_rates(sp, err, errlen))) return NULL;
  mc_chain *c = util_alloc(1, sizeof *c);
  if (!c) goto nomem;
  c->n1 = sp->n1;
  c->n2 = sp->n2;
  c->lattice = (long)(sp->n1 + 1) * (sp->n2 + 1);
  size_t layers = (size_t)sp->n1 + 1;
  c->jlo = util_alloc(1, layers * sizeof *c->jlo);
  c->jhi = util_alloc(1, layers * sizeof *c->jhi);
  c->first = util_alloc(1, (layers + 1) * sizeof *c->first);
  if (!c->jlo || !c->jhi || !c->first) goto nomem;
  c->first[0] = 0;
  for (int i = 0; i <= sp->n1; i++) {
    c->jlo[i] = sp->jlo ? sp->jlo[i] : 0;
    c->jhi[i] = sp->jhi ? sp->jhi[i] : sp->n2;
    c->first[i + 1] = c->first[i] + mc_layer_size(c, i);
  }
  c->nstates = c->first[layers];
  size_t bytes = (size_t)c->nstates * sizeof(double);
  if (!(c->up1 = util_alloc(1, bytes)) || !(c->down1 = util_alloc(1, bytes)) || !(c->up2 = util_alloc(1, bytes)) ||
      !(c->down2 = util_alloc(1, bytes)))
    goto nomem;
  copy_rates(c, sp);
  *st = MC_OK;
  return c;
nomem:
  mc_free(c);
  *st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  return NULL;
}

void mc_shape(const mc_chain *c, int *n1, int *n2) {
  *n1 = c->n1;
  *n2 = c->n2;
}

long mc_lattice_size(const mc_chain *c) { return c->lattice; }
long mc_window_size(const mc_chain *c) { return c->nstates; }
int mc_in_window(const mc_chain *c, int i, int j) { return mc_window_has(c, i, j); }

/* ** Which states reach which ******************************************* */

/* The layer of numbered state s (binary search in first[]). */
static int layer_of(const mc_chain *c, long s) {
  int lo = 0, hi = c->n1;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (c->first[mid] <= s) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/* The four neighbours of s, and the rate of the jump s -> neighbour
   (forward) or neighbour -> s (backward); -1 where there is none. */
static void neighbours(const mc_chain *c, long s, int forward, long nb[4], double rate[4]) {
  int i = layer_of(c, s), j = c->jlo[i] + (int)(s - c->first[i]);
  int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; k++) {
    int ni = i + di[k], nj = j + dj[k];
    nb[k] = mc_window_has(c, ni, nj) ? mc_state(c, ni, nj) : -1;
    if (nb[k] < 0) { rate[k] = 0; continue; }
    const double *towards[4] = {c->up1, c->down1, c->up2, c->down2};
    /* backward: the neighbour's jump back to s is of the opposite kind */
    rate[k] = forward ? towards[k][s] : towards[k ^ 1][nb[k]];
  }
}

int mc_reach(const mc_chain *c, unsigned char *mark, int forward) {
  long *queue = util_alloc(1, (size_t)c->nstates * sizeof *queue), head = 0, tail = 0;
  if (!queue) return -1;
  for (long s = 0; s < c->nstates; s++)
    if (mark[s]) queue[tail++] = s;
  while (head < tail) {
    long s = queue[head++], nb[4];
    double rate[4];
    neighbours(c, s, forward, nb, rate);
    for (int k = 0; k < 4; k++)
      if (nb[k] >= 0 && rate[k] > 0 && !mark[nb[k]]) {
        mark[nb[k]] = 1;
        queue[tail++] = nb[k];
      }
  }
  util_free(queue);
  return 0;
}

static void state_name(const mc_chain *c, long s, int *i, int *j) {
  *i = layer_of(c, s);
  *j = c->jlo[*i] + (int)(s - c->first[*i]);
}

static mc_status check_irreducible(const mc_chain *c, char *err, size_t errlen) {
  unsigned char *mark = util_alloc((size_t)c->nstates, 1);
  if (!mark) return mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  mc_status st = MC_OK;
  for (int forward = 1; forward >= 0 && !st; forward--) {
    memset(mark, 0, (size_t)c->nstates);
    mark[0] = 1;
    if (mc_reach(c, mark, forward)) st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
    for (long s = 0; s < c->nstates && !st; s++)
      if (!mark[s]) {
        int i, j;
        state_name(c, s, &i, &j);
        st = mc_fail(MC_EREDUCIBLE, err, errlen,
                     "the chain is not irreducible on its windows: state (%d, %d) %s state "
                     "(0, %d)", i, j, forward ? "cannot be reached from" : "cannot reach",
                     c->jlo[0]);
      }
  }
  util_free(mark);
  return st;
}

mc_status mc_target_marks(const mc_chain *c, const unsigned char *target, unsigned char **out,
                              char *err, size_t errlen) {
  unsigned char *t = util_alloc((size_t)c->nstates, 1), *mark = util_alloc((size_t)c->nstates, 1);
  mc_status st = MC_OK;
  if (!t || !mark) { st = mc_fail(MC_ENOMEM, err, errlen, "out of memory"); goto done; }
  long n = 0;
  for (int i = 0; i <= c->n1; i++)
    MC_FOR_LAYER(c, i, s, j) n += (t[s] = mark[s] = target[mc_lattice_index(c, i, (int)j)] != 0);
  if (n == 0) { st = mc_fail(MC_EINVAL, err, errlen, "the target holds no state of the windows"); goto done; }
  if (mc_reach(c, mark, 0)) { st = mc_fail(MC_ENOMEM, err, errlen, "out of memory"); goto done; }
  for (long s = 0; s < c->nstates; s++)
    if (!mark[s]) {
      int i, j;
      state_name(c, s, &i, &j);
      st = mc_fail(MC_EUNREACHABLE, err, errlen, "the target cannot be reached from state (%d, %d)", i, j);
      break;
    }
done:
  util_free(mark);
  if (st) util_free(t);
  else *out = t;
  return st;
}

/* ** The factors ******************************************************** */

/* The block elimination of A = -Q: the LU factors of each S_i, and the
   target (NULL: none, the stationary problem) whose rows are the
   identity's. */
/* A layer's m x m matrix, its bytes taken from the memory budget
   (util/budget.h) first, given back by matrix_free. */
static size_t matrix_bytes(size_t m) {
  return sizeof(gsl_matrix) + sizeof(gsl_block) + m * m * sizeof(double);
}

static gsl_matrix *matrix_new(size_t m) {
  if (!util_budget_take(matrix_bytes(m))) return NULL;
  gsl_matrix *a = gsl_matrix_alloc(m, m);
  if (!a) util_budget_give(matrix_bytes(m));
  return a;
}

static void matrix_free(gsl_matrix *a) {
  if (!a) return;
  util_budget_give(matrix_bytes(a->size1));
  gsl_matrix_free(a);
}

typedef struct {
  const mc_chain *c;
  const unsigned char *target;      /* per numbered state */
  gsl_matrix **lu;                  /* per layer */
} factors;

/* The couplings of A's row s, as magnitudes (A's entries are minus
   these): to (i+1, j), (i-1, j), (i, j+1), (i, j-1).  A target row has
   none. */
static double coupling_up(const factors *f, long s) { return f->target && f->target[s] ? 0 : f->c->up1[s]; }
static double coupling_down(const factors *f, long s) { return f->target && f->target[s] ? 0 : f->c->down1[s]; }
static double coupling_right(const factors *f, long s) { return f->target && f->target[s] ? 0 : f->c->up2[s]; }
static double coupling_left(const factors *f, long s) { return f->target && f->target[s] ? 0 : f->c->down2[s]; }

static void factors_free(factors *f) {
  if (f->lu)
    for (int i = 0; i <= f->c->n1; i++) matrix_free(f->lu[i]);
  util_free(f->lu);
  f->lu = NULL;
}

/* S x = b in place (x holds b on entry), and x S = b. */
static void solve_column(const gsl_matrix *lu, double *x) {
  gsl_vector_view v = gsl_vector_view_array(x, lu->size1);
  gsl_blas_dtrsv(CblasLower, CblasNoTrans, CblasUnit, lu, &v.vector);
  gsl_blas_dtrsv(CblasUpper, CblasNoTrans, CblasNonUnit, lu, &v.vector);
}

static void solve_row(const gsl_matrix *lu, double *x) {
  gsl_vector_view v = gsl_vector_view_array(x, lu->size1);
  gsl_blas_dtrsv(CblasUpper, CblasTrans, CblasNonUnit, lu, &v.vector);
  gsl_blas_dtrsv(CblasLower, CblasTrans, CblasUnit, lu, &v.vector);
}

/* Column b of S^-1: the unit vector's forward solve starts at row b. */
static void inverse_column(const gsl_matrix *lu, size_t b, double *z) {
  size_t m = lu->size1;
  memset(z, 0, m * sizeof *z);
  z[b] = 1;
  gsl_matrix_const_view tail = gsl_matrix_const_submatrix(lu, b, b, m - b, m - b);
  gsl_vector_view zt = gsl_vector_view_array(z + b, m - b);
  gsl_blas_dtrsv(CblasLower, CblasNoTrans, CblasUnit, &tail.matrix, &zt.vector);
  gsl_vector_view v = gsl_vector_view_array(z, m);
  gsl_blas_dtrsv(CblasUpper, CblasNoTrans, CblasNonUnit, lu, &v.vector);
}

/* LU without pivoting of the M-matrix S whose row sums are t (changed):
   pivots recomputed as margin + |off-diagonals| (see the top).  Returns
   the row of the first pivot that is not positive, or m if none. */
static size_t gth_factor(gsl_matrix *S, double *t) {
  size_t m = S->size1;
  for (size_t k = 0; k < m; k++) {
    double *row_k = gsl_matrix_ptr(S, k, 0), pivot = t[k];
    for (size_t j = k + 1; j < m; j++) pivot -= row_k[j];
    row_k[k] = pivot;
    if (!(pivot > 0)) return k;
    for (size_t i = k + 1; i < m; i++) {
      double *row_i = gsl_matrix_ptr(S, i, 0);
      if (row_i[k] == 0) continue;
      double l = row_i[k] / pivot;       /* <= 0 */
      row_i[k] = l;
      t[i] -= l * t[k];
      for (size_t j = k + 1; j < m; j++) row_i[j] -= l * row_k[j];
    }
  }
  return m;
}

/* Layer i's block of A, its off-diagonal entries, and its margins (row
   sums over all columns: 1 on a target row, 0 elsewhere). */
static void layer_block(const factors *f, int i, gsl_matrix *S, double *margin) {
  const mc_chain *c = f->c;
  gsl_matrix_set_zero(S);
  MC_FOR_LAYER(c, i, s, j) {
    size_t r = (size_t)(s - c->first[i]);
    margin[r] = f->target && f->target[s] ? 1 : 0;
    if (r > 0) gsl_matrix_set(S, r, r - 1, -coupling_left(f, s));
    if (r + 1 < S->size1) gsl_matrix_set(S, r, r + 1, -coupling_right(f, s));
  }
}

/* S_i -= A_i,i+1 S_i+1^-1 A_i+1,i, and the margins with it:
   margin_i += |A_i,i+1| S_i+1^-1 margin_i+1.  z: scratch of layer i+1. */
static void eliminate_layer_above(const factors *f, int i, gsl_matrix *S, double *margin,
                                  const double *margin_above, double *z) {
  const mc_chain *c = f->c;
  const gsl_matrix *above = f->lu[i + 1];
  long up_first = c->first[i + 1];
  memcpy(z, margin_above, above->size1 * sizeof *z);
  solve_column(above, z);
  MC_FOR_LAYER(c, i, s, j) {
    double up = coupling_up(f, s);
    if (up > 0) margin[s - c->first[i]] += up * z[mc_state(c, i + 1, (int)j) - up_first];
  }
  MC_FOR_LAYER(c, i, col, jc) {
    if (!mc_window_has(c, i + 1, (int)jc)) continue;
    long b = mc_state(c, i + 1, (int)jc);
    double down = coupling_down(f, b);
    if (down == 0) continue;
    inverse_column(above, (size_t)(b - up_first), z);
    MC_FOR_LAYER(c, i, s, j) {
      double up = coupling_up(f, s);
      if (up > 0) {
        double *a = gsl_matrix_ptr(S, (size_t)(s - c->first[i]), (size_t)(col - c->first[i]));
        *a -= up * z[mc_state(c, i + 1, (int)j) - up_first] * down;
      }
    }
  }
}

static double factor_bytes(const mc_chain *c) {
  double bytes = 0;
  for (int i = 0; i <= c->n1; i++) bytes += 8.0 * mc_layer_size(c, i) * mc_layer_size(c, i);
  return bytes;
}

/* Factor every layer, top down.  For the stationary problem (no target)
   the last pivot of layer 0 is zero, as it must: *singular_ok. */
static mc_status factor(factors *f, char *err, size_t errlen) {
  const mc_chain *c = f->c;
  if (factor_bytes(c) > MC_FACTOR_MAX_BYTES)
    return mc_fail(MC_ENOMEM, err, errlen, "the solver would need %.0f MiB for %ld states "
                   "(more than %.0f): narrow the windows", factor_bytes(c) / 1048576.0,
                   c->nstates, MC_FACTOR_MAX_BYTES / 1048576.0);
  long widest = 0;
  for (int i = 0; i <= c->n1; i++)
    if (mc_layer_size(c, i) > widest) widest = mc_layer_size(c, i);
  f->lu = util_alloc((size_t)c->n1 + 1, sizeof *f->lu);
  double *margin = util_alloc(1, (size_t)c->nstates * sizeof *margin);
  double *z = util_alloc(1, (size_t)widest * sizeof *z);
  mc_status st = MC_OK;
  if (!f->lu || !margin || !z) { st = mc_fail(MC_ENOMEM, err, errlen, "out of memory"); goto done; }
  for (int i = c->n1; i >= 0 && !st; i--) {
    size_t m = (size_t)mc_layer_size(c, i);
    double *t = margin + c->first[i];
    if (!(f->lu[i] = matrix_new(m))) { st = mc_fail(MC_ENOMEM, err, errlen, "out of memory"); break; }
    layer_block(f, i, f->lu[i], t);
    if (i < c->n1) eliminate_layer_above(f, i, f->lu[i], t, margin + c->first[i + 1], z);
    /* S_i's own margins count its couplings to layer i-1 too; GTH changes
       them, so factor a copy and keep t (margin_i) for the layer below */
    MC_FOR_LAYER(c, i, s, j) z[s - c->first[i]] = t[s - c->first[i]] + coupling_down(f, s);
    size_t bad = gth_factor(f->lu[i], z);
    int stationary_end = !f->target && i == 0 && bad == m - 1;
    if (bad < m && !stationary_end) {
      int si, sj;
      state_name(c, c->first[i] + (long)bad, &si, &sj);
      st = mc_fail(MC_ENUMERIC, err, errlen, "the elimination met a zero pivot at state (%d, %d)", si, sj);
    }
  }
done:
  util_free(margin);
  util_free(z);
  if (st) factors_free(f);
  return st;
}

/* ** Mean first-passage times ******************************************* */

/* A x = b (b, x per numbered state; b is overwritten by y). */
static void sweep_columns(const factors *f, double *b, double *x) {
  const mc_chain *c = f->c;
  for (int i = c->n1 - 1; i >= 0; i--) {          /* y_i = b_i + |A_i,i+1| S_i+1^-1 y_i+1 */
    double *z = x + c->first[i + 1];
    memcpy(z, b + c->first[i + 1], (size_t)mc_layer_size(c, i + 1) * sizeof *z);
    solve_column(f->lu[i + 1], z);
    MC_FOR_LAYER(c, i, s, j) {
      double up = coupling_up(f, s);
      if (up > 0) b[s] += up * z[mc_state(c, i + 1, (int)j) - c->first[i + 1]];
    }
  }
  for (int i = 0; i <= c->n1; i++) {              /* x_i = S_i^-1 (y_i + |A_i,i-1| x_i-1) */
    double *xi = x + c->first[i];
    MC_FOR_LAYER(c, i, s, j) {
      xi[s - c->first[i]] = b[s];
      double down = coupling_down(f, s);
      if (down > 0) xi[s - c->first[i]] += down * x[mc_state(c, i - 1, (int)j)];
    }
    solve_column(f->lu[i], xi);
  }
}

/* MC_OK if x[0..n-1] are all finite (rates near the largest double can
   make a sum overflow). */
static mc_status finite_or_fail(const double *x, long n, const char *what, char *err, size_t errlen) {
  for (long k = 0; k < n; k++)
    if (!isfinite(x[k]))
      return mc_fail(MC_ENUMERIC, err, errlen, "the %s left the range of a double: rescale the rates", what);
  return MC_OK;
}

static void to_lattice(const mc_chain *c, const double *per_state, double *lattice, double outside) {
  for (long k = 0; k < c->lattice; k++) lattice[k] = outside;
  for (int i = 0; i <= c->n1; i++)
    MC_FOR_LAYER(c, i, s, j) lattice[mc_lattice_index(c, i, (int)j)] = per_state[s];
}

/* The factors for a target given lattice-wide. */
static mc_status factor_target(const mc_chain *c, const unsigned char *target, factors *f,
                               unsigned char **marks, char *err, size_t errlen) {
  mc_status st = mc_target_marks(c, target, marks, err, errlen);
  if (st) return st;
  *f = (factors){c, *marks, NULL};
  if ((st = factor(f, err, errlen))) {
    util_free(*marks);
    *marks = NULL;
  }
  return st;
}

mc_status mc_mfpt(const mc_chain *c, const unsigned char *target, double *tau, char *err,
                  size_t errlen) {
  factors f;
  unsigned char *marks;
  mc_status st = factor_target(c, target, &f, &marks, err, errlen);
  if (st) return st;
  double *b = util_alloc(1, (size_t)c->nstates * sizeof *b), *x = util_alloc(1, (size_t)c->nstates * sizeof *x);
  if (!b || !x) st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  else {
    for (long s = 0; s < c->nstates; s++) b[s] = marks[s] ? 0 : 1;
    sweep_columns(&f, b, x);
    st = finite_or_fail(x, c->nstates, "passage times", err, errlen);
    to_lattice(c, x, tau, NAN);
  }
  util_free(b);
  util_free(x);
  util_free(marks);
  factors_free(&f);
  return st;
}

/* ** Entrance laws ****************************************************** */

/* The right-hand side of one step up of the row sweep, rho_i+1 +
   w_i |A_i,i+1|, into w + first[i+1]. */
static void row_rhs_up(const factors *f, int i, const double *rho, double *w) {
  const mc_chain *c = f->c;
  double *next = w + c->first[i + 1];
  memcpy(next, rho + c->first[i + 1], (size_t)mc_layer_size(c, i + 1) * sizeof *next);
  MC_FOR_LAYER(c, i, s, j) {
    double up = coupling_up(f, s);
    if (up > 0) next[mc_state(c, i + 1, (int)j) - c->first[i + 1]] += w[s] * up;
  }
}

/* One step up: w_i+1 = (rho_i+1 + w_i |A_i,i+1|) S_i+1^-1. */
static void row_step_up(const factors *f, int i, const double *rho, double *w) {
  row_rhs_up(f, i, rho, w);
  solve_row(f->lu[i + 1], w + f->c->first[i + 1]);
}

/* w A = mu (mu, w per numbered state; mu is overwritten by rho). */
static void sweep_rows(const factors *f, double *mu, double *w) {
  const mc_chain *c = f->c;
  for (int i = c->n1 - 1; i >= 0; i--) {   /* rho_i = mu_i + rho_i+1 S_i+1^-1 |A_i+1,i| */
    double *z = w + c->first[i + 1];
    memcpy(z, mu + c->first[i + 1], (size_t)mc_layer_size(c, i + 1) * sizeof *z);
    solve_row(f->lu[i + 1], z);
    MC_FOR_LAYER(c, i + 1, b, j) {
      double down = coupling_down(f, b);
      if (down > 0) mu[mc_state(c, i, (int)j)] += z[b - c->first[i + 1]] * down;
    }
  }
  memcpy(w, mu, (size_t)mc_layer_size(c, 0) * sizeof *w);
  solve_row(f->lu[0], w);
  for (int i = 0; i < c->n1; i++) row_step_up(f, i, mu, w);
}

/* The entrance law into the factored target from the law mu (per numbered
   state, >= 0, sum 1; overwritten): into and occupation per numbered
   state (occupation may be NULL). */
static void entrance_of(const factors *f, double *mu, double *into, double *occupation) {
  const mc_chain *c = f->c;
  sweep_rows(f, mu, into);
  for (long s = 0; s < c->nstates; s++) {
    if (occupation) occupation[s] = f->target[s] ? 0 : into[s];
    if (!f->target[s]) into[s] = 0;
  }
}

/* A lattice-wide law restricted to the windows and normalised. */
static mc_status window_law(const mc_chain *c, const double *from, double *mu, char *err,
                            size_t errlen) {
  double total = 0;
  for (int i = 0; i <= c->n1; i++)
    MC_FOR_LAYER(c, i, s, j) {
      double p = from[mc_lattice_index(c, i, (int)j)];
      if (!isfinite(p) || p < 0)
        return mc_fail(MC_EINVAL, err, errlen, "the starting law at state (%d, %d): expected a "
                       "finite weight >= 0, got %g", i, (int)j, shown(p));
      total += mu[s] = p;
    }
  if (!(total > 0)) return mc_fail(MC_EINVAL, err, errlen, "the starting law has no weight in the windows");
  for (long s = 0; s < c->nstates; s++) mu[s] /= total;
  return MC_OK;
}

mc_status mc_entrance(const mc_chain *c, const unsigned char *target, const double *from,
                      double *into, double *occupation, char *err, size_t errlen) {
  size_t bytes = (size_t)c->nstates * sizeof(double);
  double *mu = util_alloc(1, bytes), *w = util_alloc(1, bytes), *occ = occupation ? util_alloc(1, bytes) : NULL;
  mc_status st = MC_OK;
  if (!mu || !w || (occupation && !occ)) st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  if (!st) st = window_law(c, from, mu, err, errlen);
  factors f = {c, NULL, NULL};
  unsigned char *marks = NULL;
  if (!st) st = factor_target(c, target, &f, &marks, err, errlen);
  if (!st) {
    entrance_of(&f, mu, w, occ);
    st = finite_or_fail(occ ? occ : w, c->nstates, "occupation times", err, errlen);
    to_lattice(c, w, into, 0);
    if (occupation) to_lattice(c, occ, occupation, 0);
  }
  factors_free(&f);
  util_free(marks);
  util_free(mu);
  util_free(w);
  util_free(occ);
  return st;
}

/* ** Residence times **************************************************** */

static double l1_distance(const double *a, const double *b, long n) {
  double d = 0;
  for (long k = 0; k < n; k++) d += fabs(a[k] - b[k]);
  return d;
}

/* Alternate the entrances into A and into B until the law of the
   entrances into A stops changing (the entrance chain forgets its start
   geometrically; 1000 rounds without settling to 1e-13 is an error).
   scratch holds two laws. */
static mc_status alternate(const factors *fa, const factors *fb, double *nu_a, double *nu_b,
                           double *scratch, int *rounds, char *err, size_t errlen) {
  const mc_chain *c = fa->c;
  size_t bytes = (size_t)c->nstates * sizeof(double);
  double *start = scratch, *previous = scratch + c->nstates;
  long nb = 0;
  for (long s = 0; s < c->nstates; s++) nb += fb->target[s];
  for (long s = 0; s < c->nstates; s++) nu_b[s] = fb->target[s] ? 1.0 / (double)nb : 0;
  memset(nu_a, 0, bytes);
  for (*rounds = 1; *rounds <= 1000; ++*rounds) {
    memcpy(previous, nu_a, bytes);
    memcpy(start, nu_b, bytes);
    entrance_of(fa, start, nu_a, NULL);
    memcpy(start, nu_a, bytes);
    entrance_of(fb, start, nu_b, NULL);
    if (l1_distance(nu_a, previous, c->nstates) < 1e-13) return MC_OK;
  }
  return mc_fail(MC_ENUMERIC, err, errlen, "the entrance laws did not settle in 1000 rounds");
}

static double mean_over(const double *law, const double *x, long n) {
  double m = 0;
  for (long s = 0; s < n; s++)
    if (law[s] > 0) m += law[s] * x[s];
  return m;
}

mc_status mc_residence_times(const mc_chain *c, const unsigned char *a, const unsigned char *b,
                             mc_residence *r, char *err, size_t errlen) {
  for (long k = 0; k < c->lattice; k++)
    if (a[k] && b[k])
      return mc_fail(MC_EINVAL, err, errlen, "the sets A and B share state (%ld, %ld)",
                     k / (c->n2 + 1), k % (c->n2 + 1));
  size_t bytes = (size_t)c->nstates * sizeof(double);
  factors fa = {c, NULL, NULL}, fb = {c, NULL, NULL};
  unsigned char *ma = NULL, *mb = NULL;
  double *nu_a = util_alloc(1, bytes), *nu_b = util_alloc(1, bytes), *t1 = util_alloc(1, 2 * bytes), *t2 = util_alloc(1, bytes);
  mc_status st = MC_OK;
  if (!nu_a || !nu_b || !t1 || !t2) st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  if (!st) st = factor_target(c, a, &fa, &ma, err, errlen);
  if (!st) st = factor_target(c, b, &fb, &mb, err, errlen);
  if (!st) st = alternate(&fa, &fb, nu_a, nu_b, t1, &r->iterations, err, errlen);
  if (!st) {
    for (long s = 0; s < c->nstates; s++) t1[s] = mb[s] ? 0 : 1;
    sweep_columns(&fb, t1, t2);                 /* t2: time to B */
    r->time_a = mean_over(nu_a, t2, c->nstates);
    for (long s = 0; s < c->nstates; s++) t1[s] = ma[s] ? 0 : 1;
    sweep_columns(&fa, t1, t2);                 /* t2: time to A */
    r->time_b = mean_over(nu_b, t2, c->nstates);
    if (!isfinite(r->time_a) || !isfinite(r->time_b))
      st = mc_fail(MC_ENUMERIC, err, errlen, "the residence times left the range of a double");
    to_lattice(c, nu_a, r->entrance_a, 0);
    to_lattice(c, nu_b, r->entrance_b, 0);
  }
  factors_free(&fa);
  factors_free(&fb);
  util_free(ma);
  util_free(mb);
  util_free(nu_a);
  util_free(nu_b);
  util_free(t1);
  util_free(t2);
  return st;
}

/* ** The stationary law ************************************************* */

/* Scale v[0..m-1] by the power of two that brings its largest value into
   [1/2, 1) — exactly, with no rounding — and return that power's exponent
   (0 if v is all zero). */
static int rescale(double *v, long m) {
  double top = 0;
  for (long k = 0; k < m; k++)
    if (v[k] > top) top = v[k];
  if (!(top > 0) || !isfinite(top)) return 0;
  int exponent;
  frexp(top, &exponent);
  for (long k = 0; k < m; k++) v[k] = ldexp(v[k], -exponent);
  return exponent;
}

/* pi A = 0: layer 0 from GTH (L^T pi_0 = e_last), the layers above by
   the row sweep with rho = 0; each layer scaled by a power of two, its
   exponent (an integer, exact) in scale[i].  In an irreducible chain no
   state has pi = 0: a zero, or an overflow, means that a layer's law spans
   more than the range of a double. */
static mc_status stationary_layers(const factors *f, double *pi, double *scale, double *zero,
                                   char *err, size_t errlen) {
  const mc_chain *c = f->c;
  long m0 = mc_layer_size(c, 0);
  memset(pi, 0, (size_t)m0 * sizeof *pi);
  pi[m0 - 1] = 1;
  gsl_vector_view v = gsl_vector_view_array(pi, (size_t)m0);
  gsl_blas_dtrsv(CblasLower, CblasTrans, CblasUnit, f->lu[0], &v.vector);
  scale[0] = rescale(pi, m0);
  for (int i = 0; i < c->n1; i++) {
    /* scaled before the solve as well as after, so that neighbouring
       layers may differ by more than the range of a double */
    double *next = pi + c->first[i + 1];
    long m = mc_layer_size(c, i + 1);
    row_rhs_up(f, i, zero, pi);
    int before = rescale(next, m);
    solve_row(f->lu[i + 1], next);
    scale[i + 1] = scale[i] + before + rescale(next, m);
  }
  for (int i = 0; i <= c->n1; i++)
    MC_FOR_LAYER(c, i, s, j)
      if (!isfinite(pi[s]) || !(pi[s] > 0))
        return mc_fail(MC_ENUMERIC, err, errlen, "the stationary law spans more than the range "
                       "of a double inside layer i = %d: narrow its window", i);
  return MC_OK;
}

/* log of the total weight sum_i 2^scale_i sum(pi_i). */
static double log_total(const mc_chain *c, const double *pi, const double *scale) {
  double top = -INFINITY, sum = 0;
  for (int i = 0; i <= c->n1; i++)
    if (scale[i] > top) top = scale[i];
  for (int i = 0; i <= c->n1; i++) {
    double layer = 0;
    MC_FOR_LAYER(c, i, s, j) layer += pi[s];
    sum += ldexp(layer, (int)(scale[i] - top));
  }
  return top * LN2 + log(sum);
}

/* The largest relative imbalance |inflow - outflow| / max(inflow, outflow)
   of a state, from log pi so that no value underflows: the inflow over
   the outflow is sum_n exp(log pi_n + log rate(n -> s) - log pi_s - log out_s). */
static double balance_residual(const mc_chain *c, const double *logp) {
  double worst = 0;
  for (long s = 0; s < c->nstates; s++) {
    double out = mc_out_rate(c, s);
    if (!(out > 0) || !isfinite(logp[s])) continue;
    long nb[4];
    double rate[4], ratio = 0;
    neighbours(c, s, 0, nb, rate);
    for (int k = 0; k < 4; k++)
      if (nb[k] >= 0 && rate[k] > 0) ratio += exp(logp[nb[k]] + log(rate[k]) - logp[s] - log(out));
    double imbalance = fabs(ratio - 1) / (ratio > 1 ? ratio : 1);
    if (imbalance > worst) worst = imbalance;
  }
  return worst;
}

mc_status mc_stationary(const mc_chain *c, double *pi, double *logpi, double *residual, char *err,
                        size_t errlen) {
  mc_status st = check_irreducible(c, err, errlen);
  if (st) return st;
  factors f = {c, NULL, NULL};
  double *p = util_alloc(1, (size_t)c->nstates * sizeof *p), *zero = util_alloc((size_t)c->nstates, sizeof *zero);
  double *exponents = util_alloc(1, ((size_t)c->n1 + 1) * sizeof *exponents);
  double *logp = util_alloc(1, (size_t)c->nstates * sizeof *logp);
  if (!p || !zero || !exponents || !logp) st = mc_fail(MC_ENOMEM, err, errlen, "out of memory");
  if (!st) st = factor(&f, err, errlen);
  if (!st) st = stationary_layers(&f, p, exponents, zero, err, errlen);
  if (!st) {
    double lz = log_total(c, p, exponents);
    for (int i = 0; i <= c->n1; i++)
      MC_FOR_LAYER(c, i, s, j) {
        double lp = log(p[s]) + exponents[i] * LN2 - lz;
        logp[s] = lp;
        p[s] = exp(lp);
        if (p[s] < DBL_MIN) p[s] = 0;        /* no denormals: tiny values are 0 */
      }
    if (logpi) to_lattice(c, logp, logpi, -INFINITY);
    to_lattice(c, p, pi, 0);
    /* a few hundred roundings at most (see the top); far more means the
       arithmetic broke down, and the law is not returned as if it held */
    if ((*residual = balance_residual(c, logp)) > 1e-8)
      st = mc_fail(MC_ENUMERIC, err, errlen, "the stationary law does not balance: a state's "
                   "inflow and outflow differ by %.3g of its outflow", *residual);
  }
  factors_free(&f);
  util_free(p);
  util_free(zero);
  util_free(exponents);
  util_free(logp);
  return st;
}
