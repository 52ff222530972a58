/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** sim.c — making, changing and freeing a simulation.
**
** Every change between runs follows the same pattern: bring the particles
** to the current time, check the change against the state, apply it, and
** predict every event anew.  A change that fails leaves the simulation as
** it was.
*/
#include <gsl/gsl_randist.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "budget.h"
#include "bounds.h"

dm_status sim_fail(dm_sim *s, dm_status st, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(s->err, sizeof s->err, fmt, ap);
  va_end(ap);
  return st;
}

#ifndef DEMON_VERSION
#error "DEMON_VERSION is defined by the build from CMakeLists.txt's project()"
#endif

const char *dm_version(void) { return DEMON_VERSION; }

const char *dm_error(const dm_sim *s) { return s->err; }

const char *dm_status_string(dm_status st) {
  switch (st) {
  case DM_OK: return "ok";
  case DM_EINVAL: return "invalid parameter";
  case DM_ENOMEM: return "out of memory";
  case DM_EPLACE: return "cannot place the particles";
  case DM_EBLOCKED: return "particles are in the way";
  case DM_EINTERRUPTED: return "interrupted";
  case DM_ECOLLAPSE: return "inelastic collapse";
  case DM_EIO: return "input/output error";
  case DM_EFORMAT: return "not a valid demon state";
  }
  return "unknown status";
}

/* ** Species and restitution ********************************************* */

/* The counts; the names and values are checked once installed
   (bounds.c, as the checkpoint reader checks them). */
static dm_status check_species(dm_sim *s, const dm_config *cfg) {
  if (cfg->nspecies < 1 || !cfg->species)
    return sim_fail(s, DM_EINVAL, "species: expected at least one species");
  long total = 0;
  for (int k = 0; k < cfg->nspecies; k++) {
    const dm_species *sp = &cfg->species[k];
    if (sp->count < 0 || sp->count > INT32_MAX / 2)
      return sim_fail(s, DM_EINVAL, "species[%d].count: expected 0 to %d, got %ld", k + 1,
                      INT32_MAX / 2, sp->count);
    total += sp->count;
  }
  if (total > INT32_MAX / 2)
    return sim_fail(s, DM_EINVAL, "species: %ld particles in all is too many", total);
  return DM_OK;
}

/* alpha, the table coll_pair reads for a constant law (and dm_restitution
   gives), and the laws, kept only when one of them is not constant (a sim
   of constant laws holds what it held before there were laws: 1024
   species would add 32 MiB). */
static void install_constants(dm_sim *s, const double *matrix) {
  memcpy(s->alpha, matrix, (size_t)s->nspecies * (size_t)s->nspecies * sizeof *s->alpha);
  util_free(s->law);
  s->law = NULL;
}

static dm_status install_laws(dm_sim *s, const dm_law *laws) {
  size_t n = (size_t)s->nspecies * (size_t)s->nspecies;
  int constant = 1;
  for (size_t k = 0; k < n; k++) constant &= laws[k].kind == DM_LAW_CONSTANT;
  if (!constant && !s->law && !(s->law = util_alloc(n, sizeof *s->law)))
    return sim_fail(s, DM_ENOMEM, "out of memory");
  for (size_t k = 0; k < n; k++) s->alpha[k] = laws[k].alpha;
  if (constant) {
    util_free(s->law);
    s->law = NULL;
  } else {
    memcpy(s->law, laws, n * sizeof *s->law);
  }
  return DM_OK;
}

/* What the species' diameters give: each radius, the largest diameter and
   each pair's squared contact distance (recomputed, never stored in a
   checkpoint). */
void sim_derive_diameters(dm_sim *s) {
  int ns = s->nspecies;
  s->max_diameter = 0;
  for (int k = 0; k < ns; k++) {
    s->half_diameter[k] = 0.5 * s->species[k].diameter;
    s->max_diameter = fmax(s->max_diameter, s->species[k].diameter);
  }
  for (int a = 0; a < ns; a++)
    for (int b = 0; b < ns; b++) {
      double d = s->half_diameter[a] + s->half_diameter[b];
      s->contact2[a * ns + b] = d * d;
    }
}

