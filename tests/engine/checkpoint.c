/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** checkpoint.c — a saved and loaded simulation continues bit for bit:
** running A then B equals running A, saving, loading and running B — at
** several points of a run, after adding and removing particles, after a
** change of restitution, after a change of separators, and with thermal
** walls (with and without gravity).  The same run gives the same file,
** byte for byte, whatever the caller's structs held past a species name.
** And a damaged checkpoint is refused with a message, never half loaded,
** as is a forged one (its checksum right) whose separator lies.
*/
#include <math.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>
#include "check.h"
#include "util/hash.h"

static const char *path = "checkpoint_test.demon";

/* Same state, exactly: every particle, every total. */
static int same(const dm_sim *a, const dm_sim *b) {
  return check_same_totals(a, b) && check_same_particles(a, b);
}

typedef void (*change_fn)(dm_sim *s);
static void no_change(dm_sim *s) { (void)s; }
static void add_remove(dm_sim *s) {
  CHECK(dm_add(s, 0, 20, 1, -1) == DM_OK, "add: %s", dm_error(s));
  long removed;
  CHECK(dm_remove(s, 1, 0, 15, &removed) == DM_OK && removed == 15, "remove");
}
static void restitution(dm_sim *s) {
  double a[4] = {0.8, 0.85, 0.85, 0.95};
  CHECK(dm_set_restitution(s, a) == DM_OK, "restitution");
}
static void separators(dm_sim *s) {
  double w, h;
  dm_box(s, &w, &h);
  dm_separator sp = {0.5 * w, 0.5 * h, h};
  CHECK(dm_set_separators(s, 1, &sp) == DM_OK, "separators: %s", dm_error(s));
}

/* Thermal walls draw from the generator at every hit, so a restart is
   exact only if their temperatures and the generator's state are saved. */
static void thermal_walls(dm_sim *s) {
  dm_wall w[DM_NSIDES] = {{.kind = DM_WALL_THERMAL, .T = 0.7}, {.kind = DM_WALL_ELASTIC},
                          {.kind = DM_WALL_THERMAL, .T = 2.3}, {.kind = DM_WALL_THERMAL, .T = 0.45}};
  CHECK(dm_set_walls(s, w) == DM_OK, "thermal walls: %s", dm_error(s));
}
static void thermal_floor_gravity(dm_sim *s) {
  dm_wall w[DM_NSIDES] = {{.kind = DM_WALL_ELASTIC}, {.kind = DM_WALL_ELASTIC},
                          {.kind = DM_WALL_THERMAL, .T = 1.3}, {.kind = DM_WALL_ELASTIC}};
  CHECK(dm_set_walls(s, w) == DM_OK, "thermal floor: %s", dm_error(s));
  CHECK(dm_set_gravity(s, 0.01) == DM_OK, "gravity: %s", dm_error(s));
}

static void restart_at(uint64_t a, uint64_t b, change_fn change, const char *what) {
  check_setup u;
  check_setup_paper(&u, 400, 3, 0.9, 1);
  dm_sim *ref = check_make(&u), *s = check_make(&u);
  if (!ref || !s) return;
  CHECK(check_run_collisions(ref, a) == DM_OK && check_run_collisions(s, a) == DM_OK, "run A");
  change(ref);
  change(s);
  char err[DM_ERR_MAX];
  CHECK(dm_save(s, path, err, sizeof err) == DM_OK, "save: %s", err);
  dm_free(s);
  s = dm_load(path, err, sizeof err);
  CHECK(s != NULL, "load: %s", err);
  if (!s) {
    dm_free(ref);
    return;
  }
  CHECK(same(ref, s), "%s: the loaded state is the saved one", what);
  CHECK(check_run_collisions(ref, b) == DM_OK && check_run_collisions(s, b) == DM_OK, "run B");
  CHECK(same(ref, s), "%s, A = %llu, B = %llu: the restarted run is the same, bit for bit", what,
        (unsigned long long)a, (unsigned long long)b);
  dm_free(ref);
  dm_free(s);
}

