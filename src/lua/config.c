/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** config.c — demon.new: from a Lua table to a dm_config and a new sim.
**
** Also the parts of a configuration that sim:set changes later
** (restitution, walls, separators), so that both read them the same way.
** The shapes are checked here, before the engine sees them; the values
** are the engine's (src/engine/bounds.c: the restitution in [0, 1] and
** symmetric, the scales; geometry.c: separators against the box and the
** particles), whose messages name the key as these do (internal.h).
*/
#include <limits.h>
#include <math.h>
#include <string.h>
#include "internal.h"

const char *const dl_side_names[DM_NSIDES] = {"left", "right", "bottom", "top"};

/* A scratch array that the garbage collector frees, even on error. */
static void *scratch(lua_State *L, size_t n, size_t size) {
  return lua_newuserdatauv(L, n ? n * size : 1, 0);
}

/* ** Species ************************************************************ */

static const char *const species_keys[] = {"name", "mass", "diameter", "count", "inertia", NULL};

/* The name of species i (a table at t), checked against those before it. */
static void read_name(lua_State *L, int t, const dl_place *p, dm_species *sp, int i) {
  dl_place q = dl_key(p, "name");
  size_t len = 0;
  if (dl_field(L, t, "name") != LUA_TSTRING) dl_expected(L, &q, -1, "a name (a string)");
  const char *name = lua_tolstring(L, -1, &len);
  if (len == 0 || len >= DM_NAME_MAX || strlen(name) != len)
    dl_error(L, &q, "expected a name of 1 to %d bytes without zeros, got '%s'",
             DM_NAME_MAX - 1, name);
  if (strcmp(name, "total") == 0)
    dl_error(L, &q, "'total' is reserved (sim:counts() uses it for the sum)");
  for (int k = 0; k < i; k++)
    if (strcmp(sp[k].name, name) == 0)
      dl_error(L, &q, "'%s' is already the name of species[%d]", name, k + 1);
  memcpy(sp[i].name, name, len + 1);
  lua_pop(L, 1);
}

static void read_one_species(lua_State *L, int t, const dl_place *p, dm_species *sp, int i) {
  dl_checktable(L, t, p, "a species table like { name = 'a', mass = 1, diameter = 1, count = 100 }");
  dl_checkkeys(L, t, p, species_keys);
  read_name(L, t, p, sp, i);
  sp[i].mass = dl_optnumber(L, t, "mass", p, DL_POSITIVE, 1);
  sp[i].diameter = dl_optnumber(L, t, "diameter", p, DL_POSITIVE, 1);
  sp[i].count = (long)dl_optinteger(L, t, "count", p, 0, LONG_MAX, 0);
  sp[i].inertia = dl_optnumber(L, t, "inertia", p, DL_POSITIVE, 0.5);   /* (0, 1]: the engine */
}

/* The list cfg.species; pushes its array. */
static dm_species *read_species(lua_State *L, int cfg, const dl_place *p, int *n) {
  dl_place q = dl_key(p, "species");
  if (dl_field(L, cfg, "species") == LUA_TNIL)
    dl_error(L, p, "species is missing (a list like { { name = 'a', count = 100 } })");
  int list = lua_gettop(L);
  lua_Integer len = dl_checklist(L, list, &q, "a list of species tables");
  if (len == 0) dl_error(L, &q, "expected at least one species, got an empty list");
  if (len > 65535) dl_error(L, &q, "expected at most 65535 species, got %I", len);
  dm_species *sp = scratch(L, (size_t)len, sizeof *sp);
  for (int i = 0; i < len; i++) {
    dl_place item = dl_item(&q, i + 1);
    lua_rawgeti(L, list, i + 1);
    read_one_species(L, lua_gettop(L), &item, sp, i);
    lua_pop(L, 1);
  }
  lua_remove(L, list);
  *n = (int)len;
  return sp;
}

/* ** The box ************************************************************ */

static int has(lua_State *L, int t, const char *key) {
  int present = dl_field(L, t, key) != LUA_TNIL;
  lua_pop(L, 1);
  return present;
}