static dm_status install_species(dm_sim *s, const dm_config *cfg) {
  int ns = cfg->nspecies;
  s->nspecies = ns;
  s->species = util_alloc((size_t)ns, sizeof *s->species);
  s->alpha = util_alloc((size_t)ns * ns, sizeof *s->alpha);
  s->beta = util_alloc((size_t)ns * ns, sizeof *s->beta);
  s->contact2 = util_alloc((size_t)ns * ns, sizeof *s->contact2);
  s->half_diameter = util_alloc((size_t)ns, sizeof *s->half_diameter);
  if (!s->species || !s->alpha || !s->beta || !s->contact2 || !s->half_diameter)
    return sim_fail(s, DM_ENOMEM, "out of memory");
  memcpy(s->species, cfg->species, (size_t)ns * sizeof *s->species);
  dm_status st = DM_OK;
  if (cfg->laws) st = install_laws(s, cfg->laws);
  else install_constants(s, cfg->restitution);
  if (st != DM_OK) return st;
  for (int k = 0; k < ns; k++)
    if (s->species[k].inertia == 0) s->species[k].inertia = 0.5;   /* a uniform disk */
  for (int k = 0; k < ns * ns; k++) s->beta[k] = cfg->roughness ? cfg->roughness[k] : -1;
  sim_roughness_changed(s);
  for (int k = 0; k < ns; k++) s->species[k].count = 0;   /* counted as placed */
  sim_derive_diameters(s);
  return DM_OK;
}

/* ** Shared steps ******************************************************** */

static void reset_particle(dm_sim *s, long i) {
  s->spin[i] = 0;                         /* a new disk does not spin */
  s->b[i].ncoll = 0;
  s->b[i].mark = 0;
  s->b[i].t = s->now;
  s->b[i].t_last = -NEVER;
}

/* After any change of particles or geometry: a fresh grid, every event
   predicted anew, and the rebase period and collapse guard sized to N. */
static dm_status refresh(dm_sim *s) {
  cell_choose(s);
  if (cell_alloc(s) || cell_rebuild(s)) return sim_fail(s, DM_ENOMEM, "out of memory");
  if (gates_rebuild(s, 0)) return sim_fail(s, DM_ENOMEM, "out of memory");
  kin_recompute(s);
  s->rebase_every = 32 * (uint64_t)s->n + 1024;
  guard_size(s);
  if (ev_predict_all(s)) return sim_fail(s, DM_ENOMEM, "out of memory");
  return DM_OK;
}

/* ** Life cycle *********************************************************** */