/* The whole of the file at path (NULL if it cannot be read). */
static unsigned char *read_file(size_t *n) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  *n = (size_t)ftell(f);
  rewind(f);
  unsigned char *d = malloc(*n ? *n : 1);
  if (d && fread(d, 1, *n, f) != *n) {
    free(d);
    d = NULL;
  }
  fclose(f);
  return d;
}

/* A checkpoint is a function of the run alone: two sims made from
   configurations that differ only in the bytes after a species name's NUL
   (garbage a caller need not clear) save the same bytes. */
static void same_run_same_file(void) {
  unsigned char *file[2] = {NULL, NULL};
  size_t n[2] = {0, 0};
  for (int k = 0; k < 2; k++) {
    check_setup u;
    check_setup_paper(&u, 100, 3, 0.9, 1);
    for (int i = 0; i < 2; i++) {
      char name[DM_NAME_MAX];
      snprintf(name, sizeof name, "%s", u.sp[i].name);
      memset(u.sp[i].name, k ? 'y' : 'x', DM_NAME_MAX);
      memcpy(u.sp[i].name, name, strlen(name) + 1);
    }
    dm_sim *s = check_make(&u);
    if (!s) return;
    CHECK(check_run_collisions(s, 2000) == DM_OK, "run");
    char err[DM_ERR_MAX];
    CHECK(dm_save(s, path, err, sizeof err) == DM_OK, "save: %s", err);
    dm_free(s);
    file[k] = read_file(&n[k]);
  }
  CHECK(file[0] && file[1] && n[0] == n[1] && memcmp(file[0], file[1], n[0]) == 0,
        "the same run saves the same bytes, whatever follows a species name");
  free(file[0]);
  free(file[1]);
}

static void write_bytes(const unsigned char *d, size_t n) {
  FILE *f = fopen(path, "wb");
  fwrite(d, 1, n, f);
  fclose(f);
}

static void refused(const char *what, const char *needle) {
  char err[DM_ERR_MAX] = "";
  dm_sim *s = dm_load(path, err, sizeof err);
  CHECK(s == NULL, "%s: refused", what);
  CHECK(strstr(err, path) != NULL, "%s: the message names the file: %s", what, err);
  CHECK(!needle || strstr(err, needle) != NULL, "%s: the message says '%s': %s", what, needle, err);
  dm_free(s);
}

static void damaged_files(void) {
  check_setup u;
  check_setup_paper(&u, 200, 3, 0.9, 1);
  dm_sim *s = check_make(&u);
  check_run_collisions(s, 5000);
  char err[DM_ERR_MAX];
  CHECK(dm_save(s, path, err, sizeof err) == DM_OK, "save");
  dm_free(s);
  FILE *f = fopen(path, "rb");
  fseek(f, 0, SEEK_END);
  size_t n = (size_t)ftell(f);
  rewind(f);
  unsigned char *d = malloc(n);
  CHECK(fread(d, 1, n, f) == n, "read back");
  fclose(f);
  size_t cuts[] = {0, 1, 8, 63, 64, 65, n / 2, n - 1};
  for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
    write_bytes(d, cuts[k]);
    refused("truncated", cuts[k] == 0 ? "empty" : NULL);
  }
  for (size_t pos = 64; pos < n; pos += n / 13 + 1) {   /* flipped bytes in the payload */
    d[pos] ^= 0x5a;
    write_bytes(d, n);
    refused("flipped byte", "checksum");
    d[pos] ^= 0x5a;
  }
  unsigned char save = d[0];
  d[0] = 'X';
  write_bytes(d, n);
  refused("wrong magic", "magic");
  d[0] = save;
  d[8] += 1;                                           /* a future format version */
  write_bytes(d, n);
  refused("future version", "newer demon");
  d[8] -= 1;
  write_bytes(d, n);
  s = dm_load(path, err, sizeof err);
  CHECK(s != NULL, "the undamaged file loads: %s", err);
  dm_free(s);
  free(d);
  unlink(path);
  CHECK(mkdir(path, 0700) == 0, "make a folder");
  refused("a folder", NULL);
  rmdir(path);
  refused("a missing file", "No such file");
  s = check_make(&u);
  CHECK(dm_save(s, "/nonexistent-folder/x.demon", err, sizeof err) == DM_EIO &&
        strstr(err, "/nonexistent-folder/x.demon"), "an unwritable path is an error: %s", err);
  dm_free(s);
}