/* The box from the mean packing fraction and the aspect ratio (the
   engine's dm_box_from_packing), or from width and height given directly. */
static void read_box(lua_State *L, int t, const dl_place *p, dm_config *cfg) {
  int packing = has(L, t, "packing"), aspect = has(L, t, "aspect");
  int w = has(L, t, "width"), h = has(L, t, "height");
  if (packing && (w || h))
    dl_error(L, p, "give either packing (and aspect) or width and height, not both");
  if (packing) {
    double eta = dl_optnumber(L, t, "packing", p, ((dl_range){0, 0.9, 1, 1}), 0);
    double ratio = dl_optnumber(L, t, "aspect", p, DL_POSITIVE, 1);
    char err[DM_ERR_MAX];
    if (dm_box_from_packing(cfg, eta, ratio, err, sizeof err) != DM_OK) dl_error(L, p, "%s", err);
    return;
  }
  if (aspect) dl_error(L, p, "aspect goes with packing (with width and height, the box is given)");
  if (!w && !h) dl_error(L, p, "the box is missing: give packing (and aspect), or width and height");
  if (!w || !h) dl_error(L, p, "width and height go together (got only %s)", w ? "width" : "height");
  cfg->width = dl_optnumber(L, t, "width", p, DL_POSITIVE, 0);
  cfg->height = dl_optnumber(L, t, "height", p, DL_POSITIVE, 0);
}

/* ** Restitution ********************************************************
** A number (the constant law), a law table, or a symmetric matrix whose
** entries are either (docs/lua-api.md, restitution).  The shapes are read
** here; the values are the engine's to judge (bounds.c, bnd_check_laws). */

static const char *const law_keys[] = {"threshold", "alpha", "viscoelastic", NULL};
#define LAW_SHAPES "{ threshold = v_c, alpha = a } or { viscoelastic = beta }"

/* Is the table at idx a law (keys) rather than a matrix (a list of rows)? */
static int is_law_table(lua_State *L, int idx) {
  int list = lua_rawgeti(L, idx, 1) != LUA_TNIL;
  lua_pop(L, 1);
  return !list;
}

static void read_law_table(lua_State *L, int t, const dl_place *p, dm_law *law) {
  dl_checkkeys(L, t, p, law_keys);
  int threshold = has(L, t, "threshold"), alpha = has(L, t, "alpha"), visco = has(L, t, "viscoelastic");
  if (visco && (threshold || alpha))
    dl_error(L, p, "viscoelastic goes alone: expected a law " LAW_SHAPES);
  if (visco) {
    *law = (dm_law){DM_LAW_VISCOELASTIC, 1, 0, dl_optnumber(L, t, "viscoelastic", p, DL_FINITE, 0)};
    return;
  }
  if (!threshold || !alpha)
    dl_error(L, p, "%s: expected a law " LAW_SHAPES,
             threshold ? "a threshold law needs alpha too" : alpha ? "alpha goes with threshold (a "
             "number alone is the constant law)" : "an empty law");
  *law = (dm_law){DM_LAW_THRESHOLD, dl_optnumber(L, t, "alpha", p, DL_FINITE, 0),
                  dl_optnumber(L, t, "threshold", p, DL_FINITE, 0), 0};
}

/* One law: a number or a law table. */
static void read_law(lua_State *L, int idx, const dl_place *p, dm_law *law) {
  if (lua_type(L, idx) == LUA_TNUMBER) {
    *law = (dm_law){DM_LAW_CONSTANT, dl_number(L, idx, p, DL_FINITE), 0, 0};
    return;
  }
  if (lua_type(L, idx) != LUA_TTABLE)
    dl_expected(L, p, idx, "a number in [0, 1] or a law " LAW_SHAPES);
  read_law_table(L, idx, p, law);
}