static dm_status build(dm_sim *s, const dm_config *cfg) {
  dm_status st;
  char why[DM_ERR_MAX];
  if ((st = check_species(s, cfg)) ||
      (st = cfg->laws ? bnd_check_laws(s, cfg->nspecies, cfg->laws)
                      : bnd_check_restitution(s, cfg->nspecies, cfg->restitution)) ||
      (cfg->roughness && (st = bnd_check_roughness(s, cfg->nspecies, cfg->roughness))))
    return st;
  if (bnd_scale(cfg->temperature, 1, why))
    return sim_fail(s, DM_EINVAL, "temperature: %s", why);
  if (!(cfg->cell_size >= 0 && isfinite(cfg->cell_size)))
    return sim_fail(s, DM_EINVAL, "cell_size: expected a finite number >= 0");
  if (bnd_scale(cfg->gravity, 1, why)) return sim_fail(s, DM_EINVAL, "gravity: %s", why);
  if (cfg->gravity > 0 && cfg->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC)
    return sim_fail(s, DM_EINVAL, "gravity needs a floor: bottom and top cannot be periodic");
  s->gravity = cfg->gravity;
  if (bnd_scale(cfg->drag, 1, why)) return sim_fail(s, DM_EINVAL, "drag: %s", why);
  if (cfg->drag > 0 && cfg->gravity > 0) return sim_fail(s, DM_EINVAL, "%s", DRAG_WITH_GRAVITY);
  s->drag = cfg->drag;
  if ((st = install_species(s, cfg))) return st;
  s->width = cfg->width;
  s->height = cfg->height;
  s->cell_size_request = cfg->cell_size;
  if ((st = bnd_check_species_box(s)) || (st = geo_check_walls(s, cfg->walls))) return st;
  memcpy(s->walls, cfg->walls, sizeof s->walls);
  plate_set_phases(s);
  s->cells.periodic_x = s->walls[DM_LEFT].kind == DM_WALL_PERIODIC;
  s->cells.periodic_y = s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC;
  if (cfg->nseparators < 0 || (cfg->nseparators > 0 && !cfg->separators))
    return sim_fail(s, DM_EINVAL, "separators: bad list");
  if ((st = geo_set_separators(s, cfg->nseparators, cfg->separators))) return st;
  if (!(s->rng = sim_rng_new())) return sim_fail(s, DM_ENOMEM, "out of memory");
  gsl_rng_set(s->rng, cfg->seed);

  long n = 0;
  for (int k = 0; k < cfg->nspecies; k++) n += cfg->species[k].count;
  if (cal_init(&s->cal, 0) || body_reserve(s, n > 0 ? n : 1))
    return sim_fail(s, DM_ENOMEM, "out of memory");
  for (int k = 0; k < cfg->nspecies; k++)
    for (long c = 0; c < cfg->species[k].count; c++) {
      memset(&s->b[s->n], 0, sizeof s->b[s->n]);
      s->b[s->n].species = (uint16_t)k;
      s->n++;
    }
  cell_choose(s);
  if (cell_alloc(s)) return sim_fail(s, DM_ENOMEM, "out of memory");   /* empty */
  if ((st = init_place(s, 0, n, -1))) return st;
  init_velocities(s, 0, n, cfg->temperature, 1);
  /* In memory in the order of space (order.c), as every rebase of a large
     system keeps them: the placing filed each in its cell; no partner yet. */
  for (long i = 0; i < n; i++) s->p[i].partner = -1;
  if (order_particles(s)) return sim_fail(s, DM_ENOMEM, "out of memory");
  for (long i = 0; i < n; i++) {
    reset_particle(s, i);
    s->species[s->b[i].species].count++;
  }
  dm_set_collapse_guard(s, DM_GUARD_AUTO, 0);   /* the defaults */
  return refresh(s);
}

dm_sim *dm_new(const dm_config *cfg, char *err, size_t errlen) {
  dm_sim *s = util_alloc(1, sizeof *s);
  if (!s) {
    if (errlen) snprintf(err, errlen, "out of memory");
    return NULL;
  }
  dm_status st = build(s, cfg);
  if (st != DM_OK) {
    if (errlen) snprintf(err, errlen, "%s", s->err);
    dm_free(s);
    return NULL;
  }
  return s;
}

/* The generator is GSL's own allocation: its bytes (the handle and the
   Mersenne twister's state) are taken from the budget around it, as
   util_alloc would. */
static size_t rng_bytes(void) { return sizeof(gsl_rng) + gsl_rng_mt19937->size; }

gsl_rng *sim_rng_new(void) {
  if (!util_budget_take(rng_bytes())) return NULL;
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  if (!r) util_budget_give(rng_bytes());
  return r;
}

void sim_rng_free(gsl_rng *r) {
  if (!r) return;
  gsl_rng_free(r);
  util_budget_give(rng_bytes());
}

void dm_free(dm_sim *s) {
  if (!s) return;
  util_free(s->species);
  util_free(s->alpha);
  util_free(s->beta);
  util_free(s->law);
  util_free(s->contact2);
  util_free(s->half_diameter);
  body_release(s);
  util_free(s->sep);
  cal_free(&s->cal);
  cell_free(&s->cells);
  gates_free(s);
  sim_rng_free(s->rng);
  util_free(s);
}

/* ** Changes between runs ************************************************ */