/* Where the paper set-up's first separator lies in the payload: after the
   species count, two species of 56 bytes, the 2 x 2 restitution, the box,
   four sides of 20 bytes and the separator count; its tip_from is 24
   bytes in (after x, y_from, y_to). */
/* species count, 2 species, restitution, inertias, roughness, box, the
   walls, their plates' fields (format 6), the separator count */
enum { PAPER_SEPARATOR = 4 + 2 * 56 + 4 * 8 + 2 * 8 + 4 * 8 + 16 + 4 * 20 + 4 * 36 + 4,
       SEPARATOR_TIP_FROM = 24 };

/* A forged file, its length and checksum made right: the reader's own
   checks must refuse it. */
static void write_forged(unsigned char *d, size_t n) {
  uint64_t sum = util_fnv1a(UTIL_FNV1A_DEMON_START, d + 64, n - 64);
  memcpy(d + 40, &sum, 8);
  write_bytes(d, n);
}

/* A separator whose free lower end is said not to be a tip, and one said
   to lie beyond the box: a state the engine never makes, refused. */
static void forged_separator(void) {
  check_setup u;
  check_setup_paper(&u, 100, 3, 0.9, 1);
  dm_sim *s = check_make(&u);
  if (!s) return;
  char err[DM_ERR_MAX];
  CHECK(dm_save(s, path, err, sizeof err) == DM_OK, "save: %s", err);
  dm_free(s);
  size_t n;
  unsigned char *d = read_file(&n);
  CHECK(d != NULL, "read back");
  if (!d) return;
  unsigned char *sep = d + 64 + PAPER_SEPARATOR;
  double x;
  int32_t tip_from;
  memcpy(&x, sep, 8);
  memcpy(&tip_from, sep + SEPARATOR_TIP_FROM, 4);
  CHECK(x == 0.5 * u.c.width && tip_from == 1, "the separator is where the test looks for it");
  int32_t no_tip = 0;
  memcpy(sep + SEPARATOR_TIP_FROM, &no_tip, 4);
  write_forged(d, n);
  refused("a free end that is not a tip", "separator");
  memcpy(sep + SEPARATOR_TIP_FROM, &tip_from, 4);
  double outside = 2 * u.c.width;
  memcpy(sep, &outside, 8);
  write_forged(d, n);
  refused("a separator beyond the box", "separator");
  memcpy(sep, &x, 8);
  write_forged(d, n);
  s = dm_load(path, err, sizeof err);
  CHECK(s != NULL, "the file put back loads: %s", err);
  dm_free(s);
  free(d);
}

int main(void) {
  restart_at(1, 20000, no_change, "plain");
  restart_at(12345, 30000, no_change, "plain");
  restart_at(40000, 40000, no_change, "across rebases");
  restart_at(5000, 20000, add_remove, "after add and remove");
  restart_at(5000, 20000, restitution, "after a change of restitution");
  restart_at(5000, 20000, separators, "after a change of separators");
  restart_at(5000, 30000, thermal_walls, "with thermal walls");
  restart_at(5000, 30000, thermal_floor_gravity, "with a thermal floor under gravity");
  same_run_same_file();
  damaged_files();
  forged_separator();
  unlink(path);
  return check_done();
}