static void read_row(lua_State *L, int row, const dl_place *p, int n, dm_law *out) {
  lua_Integer len = dl_checklist(L, row, p, "a row of the restitution matrix (a list of numbers or laws)");
  if (len != n) dl_error(L, p, "expected %d numbers or laws (one per species), got %I", n, len);
  for (int b = 0; b < n; b++) {
    dl_place q = dl_item(p, b + 1);
    lua_rawgeti(L, row, b + 1);
    read_law(L, lua_gettop(L), &q, &out[b]);    /* the engine checks the values */
    lua_pop(L, 1);
  }
}

void dl_restitution(lua_State *L, int idx, const dl_place *p, int n, dm_law *laws) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) == LUA_TNUMBER || (lua_type(L, idx) == LUA_TTABLE && is_law_table(L, idx))) {
    dm_law law;
    read_law(L, idx, p, &law);
    for (int i = 0; i < n * n; i++) laws[i] = law;
    return;
  }
  if (lua_type(L, idx) != LUA_TTABLE) {
    const char *what = lua_pushfstring(L, "a number in [0, 1], a law " LAW_SHAPES
                                       " or a symmetric %dx%d matrix of them", n, n);
    dl_expected(L, p, idx, what);
  }
  lua_Integer rows = dl_checklist(L, idx, p, "a symmetric matrix (a list of rows)");
  if (rows != n) dl_error(L, p, "expected %d rows (one per species), got %I", n, rows);
  for (int a = 0; a < n; a++) {
    dl_place q = dl_item(p, a + 1);
    lua_rawgeti(L, idx, a + 1);
    read_row(L, lua_gettop(L), &q, n, laws + a * n);
    lua_pop(L, 1);
  }
}

/* ** Roughness: a number for every pair, or a symmetric matrix ********** */

/* Row a of the matrix at idx into out; the engine checks the range. */
static void number_row(lua_State *L, int idx, int a, const dl_place *p, int n, double *out) {
  dl_place q = dl_item(p, a + 1);
  lua_rawgeti(L, idx, a + 1);
  int row = lua_gettop(L);
  if (dl_checklist(L, row, &q, "a row of the roughness matrix (a list of numbers)") != n)
    dl_error(L, &q, "expected %d numbers (one per species)", n);
  for (int b = 0; b < n; b++) {
    dl_place r = dl_item(&q, b + 1);
    lua_rawgeti(L, row, b + 1);
    out[b] = dl_number(L, -1, &r, DL_FINITE);
    lua_pop(L, 1);
  }
  lua_pop(L, 1);
}

void dl_roughness(lua_State *L, int idx, const dl_place *p, int n, double *matrix) {
  idx = lua_absindex(L, idx);
  if (lua_type(L, idx) == LUA_TNUMBER) {
    double beta = dl_number(L, idx, p, DL_FINITE);
    for (int i = 0; i < n * n; i++) matrix[i] = beta;
    return;
  }
  if (lua_type(L, idx) != LUA_TTABLE) {
    const char *what = lua_pushfstring(L, "a number in [-1, 1] or a symmetric %dx%d matrix", n, n);
    dl_expected(L, p, idx, what);
  }
  if (dl_checklist(L, idx, p, "a symmetric matrix (a list of rows)") != n)
    dl_error(L, p, "expected %d rows (one per species)", n);
  for (int a = 0; a < n; a++) number_row(L, idx, a, p, n, matrix + a * n);
}

/* ** Walls ************************************************************** */

static const char *const side_keys[] = {"left", "right", "bottom", "top", NULL};
static const char *const moving_keys[] = {"sawtooth", "thermal", "roughness", "vibrating", NULL};
static const char *const vibrating_keys[] = {"amplitude", "frequency", "phase", "restitution",
                                             "waveform", NULL};

/* { vibrating = { amplitude = A, frequency = f [, phase = phi]
   [, restitution = e] [, waveform = "sine" | "sawtooth"] } } */