dm_status dm_add(dm_sim *s, int species, long count, int compartment, double T) {
  if (species < 0 || species >= s->nspecies)
    return sim_fail(s, DM_EINVAL, "add: no species number %d", species + 1);
  if (compartment < -1 || compartment >= dm_ncompartments(s))
    return sim_fail(s, DM_EINVAL, "add: no compartment %d (there are %d)", compartment + 1,
                    dm_ncompartments(s));
  if (count < 0 || count > INT32_MAX / 2 - s->n)
    return sim_fail(s, DM_EINVAL, "add: count must be between 0 and %ld", INT32_MAX / 2 - s->n);
  char why[DM_ERR_MAX];
  if (T >= 0 && bnd_scale(T, 1, why)) return sim_fail(s, DM_EINVAL, "add: temperature: %s", why);
  if (!isfinite(T)) return sim_fail(s, DM_EINVAL, "add: temperature must be finite");
  if (count == 0) return DM_OK;
  if (body_reserve(s, s->n + count)) return sim_fail(s, DM_ENOMEM, "out of memory");
  if (T < 0) {
    double Tx, Ty;
    if (!dm_temperature(s, species, -1, &T, &Tx, &Ty) || T <= 0)
      if (!dm_temperature(s, -1, -1, &T, &Tx, &Ty) || T <= 0) T = 1;
  }
  ev_sync_all(s);
  long first = s->n;
  for (long i = first; i < first + count; i++) {
    memset(&s->b[i], 0, sizeof s->b[i]);
    s->b[i].species = (uint16_t)species;
  }
  dm_status st = init_place(s, first, count, compartment);
  if (st != DM_OK) return st;               /* the plans still hold */
  s->n += count;
  init_velocities(s, first, count, T, 0);
  for (long i = first; i < s->n; i++) reset_particle(s, i);
  s->species[species].count += count;
  return refresh(s);
}

dm_status dm_remove(dm_sim *s, int species, int compartment, long count, long *removed) {
  *removed = 0;
  if (species < -1 || species >= s->nspecies)
    return sim_fail(s, DM_EINVAL, "remove: no species number %d", species + 1);
  if (compartment < -1 || compartment >= dm_ncompartments(s))
    return sim_fail(s, DM_EINVAL, "remove: no compartment %d (there are %d)", compartment + 1,
                    dm_ncompartments(s));
  ev_sync_all(s);
  long *match = util_alloc((size_t)(s->n > 0 ? s->n : 1), sizeof *match);
  if (!match) return sim_fail(s, DM_ENOMEM, "out of memory");
  long nm = 0;
  for (long i = 0; i < s->n; i++)
    if ((species < 0 || s->b[i].species == species) &&
        (compartment < 0 || s->p[i].comp == compartment))
      match[nm++] = i;
  long take = count < 0 || count > nm ? nm : count;
  /* Choose `take` of the matches at random: a partial Fisher-Yates. */
  for (long k = 0; k < take; k++) {
    long pick = k + (long)gsl_rng_uniform_int(s->rng, (unsigned long)(nm - k));
    long t = match[k];
    match[k] = match[pick];
    match[pick] = t;
  }
  for (long k = 0; k < take; k++) s->b[match[k]].mark = 1;
  util_free(match);
  long w = 0;
  for (long i = 0; i < s->n; i++) {
    if (s->b[i].mark) {
      s->species[s->b[i].species].count--;
      continue;
    }
    s->spin[w] = s->spin[i];
    s->b[w++] = s->b[i];
  }
  s->n = w;
  *removed = take;
  return refresh(s);
}

dm_status dm_set_restitution(dm_sim *s, const double *matrix) {
  dm_status st = bnd_check_restitution(s, s->nspecies, matrix);
  if (st != DM_OK) return st;
  install_constants(s, matrix);
  return DM_OK;
}

/* Whether any pair is rough: smooth runs skip the tangential rule. */
void sim_roughness_changed(dm_sim *s) {
  s->rough = 0;
  for (int k = 0; k < s->nspecies * s->nspecies; k++) s->rough |= s->beta[k] > -1;
}

dm_status dm_set_roughness(dm_sim *s, const double *matrix) {
  dm_status st = bnd_check_roughness(s, s->nspecies, matrix);
  if (st != DM_OK) return st;
  memcpy(s->beta, matrix, (size_t)s->nspecies * s->nspecies * sizeof *s->beta);
  sim_roughness_changed(s);
  return DM_OK;
}

