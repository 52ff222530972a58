/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** plate.c — a bottom that really vibrates (docs/model.md, "A plate that
** really shakes").
**
** Laws and identities tested:
**   1. the bouncing ball: one inelastic disk (restitution e on the plate)
**      under gravity g on a plate at y = A (1 + sin(omega t + phase)).  A
**      period-1 orbit (one bounce a period T = 2 pi / omega, at the same
**      phase) leaves at V = g T / 2 and needs the plate's speed there to be
**      u* = V (1 - e) / (1 + e), so it exists for Gamma = A omega^2 / g
**      >= Gamma_1 = pi (1 - e) / (1 + e), at cos(theta*) = Gamma_1 / Gamma.
**      The ball's exact map (t_n, V_n) -> (t_n+1, V_n+1), linearised there,
**      has the Jacobian [[1, (1 + e) / g], [(1 + e) a*, e^2 + (1 + e)^2 a* / g]]
**      (a* = -A omega^2 sin(theta*) the plate's acceleration; the plate's
**      height drops out because the orbit meets it at the same height each
**      time): determinant e^2, trace 1 + e^2 + (1 + e)^2 a* / g, so both
**      eigenvalues are inside the unit circle exactly when sin(theta*) > 0
**      and Gamma^2 < Gamma_1^2 + (2 (1 + e^2) / (1 + e)^2)^2 (Luck & Mehta,
**      PRE 48, 3988, 1993; the window of Tufillaro's high-bounce map is the
**      same, the plate's height dropping out).  With e = 1/2 the window is
**      (1.0472, 1.5268):
**        - inside it, Gamma = 1.3, started off the orbit, the ball settles
**          on it: the last bounces come T apart and at theta*, to 1e-9
**          (round-off; the disturbance decays as e^n);
**        - above it, Gamma = 1.6, started on the orbit to 1e-7, it leaves
**          it: bounces then differ from T by more than 1 %;
**        - below it, Gamma = 0.9 < 1 (the plate never falls faster than g),
**          the ball cannot leave the plate once it has landed: it ends
**          riding it, its hops far shorter than a period; with the TC
**          model (tc = 1e-3 T) those hops stay between tc / 40 and 20 tc
**          (0.075 tc measured), not round-off;
**   2. no disk ever below the plate: at each of 10^6 hits of a vibrated
**      inelastic gas under gravity, and of gases driven by a saw-tooth
**      plate and by two plates with drag, every disk is above both plates,
**      to round-off (1e-12 of a diameter); and the energy books close:
**      kinetic + potential - start = in - lost - drag, to 1e-12 of the
**      energy through;
**   3. the saw-tooth limit: a saw-tooth plate rises at 2 A f and drops back
**      at once, so every hit sees it at 2 A f: a disk bouncing between it
**      and an elastic ceiling takes exactly the velocities it would take
**      at the paper's wall of v0 = 2 A f (to round-off), and its hits come
**      at times that differ from the paper's wall's by no more than the
**      sum over hits of 2 A (1 / w_in + 1 / w_out), O(A): the paper's wall
**      is the limit A -> 0 at fixed A f;
**   4. a checkpoint in the middle of a vibrated run goes on bit for bit as
**      the run that did not stop; a run cut into chunks is the same run;
**   5. bad plates are refused: on a side, a tip in the sweep, a sweep that
**      leaves no room, a disk under the plate.
*/
#include <stdio.h>
#include <unistd.h>
#include "check_sim.h"

static dm_wall plate(double A, double f, double phase, double e, dm_waveform form) {
  return (dm_wall){.kind = DM_WALL_VIBRATING, .amplitude = A, .frequency = f, .phase = phase,
                   .loss = 1 - e, .waveform = form};
}

/* Run one event; returns 1 if it was a hit on the bottom. */
static int one_event(dm_sim *s, dm_status *st) {
  const dm_totals *tot = dm_totals_get(s);
  uint64_t hits = tot->hits[DM_HIT_LEFT + DM_BOTTOM];
  dm_limits lim = {0};
  lim.events = tot->events + 1;
  *st = dm_run(s, &lim);
  return tot->hits[DM_HIT_LEFT + DM_BOTTOM] != hits;
}

/* ** 1. The bouncing ball ************************************************* */

typedef struct {
  double times[4096];
  int n;
} bounces;

/* One disk of diameter 1 dropped on the plate; the times of its first
   `want` bounces. */
static void bounce_tc(double Gamma, double e, double start_phase, double lift, double v_up,
                      int want, bounces *out, double tc) {
  const double g = 1, f = 1, omega = 2 * DM_PI * f, A = Gamma * g / (omega * omega);
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.c.width = 4;
  u.c.height = 40;
  u.c.gravity = g;
  u.c.walls[DM_BOTTOM] = plate(A, f, start_phase, e, DM_WAVE_SINE);
  dm_sim *s = check_make(&u);
  out->n = 0;
  if (!s) return;
  CHECK(dm_set_tc(s, tc) == DM_OK, "tc");
  double yp, vp;
  dm_plate_now(s, DM_BOTTOM, &yp, &vp);
  check_put(s, 0, 2, yp + 0.5 + lift, 0, v_up);
  check_restart(s);
  dm_status st = DM_OK;
  for (long ev = 0; out->n < want && ev < 200000 && st == DM_OK; ev++)
    if (one_event(s, &st)) out->times[out->n++] = dm_time(s);
  CHECK(st == DM_OK, "bouncing ball: %s", dm_error(s));
  dm_free(s);
}

static void bounce(double Gamma, double e, double start_phase, double lift, double v_up,
                   int want, bounces *out) {
  bounce_tc(Gamma, e, start_phase, lift, v_up, want, out, 0);
}

static void bouncing_ball(void) {
  const double e = 0.5, T = 1, g = 1;
  const double gamma1 = DM_PI * (1 - e) / (1 + e);
  const double top = 2 * (1 + e * e) / ((1 + e) * (1 + e));
  const double gamma2 = sqrt(gamma1 * gamma1 + top * top);
  CHECK(fabs(gamma1 - 1.0471976) < 1e-6 && fabs(gamma2 - 1.5268) < 1e-4,
        "the window for e = 1/2: (%.7g, %.5g)", gamma1, gamma2);
  /* Inside: start off the orbit, leaving the plate at theta* with 1.05 V
     (from rest the ball lands and rides the plate: that attractor
     coexists with the orbit, Luck & Mehta's "chattering"). */
  static bounces b;
  double Gamma = 1.3, theta = acos(gamma1 / Gamma), worst_T = 0, worst_phase = 0;
  bounce(Gamma, e, theta, 1e-9, 0.5 * g * T * 1.05, 400, &b);
  CHECK(b.n == 400, "inside the window: %d bounces", b.n);
  for (int k = b.n - 50; k < b.n; k++) {
    worst_T = fmax(worst_T, fabs(b.times[k] - b.times[k - 1] - T));
    double phase = 2 * DM_PI * b.times[k];           /* the plate's, theta* at t = 0 */
    worst_phase = fmax(worst_phase, fabs(remainder(phase, 2 * DM_PI)));
  }
  printf("period-1 orbit at Gamma = %.2f: intervals - T to %.2g, phase - theta* to %.2g "
         "(theta* = %.6f)\n", Gamma, worst_T, worst_phase, theta);
  if (worst_T > 1e-9)
    for (int k = b.n - 12; k < b.n; k++) printf("  bounce %d at %.12f\n", k, b.times[k]);
  CHECK(worst_T < 1e-9, "inside: bounces T apart, worst %.3g", worst_T);
  CHECK(worst_phase < 1e-9, "inside: at theta* = acos(Gamma_1 / Gamma), worst %.3g", worst_phase);
  /* Above: start on the orbit, leaving the plate at theta* with V (1 + 1e-7). */
  Gamma = 1.6;
  theta = acos(gamma1 / Gamma);
  bounce(Gamma, e, theta, 1e-9, 0.5 * g * T * (1 + 1e-7), 400, &b);
  CHECK(b.n == 400, "above the window: %d bounces", b.n);
  double far = 0;
  for (int k = b.n - 50; k < b.n; k++) far = fmax(far, fabs(b.times[k] - b.times[k - 1] - T));
  printf("above the window, Gamma = %.2f: intervals differ from T by up to %.3g\n", Gamma, far);
  CHECK(far > 0.01 * T, "above: the orbit is left (intervals within %.3g of T)", far);
  /* Below: the ball lands and rides the plate. */
  Gamma = 0.9;
  bounce(Gamma, e, 0, 0.05, 0, 4000, &b);
  CHECK(b.n == 4000, "below the window: %d bounces", b.n);
  double longest = 0;
  for (int k = b.n - 1000; k < b.n; k++) longest = fmax(longest, b.times[k] - b.times[k - 1]);
  printf("below the window, Gamma = %.2f: it rides the plate, hops of at most %.3g T\n", Gamma,
         longest / T);
  CHECK(longest < 1e-3 * T, "below: riding the plate (a hop of %.3g T)", longest / T);
  /* With the TC model a hit within tc of the last is elastic: the hops
     shrink until one is shorter than tc, and from then on keep their
     relative speed; their length then changes only with the pressing
     acceleration g + Y'', within [g (1 - Gamma), g (1 + Gamma)], a factor
     of 19 at Gamma = 0.9: they stay above tc / 19 (asserted: tc / 40),
     not shrinking to round-off. */
  const double tc = 1e-3 * T;
  bounce_tc(Gamma, e, 0, 0.05, 0, 4000, &b, tc);
  double shortest = HUGE_VAL;
  longest = 0;
  for (int k = b.n - 1000; k < b.n; k++) {
    shortest = fmin(shortest, b.times[k] - b.times[k - 1]);
    longest = fmax(longest, b.times[k] - b.times[k - 1]);
  }
  printf("below the window with tc = %g T: hops of %.3g to %.3g tc\n", tc / T, shortest / tc, longest / tc);
  CHECK(b.n == 4000 && shortest > tc / 40 && longest < 20 * tc,
        "with tc: hops between tc / 40 and 20 tc (%.3g to %.3g tc)", shortest / tc, longest / tc);
}

/* ** 2. Never below the plate ********************************************* */

/* The deepest any disk is below either plate, in diameters. */
static double deepest(const dm_sim *s) {
  double low, high, v, worst = -HUGE_VAL;
  dm_plate_now(s, DM_BOTTOM, &low, &v);
  dm_plate_now(s, DM_TOP, &high, &v);
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    worst = fmax(worst, fmax(low + 0.5 - y, y - (high - 0.5)));
  }
  return worst;
}

static void never_below(const char *what, check_setup *u, long hits_wanted) {
  dm_sim *s = check_make(u);
  if (!s) return;
  double e0 = dm_kinetic_energy(s) + dm_potential_energy(s), worst = -HUGE_VAL, px0, py0, mass = 0;
  dm_momentum(s, &px0, &py0);
  for (long i = 0; i < dm_count(s); i++) {
    double x, y, vx, vy;
    int k;
    dm_particle(s, i, &x, &y, &vx, &vy, &k);
    mass += dm_species_get(s, k)->mass;
  }
  long hits = 0;
  dm_status st = DM_OK;
  for (long ev = 0; hits < hits_wanted && ev < 40 * hits_wanted && st == DM_OK; ev++)
    if (one_event(s, &st)) {
      hits++;
      worst = fmax(worst, deepest(s));
    }
  CHECK(st == DM_OK, "%s: %s", what, dm_error(s));
  CHECK(hits == hits_wanted, "%s: %ld hits", what, hits);
  CHECK(worst < 1e-12, "%s: a disk %.3g diameters below a plate", what, worst);
  const dm_totals *t = dm_totals_get(s);
  double e = dm_kinetic_energy(s) + dm_potential_energy(s);
  double books = (e - e0) - (t->energy_in - t->energy_lost - t->energy_drag);
  double through = fabs(t->energy_in) + t->energy_lost + t->energy_drag + e0;
  printf("%s: %ld hits, deepest %.3g diameters below (negative: above), books %.3g of %.3g\n",
         what, hits, worst, books, through);
  CHECK(fabs(books) < 1e-12 * through, "%s: energy books off by %.3g of %.3g", what, books,
        through);
  CHECK(dm_overlaps(s) == 0, "%s: overlaps", what);
  /* the momentum the gas gains is what the sides lose, less the weight's
     M g t along y (no drag in this check: it takes momentum too) */
  if (u->c.drag == 0) {
    double px, py, took[2], weight = mass * u->c.gravity * dm_time(s);
    double scale = check_walls_took(s, took) + weight;
    dm_momentum(s, &px, &py);
    double gy = py - py0 + took[1] + weight;
    CHECK(fabs(px - px0 + took[0]) < 1e-12 * scale && fabs(gy) < 1e-12 * scale,
          "%s: the gas gains the momentum the sides lose (%.3g, %.3g of %.3g)", what, px - px0 + took[0],
          gy, scale);
  }
  dm_free(s);
}

static void below_the_plate(void) {
  check_setup u;
  /* 40 disks, alpha = 0.9, under gravity on a plate at Gamma = 3 (elastic
     plate, so the gas stays up); an elastic ceiling. */
  check_setup_gas(&u, 40, 0.05, 0);
  for (int k = 0; k < 4; k++) u.alpha[k] = 0.9;
  u.c.width = 20;
  u.c.height = 40;
  u.c.gravity = 1;
  double f = 0.5, omega = 2 * DM_PI * f;
  u.c.walls[DM_BOTTOM] = plate(3 / (omega * omega), f, 0.3, 1, DM_WAVE_SINE);
  never_below("sine plate, gravity", &u, 1000000);
  /* The same on an inelastic plate (e = 0.8): disks land and ride it. */
  u.c.walls[DM_BOTTOM].loss = 0.2;
  never_below("inelastic sine plate, gravity", &u, 200000);
  /* A saw-tooth plate rising at 2 A f = 2. */
  u.c.walls[DM_BOTTOM] = plate(0.5, 2, 0, 1, DM_WAVE_SAWTOOTH);
  never_below("saw-tooth plate, gravity", &u, 200000);
  /* Two plates, no gravity, drag: the flight is a line in s. */
  u.c.gravity = 0;
  u.c.drag = 0.01;
  u.c.walls[DM_BOTTOM] = plate(0.3, 0.7, 0, 1, DM_WAVE_SINE);
  u.c.walls[DM_TOP] = plate(0.2, 1.1, 1, 1, DM_WAVE_SINE);
  never_below("two sine plates, drag", &u, 200000);
}

/* ** 3. The saw-tooth limit *********************************************** */

/* A disk bouncing straight up and down between the bottom and an elastic
   ceiling, no gravity: its first n bottom hits, times and speeds after. */
static void vertical(dm_wall bottom, int n, double *times, double *speeds) {
  check_setup u;
  check_setup_gas(&u, 1, 0.01, 0);
  u.c.width = 4;
  u.c.height = 10;
  u.c.walls[DM_BOTTOM] = bottom;
  dm_sim *s = check_make(&u);
  if (!s) return;
  check_put(s, 0, 2, 5, 0, -1.3);
  check_restart(s);
  dm_status st = DM_OK;
  int k = 0;
  for (long ev = 0; k < n && ev < 100000 && st == DM_OK; ev++)
    if (one_event(s, &st)) {
      double x, y, vx, vy;
      int sp;
      dm_particle(s, 0, &x, &y, &vx, &vy, &sp);
      times[k] = dm_time(s);
      speeds[k++] = vy;
    }
  CHECK(k == n, "vertical bounces: %d of %d", k, n);
  dm_free(s);
}

static void sawtooth_limit(void) {
  enum { n = 40 };
  const double v0 = 0.25;
  double t0[n], s0[n], t[n], sp[n];
  vertical((dm_wall){.kind = DM_WALL_SAWTOOTH, .v0 = v0}, n, t0, s0);
  for (int a = 0; a < 3; a++) {
    double A = 0.04 / (1 << a), f = v0 / (2 * A);      /* 2 A f = v0 */
    vertical(plate(A, f, 0, 1, DM_WAVE_SAWTOOTH), n, t, sp);
    /* Met at a height Y in [0, 2 A) instead of 0, a hit comes Y / w_in
       sooner and the disk is back at 0 Y / w_out sooner: the offsets add
       up to at most the sum of 2 A (1 / w_in + 1 / w_out). */
    double worst_v = 0, worst_t = 0, bound = 0, w_in = 1.3;
    for (int k = 0; k < n; k++) {
      bound += 2 * A * (1 / w_in + 1 / s0[k]);
      w_in = s0[k];
      worst_v = fmax(worst_v, fabs(sp[k] - s0[k]) / fabs(s0[k]));
      worst_t = fmax(worst_t, fabs(t[k] - t0[k]) / bound);
    }
    printf("saw-tooth plate A = %.3g, f = %.3g: speeds as the paper's wall's to %.2g, hit "
           "times within %.3g of the O(A) bound (%.3g at the last hit)\n", A, f, worst_v, worst_t,
           bound);
    CHECK(worst_v < 1e-12, "A = %g: the paper's velocities (%.3g)", A, worst_v);
    CHECK(worst_t <= 1 && worst_t > 0, "A = %g: hit times off by %.3g of their bound", A, worst_t);
  }
}

/* ** 4. Checkpoints and chunks ******************************************** */

/* The paper's mixture on a sine floor under gravity, or between two sine
   plates with drag. */
static dm_sim *vibrated_gas(int drag) {
  check_setup u;
  check_setup_paper(&u, 60, 4, 0.9, 5);
  u.c.gravity = drag ? 0 : 0.2;
  u.c.drag = drag ? 0.004 : 0;
  u.c.walls[DM_BOTTOM] = plate(0.3, 0.4, 0.5, 0.95, DM_WAVE_SINE);
  u.c.walls[DM_TOP] = drag ? plate(0.2, 0.9, 2, 1, DM_WAVE_SINE) : (dm_wall){.kind = DM_WALL_ELASTIC};
  u.sep[0].y_from = 0.5 * u.c.height;
  return check_make(&u);
}

static void restarts(int drag) {
  dm_sim *a = vibrated_gas(drag), *b = vibrated_gas(drag);
  if (!a || !b) return;
  CHECK(check_run_collisions(a, 30000) == DM_OK, "straight run");
  CHECK(check_run_collisions(b, 11111) == DM_OK, "first part");
  dm_sim *c = check_reload(b, "plate-test");
  if (c) {
    for (int k = 0; k < 7; k++) CHECK(check_run_collisions(c, 18889 / 7 + (k < 18889 % 7)) == DM_OK, "chunk");
    CHECK(dm_totals_get(c)->collisions == dm_totals_get(a)->collisions, "same collisions");
    CHECK(check_same_particles(a, c) && check_same_totals(a, c),
          "a vibrated run (drag %d) saved, loaded and run in chunks is the same run, bit for bit", drag);
    dm_wall w = dm_wall_get(c, DM_BOTTOM);
    CHECK(w.kind == DM_WALL_VIBRATING && w.amplitude == 0.3 && w.frequency == 0.4 &&
          w.phase == 0.5 && w.loss == 1 - 0.95, "the plate read back");
    dm_free(c);
  }
  dm_free(a);
  dm_free(b);
}

/* ** 5. Bad plates ********************************************************* */

static void refused(void) {
  check_setup u;
  check_setup_paper(&u, 20, 2, 0.9, 1);
  dm_wall w[DM_NSIDES];
  for (int k = 0; k < DM_NSIDES; k++) w[k] = u.c.walls[k];
  char err[DM_ERR_MAX];
  u.c.walls[DM_LEFT] = plate(0.1, 1, 0, 1, DM_WAVE_SINE);
  dm_sim *s = dm_new(&u.c, err, sizeof err);
  CHECK(!s && strstr(err, "only the bottom and the top"), "a vibrating side: %s", s ? "made" : err);
  dm_free(s);
  u.c.walls[DM_LEFT] = w[DM_LEFT];
  u.sep[0].y_from = 0.3;                        /* a tip within the sweep */
  u.c.walls[DM_BOTTOM] = plate(0.5, 1, 0, 1, DM_WAVE_SINE);
  s = dm_new(&u.c, err, sizeof err);
  CHECK(!s && strstr(err, "lower end"), "a tip in the sweep: %s", s ? "made" : err);
  dm_free(s);
  u.sep[0].y_from = 0.5 * u.c.height;
  u.c.walls[DM_BOTTOM] = plate(0.5 * u.c.height, 1, 0, 1, DM_WAVE_SINE);
  s = dm_new(&u.c, err, sizeof err);
  CHECK(!s && strstr(err, "sweep"), "a sweep that fills the box: %s", s ? "made" : err);
  dm_free(s);
  u.c.walls[DM_BOTTOM] = plate(0, 1, 0, 1, DM_WAVE_SINE);
  s = dm_new(&u.c, err, sizeof err);
  CHECK(!s && strstr(err, "amplitude"), "amplitude 0: %s", s ? "made" : err);
  dm_free(s);
  u.c.walls[DM_BOTTOM] = plate(0.1, 1, 0, 1.5, DM_WAVE_SINE);
  s = dm_new(&u.c, err, sizeof err);
  CHECK(!s && strstr(err, "restitution"), "e = 1.5: %s", s ? "made" : err);
  dm_free(s);
  /* A disk under where the plate would be. */
  u.c.walls[DM_BOTTOM] = w[DM_BOTTOM];
  s = dm_new(&u.c, err, sizeof err);
  CHECK(s != NULL, "the paper's box: %s", err);
  if (!s) return;
  check_put(s, 0, 0.25 * u.c.width, 0.6, 0, 0);
  check_restart(s);
  dm_wall nw[DM_NSIDES];
  for (int k = 0; k < DM_NSIDES; k++) nw[k] = dm_wall_get(s, k);
  nw[DM_BOTTOM] = plate(0.2, 1, DM_PI / 2, 1, DM_WAVE_SINE);   /* its surface now at 0.4 */
  CHECK(dm_set_walls(s, nw) == DM_EBLOCKED, "a disk under the plate: %s", dm_error(s));
  nw[DM_BOTTOM] = plate(0.2, 1, -DM_PI / 2, 1, DM_WAVE_SINE);  /* now at 0: the disk is clear */
  CHECK(dm_set_walls(s, nw) == DM_OK, "a disk above the plate: %s", dm_error(s));
  CHECK(check_run_collisions(s, 2000) == DM_OK && dm_overlaps(s) == 0, "and it runs");
  dm_free(s);
}

int main(void) {
  bouncing_ball();
  sawtooth_limit();
  restarts(0);
  restarts(1);
  refused();
  below_the_plate();
  return check_done();
}