static dm_wall read_vibrating(lua_State *L, int idx, const dl_place *p) {
  dm_wall w = {.kind = DM_WALL_VIBRATING};
  dl_checktable(L, idx, p, "a table like { amplitude = 0.5, frequency = 2 }");
  dl_checkkeys(L, idx, p, vibrating_keys);
  static const char *const needed[] = {"amplitude", "frequency"};
  for (int k = 0; k < 2; k++) {
    if (dl_field(L, idx, needed[k]) == LUA_TNIL)
      dl_error(L, p, "%s is missing (the plate's %s)", needed[k],
               k == 0 ? "amplitude A: its surface sweeps [0, 2 A]" : "frequency f, in cycles per unit time");
    lua_pop(L, 1);
  }
  w.amplitude = dl_optnumber(L, idx, "amplitude", p, DL_POSITIVE, 0);
  w.frequency = dl_optnumber(L, idx, "frequency", p, DL_POSITIVE, 0);
  w.phase = dl_optnumber(L, idx, "phase", p, DL_FINITE, 0);
  w.loss = 1 - dl_optnumber(L, idx, "restitution", p, DL_UNIT, 1);
  if (dl_field(L, idx, "waveform") != LUA_TNIL) {
    dl_place q = dl_key(p, "waveform");
    const char *form = dl_string(L, -1, &q, "\"sine\" or \"sawtooth\"", NULL);
    if (strcmp(form, "sawtooth") == 0) w.waveform = DM_WAVE_SAWTOOTH;
    else if (strcmp(form, "sine") != 0) dl_expected(L, &q, -1, "\"sine\" or \"sawtooth\"");
  }
  lua_pop(L, 1);
  return w;
}

/* { sawtooth = v0 }, { thermal = T } or { vibrating = { ... } }: one of them. */
static dm_wall read_moving(lua_State *L, int idx, const dl_place *p) {
  dm_wall w = {.kind = DM_WALL_SAWTOOTH};
  dl_checkkeys(L, idx, p, moving_keys);
  if (has(L, idx, "vibrating")) {
    if (has(L, idx, "sawtooth") || has(L, idx, "thermal") || has(L, idx, "roughness"))
      dl_error(L, p, "a vibrating plate is given alone: { vibrating = { amplitude = A, frequency = f } }");
    dl_place q = dl_key(p, "vibrating");
    dl_field(L, idx, "vibrating");
    w = read_vibrating(L, lua_absindex(L, -1), &q);
    lua_pop(L, 1);
    return w;
  }
  int sawtooth = has(L, idx, "sawtooth"), thermal = has(L, idx, "thermal");
  if (sawtooth && thermal)
    dl_error(L, p, "give either sawtooth = v0 or thermal = T, not both");
  if (!sawtooth && !thermal)
    dl_error(L, p, "expected { sawtooth = v0 }, { thermal = T } or "
                   "{ vibrating = { amplitude = A, frequency = f } }, got an empty table");
  const char *key = thermal ? "thermal" : "sawtooth";
  dl_place q = dl_key(p, key);
  dl_field(L, idx, key);
  if (thermal) {
    w.kind = DM_WALL_THERMAL;
    w.T = dl_number(L, -1, &q, DL_POSITIVE);
  } else {
    w.v0 = dl_number(L, -1, &q, DL_NONNEG);
  }
  lua_pop(L, 1);
  if (has(L, idx, "roughness")) {          /* a rough side: grip = 1 + beta (the engine checks it) */
    dl_place r = dl_key(p, "roughness");
    if (thermal) dl_error(L, &r, "a thermal side draws new velocities: roughness goes with sawtooth = v0");
    dl_field(L, idx, "roughness");
    w.grip = 1 + dl_number(L, -1, &r, DL_FINITE);
    lua_pop(L, 1);
  }
  return w;
}

