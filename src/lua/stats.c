/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** stats.c — the module demon.stats: GSL histograms, weighted means and
** a Gaussian kernel density estimate, for the analysis library.
**
**   local stats = require "demon.stats"
**   local h = stats.histogram{ lo = -0.5, hi = 0.5, bins = 100 }
**   h:add(x, w); h:get(i); h:range(i); h:counts(); h:mean(); h:sigma()
**   stats.mean(x, w), stats.sd(x, w), stats.kde(x, bandwidth, grid, w)
**   stats.linfit(X, y, w)   weighted linear least squares (GSL multifit)
**
** Lists cross in bulk as Lua arrays (1-based); bins are numbered from 1.
*/
#include <stdlib.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_histogram.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_statistics_double.h>
#include "internal.h"

#define DEMON_HISTOGRAM "demon.histogram"

typedef struct {
  gsl_histogram *h;
  size_t charged;          /* its bytes, taken from the memory budget */
} hist_box;

/* What gsl_histogram_alloc(n) allocates: the struct, n + 1 edges, n bins. */
static size_t hist_bytes(size_t n) { return sizeof(gsl_histogram) + (2 * n + 1) * sizeof(double); }

/* A histogram of n bins in box b, its bytes taken from the budget first. */
static void hist_alloc(lua_State *L, const dl_place *p, hist_box *b, size_t n) {
  dl_memory_take(L, p, hist_bytes(n));
  b->charged = hist_bytes(n);
  if (!(b->h = gsl_histogram_alloc(n))) {
    util_budget_give(b->charged);
    b->charged = 0;
    luaL_error(L, "stats.histogram: out of memory");
  }
}

static gsl_histogram *check_hist(lua_State *L, int i) {
  hist_box *b = luaL_testudata(L, i, DEMON_HISTOGRAM);
  if (b == NULL)
    luaL_error(L, "histogram: expected a demon.histogram as self, got %s (call methods with a "
                  "colon: h:add(x))", luaL_typename(L, i));
  if (!b->h) luaL_error(L, "attempt to use a closed demon.histogram");
  return b->h;
}

/* An array of numbers at idx, copied into a fresh buffer (a userdata left
   on the stack, so an error frees it).  *n receives its length. */
static double *numbers(lua_State *L, int idx, const char *fn, const char *what, size_t *n) {
  dl_place p = dl_place_of(fn);
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) != LUA_TTABLE) dl_expected(L, &p, idx, what);
  size_t len = (size_t)lua_rawlen(L, idx);
  double *v = lua_newuserdatauv(L, (len ? len : 1) * sizeof *v, 0);
  for (size_t i = 0; i < len; i++) {
    lua_rawgeti(L, idx, (lua_Integer)i + 1);
    int ok;
    v[i] = lua_tonumberx(L, -1, &ok);
    if (!ok || !isfinite(v[i])) {
      dl_place q = dl_item(&p, (lua_Integer)i + 1);
      dl_expected(L, &q, -1, "a finite number");
    }
    lua_pop(L, 1);
  }
  *n = len;
  return v;
}

/* Optional weights of the same length as the data (NULL when absent). */
static double *weights(lua_State *L, int idx, const char *fn, size_t n) {
  if (lua_isnoneornil(L, idx)) return NULL;
  size_t m;
  double *w = numbers(L, idx, fn, "a list of weights", &m);
  if (m != n) luaL_error(L, "%s: %d weights for %d values", fn, (int)m, (int)n);
  for (size_t i = 0; i < m; i++)
    if (w[i] < 0) luaL_error(L, "%s: weight %d is negative", fn, (int)i + 1);
  return w;
}

/* ** Histograms ************************************************************ */

static int hist_new(lua_State *L) {
  dl_place p = dl_place_of("stats.histogram");
  static const char *const keys[] = {"lo", "hi", "bins", "edges", NULL};
  dl_checktable(L, 1, &p, "a table like { lo = -0.5, hi = 0.5, bins = 100 }");
  dl_checkkeys(L, 1, &p, keys);
  lua_settop(L, 1);
  hist_box *b = lua_newuserdatauv(L, sizeof *b, 0);
  b->h = NULL;
  b->charged = 0;
  luaL_setmetatable(L, DEMON_HISTOGRAM);
  if (dl_field(L, 1, "edges") != LUA_TNIL) {
    size_t n;
    double *e = numbers(L, -1, "stats.histogram", "a list of bin edges", &n);
    if (n < 2) return dl_error(L, &p, "edges: expected at least 2 edges");
    for (size_t i = 1; i < n; i++)
      if (!(e[i] > e[i - 1])) return dl_error(L, &p, "edges: expected increasing numbers");
    hist_alloc(L, &p, b, n - 1);
    gsl_histogram_set_ranges(b->h, e, n);
    lua_pop(L, 2);
  } else {
    lua_pop(L, 1);
    lua_Integer bins = dl_optinteger(L, 1, "bins", &p, 1, 100000000, 100);
    dl_field(L, 1, "lo");
    dl_place q = dl_key(&p, "lo");
    double lo = dl_number(L, -1, &q, (dl_range){-HUGE_VAL, HUGE_VAL, 1, 1});
    dl_field(L, 1, "hi");
    q = dl_key(&p, "hi");
    double hi = dl_number(L, -1, &q, (dl_range){lo, HUGE_VAL, 1, 1});
    lua_pop(L, 2);
    hist_alloc(L, &p, b, (size_t)bins);
    gsl_histogram_set_ranges_uniform(b->h, lo, hi);
  }
  return 1;
}

