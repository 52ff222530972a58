/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** restitution_laws.c — restitution that depends on the impact speed
** (issue 25, item 3; restitution.c, docs/model.md).
**
** Laws:
**   1. Two disks of species a and b meet at a chosen normal impact speed
**      g.n: the normal relative velocity after is -alpha(g.n) g.n, with
**      alpha the pair's law in closed form, written out here again
**      (threshold: 1 below v_c, alpha from v_c on; viscoelastic: the
**      [1/4] Pade approximant of Mueller & Poeschel, PRE 84, 021302,
**      2011), to 1e-12 relative; the tangential relative velocity and the
**      momentum are kept, and energy_lost grows by (1 - alpha^2) mu
**      (g.n)^2 / 2, the kinetic energy's drop.  Tolerance: the measured
**      alpha is a difference of velocities of size |g| computed with a few
**      roundings each, so its error is a few 1e-16 |g| / (alpha g.n); the
**      impacts below keep alpha g.n >= 0.01 |g|, which is 1e-13 at most.
**   2. The viscoelastic law is the series of Ramirez, Poeschel, Brilliantov
**      and Schwager (PRE 60, 4465, 1999) at small x = sqrt(beta) g^(1/10):
**      (1 - eps)/x^2 -> C1 = sqrt(pi) Gamma(3/5) / (2^(1/5) 5^(2/5)
**      Gamma(21/10)) = 1.15344, no x^3 term, and the x^4 coefficient
**      (3/5) C1^2; it lies in (0, 1], falls with the speed, and as x^-3 at
**      large x.  Tolerances: the approximant's coefficients have six
**      digits, so C1 to 1e-5 (its x^3 term, c3 - c1 c2 = -2e-6, times
**      x = 1e-3, is far below); the x^4 coefficient, from difference
**      quotients at x = 0.01 and 0.02 with the x^5 term taken off, to 1e-3
**      (what is left is the x^6 term times 4e-4, and the approximant's
**      x^4 coefficient is the series' only to its fit); the large-x tail
**      eps x^3 -> c1/c4 to 2e-3 at x = 1e3 (the next term is 1/x).
**   3. Exact identities: the constant law given as laws runs bit for bit
**      as the matrix of numbers, and so does a threshold law with v_c = 0
**      (every impact has g.n > 0); the TC model makes a collision elastic
**      whatever the law (g.n' = -g.n to round-off).
**   4. A checkpoint of a sim with all three laws loads with the same laws
**      and resumes bit for bit (same fingerprint after 20000 more
**      collisions than the run that never stopped), as does dm_copy; the
**      energy books close with a law (E0 - E = energy_lost to 1e-12 E0).
*/
#define _POSIX_C_SOURCE 200809L   /* mkstemp */
#include <unistd.h>
#include "check_sim.h"

static const double C1P = 0.501086, C2P = 1.15345, C3P = 0.577977, C4P = 0.532178;

static double eps_closed(double beta, double g) {
  double x = sqrt(beta) * pow(g, 0.1);
  return (1 + C1P * x) / (1 + C1P * x + C2P * pow(x, 2) + C3P * pow(x, 3) + C4P * pow(x, 4));
}

/* A configuration of two species, a (mass 1, diameter 1) and b, of na and
   nb disks; the rest is the caller's. */
static void two_species(dm_config *c, dm_species sp[2], double mass_b, double diameter_b, long na,
                        long nb) {
  memset(sp, 0, 2 * sizeof *sp);
  snprintf(sp[0].name, DM_NAME_MAX, "a");
  snprintf(sp[1].name, DM_NAME_MAX, "b");
  sp[0].mass = 1, sp[0].diameter = 1, sp[0].count = na;
  sp[1].mass = mass_b, sp[1].diameter = diameter_b, sp[1].count = nb;
  memset(c, 0, sizeof *c);
  c->nspecies = 2;
  c->species = sp;
}

/* Two species, a (mass 1, diameter 1) and b (mass 3, diameter 1.4), one
   disk each, in an elastic box of 40 x 40: the a-b pair has the law under
   test, a-a and b-b the constant 0.9 (never used: they never meet). */
static dm_sim *two_disks(dm_law ab) {
  static dm_species sp[2];
  dm_config c;
  two_species(&c, sp, 3, 1.4, 1, 1);
  dm_law other = {DM_LAW_CONSTANT, 0.9, 0, 0}, laws[4] = {other, ab, ab, other};
  c.laws = laws;
  c.width = c.height = 40;
  c.temperature = 1;
  c.seed = 3;
  char err[DM_ERR_MAX];
  dm_sim *s = dm_new(&c, err, sizeof err);
  if (!s) fprintf(stderr, "dm_new: %s\n", err);
  return s;
}

typedef struct {
  double gn, gn_after, gt, gt_after, p[2], p_after[2], e_drop, lost, mu;
} impact;

/* The a disk comes at the resting b disk with normal speed gn and
   tangential speed gt, placed so that it touches it with the line of
   centres at angle phi after a flight of 0.5 / gn; one collision is run. */
static impact collide(dm_sim *s, double gn, double gt, double phi) {
  double nx = cos(phi), ny = sin(phi), tx = -ny, ty = nx, contact = 0.5 + 0.7, flight = 0.5 / gn;
  long ia = s->b[0].species == 0 ? 0 : 1, ib = 1 - ia;
  double ma = dm_species_get(s, 0)->mass, mb = dm_species_get(s, 1)->mass;
  double ga[2] = {gn * nx + gt * tx, gn * ny + gt * ty};
  double xb = 20, yb = 20, xc = xb - contact * nx, yc = yb - contact * ny;
  check_put(s, ib, xb, yb, 0, 0);
  check_put(s, ia, xc - flight * ga[0], yc - flight * ga[1], ga[0], ga[1]);
  check_restart(s);
  impact r;
  double E0 = dm_kinetic_energy(s), lost0 = dm_totals_get(s)->energy_lost;
  r.gn = gn, r.gt = gt, r.mu = ma * mb / (ma + mb);
  r.p[0] = ma * ga[0], r.p[1] = ma * ga[1];
  uint64_t c0 = dm_totals_get(s)->collisions;
  CHECK(check_run_collisions(s, 1) == DM_OK && dm_totals_get(s)->collisions == c0 + 1,
        "one collision at g.n = %g: %s", gn, dm_error(s));
  double x[2], y[2], vx[2], vy[2];
  int k[2];
  dm_particle(s, ia, &x[0], &y[0], &vx[0], &vy[0], &k[0]);
  dm_particle(s, ib, &x[1], &y[1], &vx[1], &vy[1], &k[1]);
  double gx = vx[0] - vx[1], gy = vy[0] - vy[1];
  r.gn_after = gx * nx + gy * ny;
  r.gt_after = gx * tx + gy * ty;
  r.p_after[0] = ma * vx[0] + mb * vx[1], r.p_after[1] = ma * vy[0] + mb * vy[1];
  r.e_drop = E0 - dm_kinetic_energy(s);
  r.lost = dm_totals_get(s)->energy_lost - lost0;
  return r;
}

/* Law 1 at one speed: alpha measured against the expected one, in a sim
   of its own whose clock starts at 0 (a disk's position is x0 + v (t -
   t0): at t ~ 1e6, after slow impacts, the round-off of t would move a
   fast disk by 1e-10 v and tilt the line of centres by as much). */
static void check_impact(dm_law law, double gn, double expected, const char *what) {
  double gt = 0.3 * gn, phi = 0.7;
  dm_sim *s = two_disks(law);
  CHECK(s != NULL, "two disks");
  if (!s) return;
  impact r = collide(s, gn, gt, phi);
  dm_free(s);
  double alpha = -r.gn_after / r.gn, g = hypot(gn, gt);
  CHECK(fabs(alpha - expected) <= 1e-12 * expected, "%s at g.n = %.17g: alpha %.17g, closed form %.17g",
        what, gn, alpha, expected);
  CHECK(fabs(r.gt_after - r.gt) <= 1e-14 * g, "%s: tangential velocity kept (%.3g)", what,
        r.gt_after - r.gt);
  CHECK(fabs(r.p_after[0] - r.p[0]) <= 1e-14 * 4 * g && fabs(r.p_after[1] - r.p[1]) <= 1e-14 * 4 * g,
        "%s: momentum kept", what);
  double lost = 0.5 * (1 - expected * expected) * r.mu * gn * gn;
  CHECK(fabs(r.lost - lost) <= 1e-12 * r.mu * gn * gn, "%s: energy_lost %.17g, law %.17g", what,
        r.lost, lost);
  CHECK(fabs(r.e_drop - r.lost) <= 1e-12 * r.mu * g * g, "%s: the kinetic energy falls by what is lost",
        what);
}

static void two_disk_laws(void) {
  const double vc = 0.37, a_hi = 0.55, beta = 0.08;
  dm_law visco = {DM_LAW_VISCOELASTIC, 1, 0, beta}, threshold = {DM_LAW_THRESHOLD, a_hi, vc, 0};
  dm_law constant = {DM_LAW_CONSTANT, 0.3, 0, 0};
  /* viscoelastic, from 1e-6 to 1e4 (eps from 0.99 to 0.59) */
  int n = 0;
  for (double g = 1e-6; g <= 1.1e4; g *= 10, n++) check_impact(visco, g, eps_closed(beta, g), "viscoelastic");
  printf("viscoelastic: %d impacts from 1e-6 to 1e4, eps from %.4f to %.4f\n", n,
         eps_closed(beta, 1e-6), eps_closed(beta, 1e4));
  /* the threshold's two sides: 1e-12 below v_c, where the round-off of
     g.n (1e-16) cannot cross it */
  check_impact(threshold, vc * (1 - 1e-12), 1, "threshold, just below v_c");
  check_impact(threshold, 0.5 * vc, 1, "threshold, half v_c");
  check_impact(threshold, 1e-9, 1, "threshold, 1e-9");
  check_impact(threshold, vc * (1 + 1e-12), a_hi, "threshold, just above v_c");
  check_impact(threshold, 3 * vc, a_hi, "threshold, above v_c");
  check_impact(threshold, 1e4, a_hi, "threshold, 1e4");
  check_impact(constant, 0.2, 0.3, "constant");
  check_impact(constant, 20, 0.3, "constant, fast");
  /* the law reads back; the TC model overrides it (both collided just now) */
  dm_sim *s = two_disks(visco);
  CHECK(s != NULL, "two disks");
  if (!s) return;
  dm_law l = dm_restitution_law(s, 1, 0);
  CHECK(l.kind == DM_LAW_VISCOELASTIC && l.beta == beta && dm_restitution(s, 0, 1) == 1,
        "the a-b law reads back");
  impact first = collide(s, 0.8, 0.1, 0.2);
  CHECK(fabs(first.gn_after / first.gn + eps_closed(beta, 0.8)) < 1e-12, "the law before tc");
  CHECK(dm_set_tc(s, 1e12) == DM_OK, "tc");
  impact r = collide(s, 0.8, 0.1, 0.2);
  CHECK(fabs(r.gn_after + r.gn) <= 1e-14 * r.gn && r.lost == 0,
        "TC model: elastic whatever the law (g.n' = %.17g for g.n = %.17g, lost %g)", r.gn_after,
        r.gn, r.lost);
  dm_free(s);
}

static void series(void) {
  const double pi = acos(-1);
  double c1 = sqrt(pi) * tgamma(0.6) / (pow(2, 0.2) * pow(5, 0.4) * tgamma(2.1));
  dm_law l = {DM_LAW_VISCOELASTIC, 1, 0, 1};        /* beta = 1: x = g^(1/10) */
  double x = 1e-3, g = pow(x, 10);
  double e = dm_law_alpha(&l, g), q2 = (1 - e) / (x * x);
  CHECK(fabs(q2 - c1) < 1e-5, "(1 - eps)/x^2 at x = 1e-3: %.8f, C1 = %.8f", q2, c1);
  /* the x^4 coefficient from two small x, with the x^2 term taken off */
  double xa = 0.02, xb = 0.01, ra, rb;
  ra = (dm_law_alpha(&l, pow(xa, 10)) - 1 + C2P * xa * xa) / pow(xa, 4);
  rb = (dm_law_alpha(&l, pow(xb, 10)) - 1 + C2P * xb * xb) / pow(xb, 4);
  double c4 = 2 * rb - ra;                           /* Richardson: the x^5 term off */
  CHECK(fabs(c4 - 0.6 * c1 * c1) < 1e-3, "x^4 coefficient %.6f, (3/5) C1^2 = %.6f", c4, 0.6 * c1 * c1);
  CHECK(fabs(C3P - C1P * C2P) < 1e-5, "no x^3 term: c3 - c1 c2 = %.2g", C3P - C1P * C2P);
  /* (0, 1], decreasing, x^-3 at large x */
  double prev = 1;
  int ok = 1;
  for (double v = 1e-12; v < 1e12; v *= 1.5) {
    double a = dm_law_alpha(&l, v);
    ok &= a > 0 && a <= 1 && a < prev;
    prev = a;
  }
  CHECK(ok && dm_law_alpha(&l, 0) == 1, "eps in (0, 1], decreasing in the speed, 1 at rest");
  double big = 1e30, xbig = pow(big, 0.1);
  double tail = dm_law_alpha(&l, big) * pow(xbig, 3);
  CHECK(fabs(tail / (C1P / C4P) - 1) < 2e-3, "eps x^3 -> c1/c4 at large x: %.6f vs %.6f", tail,
        C1P / C4P);
  printf("C1 %.6f (1-eps)/x^2 %.6f | x^4: %.5f vs %.5f | tail %.5f vs %.5f\n", c1, q2, c4,
         0.6 * c1 * c1, tail, C1P / C4P);
}

/* A dense-ish gas of two species with the given restitution. */
static dm_sim *gas(const double *alpha, const dm_law *laws, unsigned long seed) {
  static dm_species sp[2];
  dm_config c;
  two_species(&c, sp, 2, 1.3, 150, 100);
  c.restitution = alpha;
  c.laws = laws;
  c.temperature = 1;
  c.seed = seed;
  char err[DM_ERR_MAX];
  if (dm_box_from_packing(&c, 0.2, 1, err, sizeof err) != DM_OK) return NULL;
  for (int k = 0; k < DM_NSIDES; k++) c.walls[k].kind = k == DM_BOTTOM ? DM_WALL_SAWTOOTH : DM_WALL_ELASTIC;
  c.walls[DM_BOTTOM].v0 = 1;
  dm_sim *s = dm_new(&c, err, sizeof err);
  if (!s) fprintf(stderr, "dm_new: %s\n", err);
  return s;
}

static void identities(void) {
  double alpha[4] = {0.9, 0.8, 0.8, 0.7};
  dm_law constant[4], zero_threshold[4];
  for (int k = 0; k < 4; k++) {
    constant[k] = (dm_law){DM_LAW_CONSTANT, alpha[k], 0, 0};
    zero_threshold[k] = (dm_law){DM_LAW_THRESHOLD, alpha[k], 0, 0};
  }
  dm_sim *m = gas(alpha, NULL, 5), *c = gas(NULL, constant, 5), *z = gas(NULL, zero_threshold, 5);
  CHECK(m && c && z, "three gases");
  if (!m || !c || !z) return;
  for (int i = 0; i < 3; i++) {
    dm_sim *s = i == 0 ? m : i == 1 ? c : z;
    CHECK(check_run_collisions(s, 30000) == DM_OK, "run %d: %s", i, dm_error(s));
  }
  CHECK(dm_fingerprint(m) == dm_fingerprint(c), "the constant law as laws: bit for bit the matrix");
  CHECK(dm_fingerprint(m) == dm_fingerprint(z), "threshold v_c = 0: bit for bit the constant alpha");
  CHECK(dm_setup_fingerprint(m) == dm_setup_fingerprint(c), "same set-up fingerprint");
  CHECK(dm_setup_fingerprint(m) != dm_setup_fingerprint(z), "a threshold law is another set-up");
  dm_free(m);
  dm_free(c);
  dm_free(z);
}

static void checkpoint(void) {
  dm_law laws[4] = {{DM_LAW_THRESHOLD, 0.6, 0.2, 0}, {DM_LAW_VISCOELASTIC, 1, 0, 0.3},
                    {DM_LAW_VISCOELASTIC, 1, 0, 0.3}, {DM_LAW_CONSTANT, 0.85, 0, 0}};
  dm_sim *a = gas(NULL, laws, 8);
  CHECK(a != NULL, "gas with laws");
  if (!a) return;
  double E0 = dm_kinetic_energy(a);
  CHECK(check_run_collisions(a, 20000) == DM_OK, "run: %s", dm_error(a));
  const dm_totals *t = dm_totals_get(a);
  double books = fabs(E0 + t->energy_in - dm_kinetic_energy(a) - t->energy_lost);
  CHECK(books <= 1e-12 * (E0 + t->energy_in), "energy books with laws: off by %.3g", books);
  dm_sim *b = check_reload(a, "laws-test");
  char err[DM_ERR_MAX];
  dm_sim *c = dm_copy(a, err, sizeof err);
  CHECK(c != NULL, "copy: %s", err);
  if (!b || !c) return;
  int same = 1;
  for (int i = 0; i < 2; i++)
    for (int j = 0; j < 2; j++) {
      dm_law x = dm_restitution_law(a, i, j), y = dm_restitution_law(b, i, j);
      same &= x.kind == y.kind && x.alpha == y.alpha && x.threshold == y.threshold && x.beta == y.beta;
    }
  CHECK(same, "the laws read back from the checkpoint");
  CHECK(dm_fingerprint(a) == dm_fingerprint(b), "loaded: the same state");
  for (int i = 0; i < 3; i++) {
    dm_sim *s = i == 0 ? a : i == 1 ? b : c;
    CHECK(check_run_collisions(s, 20000) == DM_OK, "run on %d: %s", i, dm_error(s));
  }
  CHECK(dm_fingerprint(a) == dm_fingerprint(b), "resumed from the checkpoint: bit for bit");
  CHECK(dm_fingerprint(a) == dm_fingerprint(c), "the copy: bit for bit");
  dm_free(a);
  dm_free(b);
  dm_free(c);
}

int main(void) {
  two_disk_laws();
  series();
  identities();
  checkpoint();
  return check_done();
}