static dm_wall read_side(lua_State *L, int idx, const dl_place *p) {
  static const char *const what =
    "\"elastic\", \"periodic\", { sawtooth = v0 }, { thermal = T } or { vibrating = { ... } }";
  dm_wall w = {.kind = DM_WALL_ELASTIC};
  if (lua_type(L, idx) == LUA_TSTRING) {
    const char *kind = lua_tostring(L, idx);
    if (strcmp(kind, "elastic") == 0) return w;
    if (strcmp(kind, "periodic") == 0) {
      w.kind = DM_WALL_PERIODIC;
      return w;
    }
  } else if (lua_type(L, idx) == LUA_TTABLE) {
    return read_moving(L, lua_absindex(L, idx), p);
  }
  dl_expected(L, p, idx, what);
  return w;
}

void dl_walls(lua_State *L, int idx, const dl_place *p, dm_wall walls[DM_NSIDES]) {
  idx = lua_absindex(L, idx);
  dl_checktable(L, idx, p, "a table like { bottom = { sawtooth = 1 }, top = \"elastic\" }");
  dl_checkkeys(L, idx, p, side_keys);
  for (int side = 0; side < DM_NSIDES; side++) {
    if (dl_field(L, idx, dl_side_names[side]) != LUA_TNIL) {
      dl_place q = dl_key(p, dl_side_names[side]);
      walls[side] = read_side(L, -1, &q);
    }
    lua_pop(L, 1);
  }
  for (int side = 0; side < DM_NSIDES; side += 2) {
    int a = walls[side].kind == DM_WALL_PERIODIC, b = walls[side + 1].kind == DM_WALL_PERIODIC;
    if (a != b)
      dl_error(L, p, "%s is periodic, so %s must be too", dl_side_names[a ? side : side + 1],
               dl_side_names[a ? side + 1 : side]);
  }
}

/* ** Separators ********************************************************* */

static const char *const separator_keys[] = {"x", "from", "to", NULL};

/* A separator in fractions of the box, made absolute. */
static dm_separator read_separator(lua_State *L, int t, const dl_place *p, double width,
                                   double height) {
  dl_checktable(L, t, p, "a separator table like { x = 0.5, from = 0, to = 1 }");
  dl_checkkeys(L, t, p, separator_keys);
  if (dl_field(L, t, "x") == LUA_TNIL) dl_error(L, p, "x is missing (a fraction of the width)");
  lua_pop(L, 1);
  double x = dl_optnumber(L, t, "x", p, ((dl_range){0, 1, 1, 1}), 0);
  double from = dl_optnumber(L, t, "from", p, ((dl_range){0, 1, 0, 1}), 0);
  double to = dl_optnumber(L, t, "to", p, ((dl_range){0, 1, 1, 0}), 1);
  if (!(from < to)) dl_error(L, p, "from (%f) must be below to (%f)", from, to);
  return dm_separator_from_fractions(width, height, x, from, to);
}

dm_separator *dl_separators(lua_State *L, int idx, const dl_place *p, double width,
                            double height, int *n) {
  idx = lua_absindex(L, idx);
  lua_Integer len = dl_checklist(L, idx, p, "a list of separators like { { x = 0.5 } }");
  if (len > 100000) dl_error(L, p, "expected at most 100000 separators, got %I", len);
  dm_separator *seps = scratch(L, (size_t)len, sizeof *seps);
  for (int k = 0; k < len; k++) {
    dl_place q = dl_item(p, k + 1);
    lua_rawgeti(L, idx, k + 1);
    seps[k] = read_separator(L, lua_gettop(L), &q, width, height);
    lua_pop(L, 1);
  }
  *n = (int)len;
  return seps;
}

/* ** demon.new ********************************************************** */

static const char *const new_keys[] = {
  "species", "packing", "aspect", "width", "height", "restitution", "walls",
  "separators", "temperature", "seed", "tc", "cell_size", "gravity", "drag", "flux", "roughness",
  NULL};