/* h:add(x [, weight]): true if x fell in a bin, false if outside. */
static int hist_add(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  dl_place fn = dl_place_of("histogram:add"), px = dl_key(&fn, "x"), pw = dl_key(&fn, "weight");
  double x = dl_anynumber(L, 2, &px), w = lua_isnoneornil(L, 3) ? 1.0 : dl_anynumber(L, 3, &pw);
  lua_pushboolean(L, gsl_histogram_accumulate(h, x, w) == GSL_SUCCESS);
  return 1;
}

/* The bin numbered (from 1) at i, for the method fn. */
static size_t check_bin(lua_State *L, gsl_histogram *h, int i, const char *fn) {
  dl_place f = dl_place_of(fn), p = dl_key(&f, "bin");
  return (size_t)dl_integer(L, i, &p, 1, (lua_Integer)gsl_histogram_bins(h)) - 1;
}

static int hist_get(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  lua_pushnumber(L, gsl_histogram_get(h, check_bin(L, h, 2, "histogram:get")));
  return 1;
}

static int hist_range(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  double lo, hi;
  gsl_histogram_get_range(h, check_bin(L, h, 2, "histogram:range"), &lo, &hi);
  lua_pushnumber(L, lo);
  lua_pushnumber(L, hi);
  return 2;
}

/* h:find(x): the bin holding x, or nil. */
static int hist_find(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  dl_place fn = dl_place_of("histogram:find"), px = dl_key(&fn, "x");
  double x = dl_anynumber(L, 2, &px);
  size_t i;
  /* gsl_histogram_find calls the GSL error handler (abort) when x is out
     of range: look first */
  if (!(x >= h->range[0] && x < h->range[h->n])) return 0;
  gsl_histogram_find(h, x, &i);
  lua_pushinteger(L, (lua_Integer)i + 1);
  return 1;
}

static int hist_bins(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)gsl_histogram_bins(check_hist(L, 1)));
  return 1;
}

