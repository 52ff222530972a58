/*
** checkpoint.c — a saved and loaded simulation continues bit for bit:
** running A then B equals running A, saving, loading and running B — at
** several points of a run, after adding and removing particles, after a
** change of restitution, after a change of separators, and with thermal
** walls (with and without gravity).  And a damaged
** checkpoint is refused with a message, never half loaded.
*/
#include <math.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>
#include "check.h"

static const char *path = "checkpoint_test.demon";

/* Same state, exactly: every particle, every total. */
static int same(const dm_sim *a, const dm_sim *b) {
  if (dm_count(a) != dm_count(b)) return 0;
  if (memcmp(dm_totals_get(a), dm_totals_get(b), sizeof(dm_totals)) != 0) return 0;
  for (long i = 0; i < dm_count(a); i++) {
    double xa, ya, vxa, vya, xb, yb, vxb, vyb;
    int sa, sb;
    dm_particle(a, i, &xa, &ya, &vxa, &vya, &sa);
    dm_particle(b, i, &xb, &yb, &vxb, &vyb, &sb);
    if (xa != xb || ya != yb || vxa != vxb || vya != vyb || sa != sb) return 0;
  }
  return 1;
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
  dm_wall w[DM_NSIDES] = {{DM_WALL_THERMAL, 0, 0.7}, {DM_WALL_ELASTIC, 0, 0},
                          {DM_WALL_THERMAL, 0, 2.3}, {DM_WALL_THERMAL, 0, 0.45}};
  CHECK(dm_set_walls(s, w) == DM_OK, "thermal walls: %s", dm_error(s));
}
static void thermal_floor_gravity(dm_sim *s) {
  dm_wall w[DM_NSIDES] = {{DM_WALL_ELASTIC, 0, 0}, {DM_WALL_ELASTIC, 0, 0},
                          {DM_WALL_THERMAL, 0, 1.3}, {DM_WALL_ELASTIC, 0, 0}};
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

int main(void) {
  restart_at(1, 20000, no_change, "plain");
  restart_at(12345, 30000, no_change, "plain");
  restart_at(40000, 40000, no_change, "across rebases");
  restart_at(5000, 20000, add_remove, "after add and remove");
  restart_at(5000, 20000, restitution, "after a change of restitution");
  restart_at(5000, 20000, separators, "after a change of separators");
  restart_at(5000, 30000, thermal_walls, "with thermal walls");
  restart_at(5000, 30000, thermal_floor_gravity, "with a thermal floor under gravity");
  damaged_files();
  unlink(path);
  return check_done();
}