dm_status dm_set_restitution_laws(dm_sim *s, const dm_law *laws) {
  dm_status st = bnd_check_laws(s, s->nspecies, laws);
  if (st != DM_OK) return st;
  return install_laws(s, laws);
}

dm_status dm_set_walls(dm_sim *s, const dm_wall walls[DM_NSIDES]) {
  ev_sync_all(s);
  dm_status st = geo_check_walls(s, walls);
  if (st != DM_OK) return st;
  if (s->gravity > 0 && walls[DM_BOTTOM].kind == DM_WALL_PERIODIC)
    return sim_fail(s, DM_EINVAL, "gravity needs a floor: bottom and top cannot be periodic");
  memcpy(s->walls, walls, sizeof s->walls);
  plate_set_phases(s);
  return refresh(s);
}

dm_status dm_set_separators(dm_sim *s, int n, const dm_separator *seps) {
  if (n < 0 || (n > 0 && !seps)) return sim_fail(s, DM_EINVAL, "separators: bad list");
  ev_sync_all(s);
  dm_status st = geo_set_separators(s, n, seps);
  if (st != DM_OK) return st;
  return refresh(s);
}

dm_status dm_set_tc(dm_sim *s, double tc) {
  if (!(tc >= 0 && isfinite(tc)))
    return sim_fail(s, DM_EINVAL, "tc: expected a finite number >= 0, got %g", tc);
  s->tc = tc;
  return DM_OK;
}

dm_status dm_set_gravity(dm_sim *s, double g) {
  char why[DM_ERR_MAX];
  if (bnd_scale(g, 1, why)) return sim_fail(s, DM_EINVAL, "gravity: %s", why);
  if (g > 0 && s->drag > 0) return sim_fail(s, DM_EINVAL, "%s", DRAG_WITH_GRAVITY);
  if (g > 0 && s->walls[DM_BOTTOM].kind == DM_WALL_PERIODIC)
    return sim_fail(s, DM_EINVAL, "gravity needs a floor: bottom and top cannot be periodic");
  ev_sync_all(s);
  shares_recompute(s);                /* the shares integrated under the old g */
  s->gravity = g;
  return refresh(s);
}

double dm_gravity(const dm_sim *s) { return s->gravity; }

/* A new drag changes the flight variable itself (sim.h): local time 0 is
   moved to the present, where the lines' velocities are the true ones
   whatever the drag, and every event is predicted anew. */
dm_status dm_set_drag(dm_sim *s, double gamma) {
  char why[DM_ERR_MAX];
  if (bnd_scale(gamma, 1, why)) return sim_fail(s, DM_EINVAL, "drag: %s", why);
  if (gamma > 0 && s->gravity > 0) return sim_fail(s, DM_EINVAL, "%s", DRAG_WITH_GRAVITY);
  ev_restart_clock(s);
  s->drag = gamma;
  shares_recompute(s);
  return refresh(s);
}

double dm_drag(const dm_sim *s) { return s->drag; }

dm_status dm_scale_velocities(dm_sim *s, double factor) {
  if (!(factor > 0 && isfinite(factor)))
    return sim_fail(s, DM_EINVAL, "scale: expected a finite factor > 0, got %g", factor);
  /* No disk may carry more than a run could give it (demon.h). */
  double most = 0, f = drag_velocity_factor(s);   /* the true velocities */
  for (long i = 0; i < s->n; i++)
    most = fmax(most, body_mass(s, i) * (s->b[i].vx * s->b[i].vx + s->b[i].vy * s->b[i].vy));
  most *= f * f;
  if (most * factor * factor > DM_ENERGY_CARRY)
    return sim_fail(s, DM_EINVAL, "scale: a factor of %g gives a disk m v^2 = %g, above the "
                    "limit %g", factor, most * factor * factor, DM_ENERGY_CARRY);
  ev_sync_all(s);
  for (long i = 0; i < s->n; i++) {
    s->b[i].vx *= factor;
    s->b[i].vy *= factor;
    s->b[i].ncoll++;
  }
  return refresh(s);
}