static int hist_counts(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  size_t n = gsl_histogram_bins(h);
  lua_createtable(L, (int)n, 0);
  for (size_t i = 0; i < n; i++) {
    lua_pushnumber(L, gsl_histogram_get(h, i));
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

static int hist_edges(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  size_t n = gsl_histogram_bins(h);
  lua_createtable(L, (int)n + 1, 0);
  for (size_t i = 0; i <= n; i++) {
    lua_pushnumber(L, h->range[i]);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

/* h:pdf(): count / (sum of counts x bin width), bin by bin. */
static int hist_pdf(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1);
  size_t n = gsl_histogram_bins(h);
  double sum = gsl_histogram_sum(h);
  lua_createtable(L, (int)n, 0);
  for (size_t i = 0; i < n; i++) {
    double width = h->range[i + 1] - h->range[i];
    lua_pushnumber(L, sum > 0 ? h->bin[i] / (sum * width) : 0);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

static int hist_sum(lua_State *L) {
  lua_pushnumber(L, gsl_histogram_sum(check_hist(L, 1)));
  return 1;
}

static int hist_mean(lua_State *L) {
  lua_pushnumber(L, gsl_histogram_mean(check_hist(L, 1)));
  return 1;
}

static int hist_sigma(lua_State *L) {
  lua_pushnumber(L, gsl_histogram_sigma(check_hist(L, 1)));
  return 1;
}

static int hist_reset(lua_State *L) {
  gsl_histogram_reset(check_hist(L, 1));
  return 0;
}

/* h:pool(other): add other's counts, bin by bin (same edges). */
static int hist_pool(lua_State *L) {
  gsl_histogram *h = check_hist(L, 1), *o = check_hist(L, 2);
  if (!gsl_histogram_equal_bins_p(h, o)) return luaL_error(L, "histogram:pool: the bins differ");
  gsl_histogram_add(h, o);
  return 0;
}

static int hist_close(lua_State *L) {
  hist_box *b = luaL_checkudata(L, 1, DEMON_HISTOGRAM);
  gsl_histogram_free(b->h);
  b->h = NULL;
  util_budget_give(b->charged);
  b->charged = 0;
  return 0;
}

static int hist_tostring(lua_State *L) {
  hist_box *b = luaL_checkudata(L, 1, DEMON_HISTOGRAM);
  if (!b->h) lua_pushliteral(L, "demon.histogram (closed)");
  else lua_pushfstring(L, "demon.histogram: %d bins [%f, %f), sum %f", (int)b->h->n, b->h->range[0],
                       b->h->range[b->h->n], gsl_histogram_sum(b->h));
  return 1;
}

/* ** Statistics of lists *************************************************** */

static int stats_mean(lua_State *L) {
  size_t n;
  lua_settop(L, 2);                  /* the buffers go above the arguments */
  double *x = numbers(L, 1, "stats.mean", "a list of numbers", &n);
  double *w = weights(L, 2, "stats.mean", n);
  if (n == 0) return luaL_error(L, "stats.mean: an empty list");
  lua_pushnumber(L, w ? gsl_stats_wmean(w, 1, x, 1, n) : gsl_stats_mean(x, 1, n));
  return 1;
}

/* Sample standard deviation (n - 1); weighted: GSL's unbiased form for
   frequency-like weights. */
static int stats_sd(lua_State *L) {
  size_t n;
  lua_settop(L, 2);
  double *x = numbers(L, 1, "stats.sd", "a list of numbers", &n);
  double *w = weights(L, 2, "stats.sd", n);
  if (n < 2) return luaL_error(L, "stats.sd: needs at least 2 values");
  lua_pushnumber(L, w ? gsl_stats_wsd(w, 1, x, 1, n) : gsl_stats_sd(x, 1, n));
  return 1;
}

/* stats.kde(x, bandwidth, grid [, w]): the Gaussian kernel density
   estimate sum_k w_k K((g - x_k)/h) / (h sum w) at each point g of grid.
   Kernels are cut at 9 bandwidths, where they are below 1e-17. */
static int stats_kde(lua_State *L) {
  size_t n, m;
  lua_settop(L, 4);
  double *x = numbers(L, 1, "stats.kde", "a list of data points", &n);
  dl_place fn = dl_place_of("stats.kde"), ph = dl_key(&fn, "bandwidth");
  double h = dl_number(L, 2, &ph, DL_POSITIVE);
  double *g = numbers(L, 3, "stats.kde", "a list of points to evaluate at", &m);
  double *w = weights(L, 4, "stats.kde", n);
  double total = 0;
  for (size_t k = 0; k < n; k++) total += w ? w[k] : 1;
  double norm = total > 0 ? 1 / (total * h * sqrt(2 * DM_PI)) : 0;
  lua_createtable(L, (int)m, 0);
  for (size_t j = 0; j < m; j++) {
    double sum = 0;
    for (size_t k = 0; k < n; k++) {
      double u = (g[j] - x[k]) / h;
      if (fabs(u) < 9) sum += (w ? w[k] : 1) * exp(-0.5 * u * u);
    }
    lua_pushnumber(L, sum * norm);
    lua_rawseti(L, -2, (lua_Integer)j + 1);
  }
  return 1;
}

static const luaL_Reg hist_methods[] = {
  {"add", hist_add},       {"get", hist_get},   {"range", hist_range}, {"find", hist_find},
  {"bins", hist_bins},     {"counts", hist_counts}, {"edges", hist_edges}, {"pdf", hist_pdf},
  {"sum", hist_sum},       {"mean", hist_mean}, {"sigma", hist_sigma}, {"reset", hist_reset},
  {"pool", hist_pool},     {"close", hist_close}, {NULL, NULL}};


/* ** Linear least squares ************************************************** */

/* The design matrix X of stats.linfit: a list of n rows of p numbers each,
   into a fresh GSL matrix (freed by the caller; NULL: out of memory). */
static gsl_matrix *design(lua_State *L, int idx, size_t n, size_t *p) {
  dl_place pl = dl_place_of("stats.linfit");
  if (lua_type(L, idx) != LUA_TTABLE) dl_expected(L, &pl, idx, "a list of rows (the design matrix X)");
  if ((size_t)lua_rawlen(L, idx) != n)
    luaL_error(L, "stats.linfit: X has %d rows for %d values", (int)lua_rawlen(L, idx), (int)n);
  gsl_matrix *X = NULL;
  for (size_t i = 0; i < n; i++) {
    lua_rawgeti(L, idx, (lua_Integer)i + 1);
    dl_place q = dl_item(&pl, (lua_Integer)i + 1);
    if (lua_type(L, -1) != LUA_TTABLE) { gsl_matrix_free(X); dl_expected(L, &q, -1, "a row: a list of numbers"); }
    size_t m = (size_t)lua_rawlen(L, -1);
    if (i == 0) {
      if (m == 0 || m > n) luaL_error(L, "stats.linfit: rows of X need 1 to %d numbers (as many as values), got %d", (int)n, (int)m);
      *p = m;
      if (!(X = gsl_matrix_alloc(n, m))) luaL_error(L, "stats.linfit: out of memory");
    } else if (m != *p) {
      gsl_matrix_free(X);
      luaL_error(L, "stats.linfit: row %d of X has %d numbers, row 1 has %d", (int)i + 1, (int)m, (int)*p);
    }
    for (size_t j = 0; j < m; j++) {
      lua_rawgeti(L, -1, (lua_Integer)j + 1);
      int ok;
      double v = lua_tonumberx(L, -1, &ok);
      if (!ok || !isfinite(v)) {
        gsl_matrix_free(X);
        luaL_error(L, "stats.linfit: X[%d][%d]: expected a finite number", (int)i + 1, (int)j + 1);
      }
      gsl_matrix_set(X, i, j, v);
      lua_pop(L, 1);
    }
    lua_pop(L, 1);
  }
  return X;
}

static void push_vector(lua_State *L, const gsl_vector *v) {
  lua_createtable(L, (int)v->size, 0);
  for (size_t i = 0; i < v->size; i++) {
    lua_pushnumber(L, gsl_vector_get(v, i));
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
}

/* stats.linfit(X, y [, w]): the c minimising sum_i w_i (y_i - X_i . c)^2
   (w = 1 / sigma^2; all 1 when absent), by GSL's SVD-based multifit.
   Returns { c = {...}, cov = { rows }, chisq =, dof = n - p }: cov is
   (X^T W X)^-1, the covariance of c when the w are the inverse variances
   (not rescaled by chisq / dof: the caller judges the fit by chisq). */
static int stats_linfit(lua_State *L) {
  size_t n, p = 0;
  lua_settop(L, 3);
  double *y = numbers(L, 2, "stats.linfit", "a list of values y", &n);
  double *w = weights(L, 3, "stats.linfit", n);
  if (n == 0) return luaL_error(L, "stats.linfit: no values to fit");
  gsl_matrix *X = design(L, 1, n, &p);
  /* X, the workspace (another n x p, two p x p, 2 n + 2 p), cov, c and
     wv: taken from the memory budget before the workspace is made */
  size_t bytes = (2 * n * p + 3 * p * p + 3 * n + 4 * p) * sizeof(double) + 1024;
  if (!util_budget_take(bytes)) {
    gsl_matrix_free(X);
    const char *why = dl_memory_why(L);
    return luaL_error(L, "stats.linfit: %s", why ? why : "out of memory");
  }
  gsl_vector *c = gsl_vector_alloc(p), *wv = gsl_vector_alloc(n);
  gsl_matrix *cov = gsl_matrix_alloc(p, p);
  gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(n, p);
  int status = GSL_ENOMEM;
  double chisq = 0;
  if (c && wv && cov && ws) {
    for (size_t i = 0; i < n; i++) gsl_vector_set(wv, i, w ? w[i] : 1.0);
    gsl_vector_const_view yv = gsl_vector_const_view_array(y, n);
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    status = gsl_multifit_wlinear(X, wv, &yv.vector, c, cov, &chisq, ws);
    gsl_set_error_handler(old);
  }
  if (status == GSL_SUCCESS) {
    lua_createtable(L, 0, 4);
    push_vector(L, c);
    lua_setfield(L, -2, "c");
    lua_createtable(L, (int)p, 0);
    for (size_t i = 0; i < p; i++) {
      gsl_vector_view row = gsl_matrix_row(cov, i);
      push_vector(L, &row.vector);
      lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    lua_setfield(L, -2, "cov");
    lua_pushnumber(L, chisq);
    lua_setfield(L, -2, "chisq");
    lua_pushinteger(L, (lua_Integer)(n - p));
    lua_setfield(L, -2, "dof");
  }
  gsl_multifit_linear_free(ws);
  gsl_matrix_free(cov);
  gsl_vector_free(wv);
  gsl_vector_free(c);
  gsl_matrix_free(X);
  util_budget_give(bytes);
  if (status != GSL_SUCCESS) return luaL_error(L, "stats.linfit: %s", gsl_strerror(status));
  return 1;
}

static const luaL_Reg functions[] = {
  {"histogram", hist_new}, {"mean", stats_mean}, {"sd", stats_sd}, {"kde", stats_kde},
  {"linfit", stats_linfit},
  {NULL, NULL}};

static const luaL_Reg hist_metamethods[] = {
  {"__gc", hist_close}, {"__close", hist_close}, {"__tostring", hist_tostring}, {NULL, NULL}};

int dl_open_stats(lua_State *L) {
  dl_newclass(L, DEMON_HISTOGRAM, hist_methods, hist_metamethods);
  luaL_newlib(L, functions);
  return 1;
}