/* Everything but the species and the box, read into cfg. */
static void read_rest(lua_State *L, int t, const dl_place *p, dm_config *cfg, dm_law *laws) {
  int n = cfg->nspecies;
  if (dl_field(L, t, "restitution") != LUA_TNIL) {
    dl_place q = dl_key(p, "restitution");
    dl_restitution(L, -1, &q, n, laws);
  } else {
    for (int i = 0; i < n * n; i++) laws[i] = (dm_law){DM_LAW_CONSTANT, 1, 0, 0};
  }
  lua_pop(L, 1);
  cfg->laws = laws;
  cfg->roughness = NULL;                     /* smooth */
  if (dl_field(L, t, "roughness") != LUA_TNIL) {
    dl_place q = dl_key(p, "roughness");
    double *beta = scratch(L, (size_t)n * (size_t)n, sizeof *beta);   /* pushed: below the field */
    lua_insert(L, -2);
    dl_roughness(L, -1, &q, n, beta);
    cfg->roughness = beta;
  }
  lua_pop(L, 1);
  for (int side = 0; side < DM_NSIDES; side++) cfg->walls[side] = (dm_wall){.kind = DM_WALL_ELASTIC};
  if (dl_field(L, t, "walls") != LUA_TNIL) {
    dl_place q = dl_key(p, "walls");
    dl_walls(L, -1, &q, cfg->walls);
  }
  lua_pop(L, 1);
  cfg->temperature = dl_optnumber(L, t, "temperature", p, DL_NONNEG, 1);
  cfg->seed = (unsigned long)dl_optinteger(L, t, "seed", p, 0, LUA_MAXINTEGER, 1);
  cfg->cell_size = dl_optnumber(L, t, "cell_size", p, DL_POSITIVE, 0);
  cfg->gravity = dl_optnumber(L, t, "gravity", p, DL_NONNEG, 0);
  cfg->drag = dl_optnumber(L, t, "drag", p, DL_NONNEG, 0);
}

static long total_count(const dm_config *cfg) {
  long n = 0;
  for (int k = 0; k < cfg->nspecies; k++)
    n = cfg->species[k].count > LONG_MAX - n ? LONG_MAX : n + cfg->species[k].count;
  return n;
}

int dl_new(lua_State *L) {
  dl_place p = dl_place_of("demon.new");
  dm_config cfg;
  memset(&cfg, 0, sizeof cfg);
  dl_checktable(L, 1, &p, "a configuration table like { species = { ... }, packing = 0.1 }");
  lua_settop(L, 1);
  dl_checkkeys(L, 1, &p, new_keys);
  cfg.species = read_species(L, 1, &p, &cfg.nspecies);
  read_box(L, 1, &p, &cfg);
  dm_law *laws = scratch(L, (size_t)cfg.nspecies * (size_t)cfg.nspecies, sizeof *laws);
  read_rest(L, 1, &p, &cfg, laws);
  if (dl_field(L, 1, "separators") != LUA_TNIL) {
    dl_place q = dl_key(&p, "separators");
    cfg.separators = dl_separators(L, -1, &q, cfg.width, cfg.height, &cfg.nseparators);
  }
  double tc = dl_optnumber(L, 1, "tc", &p, DL_NONNEG, 0);

  dl_memory_check(L, &p, total_count(&cfg));
  dl_box *box = dl_newbox(L);
  char err[DM_ERR_MAX] = "";
  box->sim = dm_new(&cfg, err, sizeof err);
  if (box->sim == NULL) {
    const char *why = dl_memory_why(L);
    return dl_error(L, &p, "%s", why ? why : err[0] ? err : "the engine refused");
  }
  dl_account(L, box->sim);
  if (dl_field(L, 1, "flux") != LUA_TNIL) {
    dl_place q = dl_key(&p, "flux");
    if (!lua_isboolean(L, -1)) return dl_expected(L, &q, -1, "true or false");
    if (lua_toboolean(L, -1) && dm_flux_enable(box->sim, 1) != DM_OK)
      return dl_engine_error(L, &q, dm_error(box->sim), DM_ENOMEM);
  }
  lua_pop(L, 1);
  if (tc > 0) {
    dm_status st = dm_set_tc(box->sim, tc);
    if (st != DM_OK) {
      dl_place q = dl_key(&p, "tc");
      return dl_engine_error(L, &q, dm_error(box->sim), st);
    }
  }
  return 1;
}