/* Rotate every velocity by its own small angle, angle x a standard
   Gaussian drawn from a generator of its own seeded with seed: the
   speeds, and so every disk's energy, are unchanged to round-off.  The
   sim's own generator is not touched (a thermal wall draws from it as
   before), so that two copies perturbed with different seeds differ by
   the rotations alone; the saw-tooth walls being deterministic, these
   are what makes copies of one state diverge (docs/model.md). */
dm_status dm_perturb(dm_sim *s, unsigned long seed, double angle) {
  if (!(angle >= 0 && isfinite(angle)))
    return sim_fail(s, DM_EINVAL, "perturb: angle: expected a finite number >= 0, got %g", angle);
  gsl_rng *r = sim_rng_new();
  if (!r) return sim_fail(s, DM_ENOMEM, "out of memory (for the generator of the perturbation)");
  gsl_rng_set(r, seed);
  ev_sync_all(s);
  for (long i = 0; i < s->n; i++) {
    double a = angle * gsl_ran_ugaussian(r), c = cos(a), sn = sin(a);
    body *b = &s->b[i];
    double vx = b->vx, vy = b->vy;
    b->vx = c * vx - sn * vy;
    b->vy = sn * vx + c * vy;
    b->ncoll++;
  }
  sim_rng_free(r);
  kin_recompute(s);
  if (ev_predict_all(s)) return sim_fail(s, DM_ENOMEM, "out of memory");
  return DM_OK;
}

/* ** Plain accessors ***************************************************** */

long dm_count(const dm_sim *s) { return s->n; }
void dm_box(const dm_sim *s, double *w, double *h) { *w = s->width; *h = s->height; }
const dm_totals *dm_totals_get(const dm_sim *s) { return &s->tot; }
double dm_time(const dm_sim *s) { return s->base + s->clock; }
int dm_nspecies(const dm_sim *s) { return s->nspecies; }
const dm_species *dm_species_get(const dm_sim *s, int k) { return &s->species[k]; }
double dm_restitution(const dm_sim *s, int a, int b) { return s->alpha[a * s->nspecies + b]; }
double dm_roughness(const dm_sim *s, int a, int b) { return s->beta[a * s->nspecies + b]; }
double dm_inertia(const dm_sim *s, int species) { return s->species[species].inertia; }
dm_law dm_restitution_law(const dm_sim *s, int a, int b) {
  int k = a * s->nspecies + b;
  return s->law ? s->law[k] : (dm_law){DM_LAW_CONSTANT, s->alpha[k], 0, 0};
}
dm_wall dm_wall_get(const dm_sim *s, int side) { return s->walls[side]; }
int dm_nseparators(const dm_sim *s) { return s->nsep; }
double dm_tc(const dm_sim *s) { return s->tc; }
double dm_cell_size(const dm_sim *s) { return fmax(s->cells.wx, s->cells.wy); }

dm_separator dm_separator_get(const dm_sim *s, int k) {
  dm_separator d = {s->sep[k].x, s->sep[k].y_from, s->sep[k].y_to};
  return d;
}

void dm_separator_stats(const dm_sim *s, int k, uint64_t faces[2], uint64_t tips[2],
                        double impulse[2]) {
  const separator *sp = &s->sep[k];
  for (int a = 0; a < 2; a++) {
    faces[a] = sp->hits_face[a];
    tips[a] = sp->hits_tip[a];
    impulse[a] = sp->impulse[a];
  }
}

int dm_species_find(const dm_sim *s, const char *name) {
  for (int k = 0; k < s->nspecies; k++)
    if (!strcmp(s->species[k].name, name)) return k;
  return -1;
}

/* Memory held per particle: its records (the plan holds its calendar
   entry) and its share of the cell grid and of the calendar's buckets. */
size_t dm_bytes_per_particle(const dm_sim *s) {
  size_t per = sizeof(body) + sizeof(plan);
  size_t grid = cell_bytes(&s->cells) + (size_t)s->cal.nbucket * sizeof(int32_t);
  if (s->flux_on)                            /* the flux tallies */
    grid += (size_t)dm_ncompartments(s) * (1 + (size_t)s->nspecies) * (size_t)(s->flux_nmax + 1) *
            sizeof(double);
  return s->n ? per * (size_t)s->cap / (size_t)s->n + grid / (size_t)s->n : per;
}


