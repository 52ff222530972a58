/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** driver.c — the contract of dm_drive, the run driver behind sim:run:
**   - a run in chunks is one long run, bit for bit, and each chunk ends
**     exactly at its boundary (k x every collisions, or that time);
**   - the amount is honoured exactly in each unit (per particle:
**     ceil(N x / 2) collisions; time: that very time);
**   - a run stopped by its interrupt flag saves at the boundary, and
**     resuming from the checkpoint finishes as the uninterrupted run did,
**     bit for bit, with the callbacks still due and no others;
**   - a spec that cannot be run is refused with DM_EINVAL and a message
**     naming what is wrong, before anything runs.
*/
#include <math.h>
#include <stdlib.h>
#include <unistd.h>
#include "check.h"

static const char *ckpt = "driver_test.demon", *ckpt_record = "driver_test.demon.run";

static dm_sim *paper(void) {
  check_setup u;
  check_setup_paper(&u, 200, 3, 0.9, 7);
  return check_make(&u);
}

/* The callback's log: the collisions at each call, and a call after
   which to raise the interrupt flag. */
typedef struct {
  int calls;
  uint64_t at[64];
  double time_at[64];
  int interrupt_after;
  volatile sig_atomic_t *flag;
} log_book;

static dm_status note(dm_sim *s, void *ud) {
  log_book *b = ud;
  if (b->calls < 64) {
    b->at[b->calls] = dm_totals_get(s)->collisions;
    b->time_at[b->calls] = dm_time(s);
  }
  b->calls++;
  if (b->calls == b->interrupt_after) *b->flag = 1;
  return DM_OK;
}

static dm_drive_spec by_collisions(double amount, double every, log_book *b) {
  dm_drive_spec d;
  memset(&d, 0, sizeof d);
  d.unit = DM_RUN_COLLISIONS;
  d.amount = amount;
  d.every = every;
  d.call = every > 0 ? note : NULL;
  d.ud = b;
  return d;
}

static void chunked_is_one_run(void) {
  dm_sim *a = paper(), *b = paper();
  uint64_t c0 = dm_totals_get(a)->collisions;
  log_book book = {0};
  dm_drive_spec chunked = by_collisions(3000, 250, &book), whole = by_collisions(3000, 0, NULL);
  char err[512];
  dm_run_stats sa, sb;
  CHECK(dm_drive(&a, &chunked, &sa, err, sizeof err) == DM_OK, "chunked run: %s", err);
  CHECK(dm_drive(&b, &whole, &sb, err, sizeof err) == DM_OK, "whole run: %s", err);
  CHECK(dm_fingerprint(a) == dm_fingerprint(b), "12 chunks of 250 collisions = one of 3000");
  CHECK(memcmp(&sa, &sb, sizeof sa) == 0, "and the same statistics");
  CHECK(sa.collisions == 3000 && dm_totals_get(a)->collisions == c0 + 3000,
        "exactly 3000 collisions, got %llu", (unsigned long long)sa.collisions);
  CHECK(book.calls == 12, "one call after each of 12 chunks, got %d", book.calls);
  int exact = 1;
  for (int k = 0; k < 12 && k < book.calls; k++) exact &= book.at[k] == c0 + 250 * (uint64_t)(k + 1);
  CHECK(exact, "each call exactly at k x 250 collisions");
  dm_free(a);
  dm_free(b);
}

static void units_honoured(void) {
  dm_sim *s = paper();
  char err[512];
  dm_run_stats st;
  dm_drive_spec d = by_collisions(0, 0, NULL);
  d.unit = DM_RUN_PER_PARTICLE;
  d.amount = 7.3;                    /* 7.3 x 200 / 2 = 730 collisions, no more */
  CHECK(dm_drive(&s, &d, &st, err, sizeof err) == DM_OK && st.collisions == 730,
        "7.3 per particle of 200 = 730 collisions, got %llu (%s)",
        (unsigned long long)st.collisions, err);
  CHECK(dm_collisions_at_least(0.3, 10) == 2 && dm_collisions_at_least(0.3333, 10) == 2 &&
            dm_collisions_at_least(0.3, 9) == 2,
        "ceil(N x / 2) forgiving round-off: 0.3 x 10 / 2 = 1.5 -> 2, 1.35 -> 2");
  log_book book = {0};
  double t0 = dm_time(s);
  d.unit = DM_RUN_TIME;
  d.amount = 2.5;
  d.every = 1;
  d.call = note;
  d.ud = &book;
  CHECK(dm_drive(&s, &d, &st, err, sizeof err) == DM_OK, "run by time: %s", err);
  CHECK(dm_time(s) == t0 + 2.5 && st.time == dm_time(s) - t0, "ends at t0 + 2.5 exactly");
  CHECK(book.calls == 3 && book.time_at[0] == t0 + 1 && book.time_at[1] == t0 + 2 &&
            book.time_at[2] == t0 + 2.5,
        "calls at t0 + 1, t0 + 2 and the end, t0 + 2.5 (%d calls)", book.calls);
  dm_free(s);
}

static void resume_is_uninterrupted(void) {
  unlink(ckpt);
  unlink(ckpt_record);
  volatile sig_atomic_t flag = 0;
  char err[1024];
  dm_run_stats whole_stats, st;
  dm_sim *whole = paper();
  log_book all = {0};
  dm_drive_spec d = by_collisions(3000, 250, &all);
  CHECK(dm_drive(&whole, &d, &whole_stats, err, sizeof err) == DM_OK, "uninterrupted: %s", err);

  dm_sim *first = paper();
  log_book book = {0};
  book.interrupt_after = 5;
  book.flag = &flag;
  d = by_collisions(3000, 250, &book);
  d.checkpoint = ckpt;
  d.checkpoint_every = 1000;
  d.interrupt = &flag;
  dm_status rc = dm_drive(&first, &d, &st, err, sizeof err);
  CHECK(rc == DM_EINTERRUPTED && strstr(err, ckpt), "stopped and saved: %s (%s)",
        dm_status_string(rc), err);
  CHECK(book.calls == 5 && dm_totals_get(first)->collisions == all.at[4],
        "stopped at the boundary of its 5th call, %d calls", book.calls);
  dm_free(first);

  flag = 0;
  dm_sim *second = paper();         /* the script again, from the start */
  uint64_t before = dm_fingerprint(second);
  book.calls = 5;                   /* numbering on from the first process */
  book.interrupt_after = 0;
  d.resume = 1;
  CHECK(dm_drive(&second, &d, &st, err, sizeof err) == DM_OK, "resumed: %s", err);
  CHECK(dm_fingerprint(second) == dm_fingerprint(whole) && dm_fingerprint(second) != before,
        "resumed = uninterrupted, bit for bit");
  CHECK(memcmp(&st, &whole_stats, sizeof st) == 0, "the run's statistics over the whole run");
  int same_calls = book.calls == 12;
  for (int k = 5; k < 12 && same_calls; k++) same_calls = book.at[k] == all.at[k];
  CHECK(same_calls, "the 7 calls still due, where they fell in the whole run (%d)", book.calls);

  /* The same checkpoint is not another run's. */
  dm_sim *other = paper();
  d.amount = 2000;
  CHECK(dm_drive(&other, &d, &st, err, sizeof err) == DM_EINVAL &&
            strstr(err, "belongs to another run") && strstr(err, "it runs for 3000.0"),
        "another run's checkpoint refused: %s", err);
  dm_free(other);
  dm_free(second);
  dm_free(whole);
  unlink(ckpt);
  unlink(ckpt_record);
}

static void interrupt_without_checkpoint(void) {
  dm_sim *s = paper();
  volatile sig_atomic_t flag = 1;
  dm_drive_spec d = by_collisions(3000, 0, NULL);
  d.interrupt = &flag;
  char err[256];
  CHECK(dm_drive(&s, &d, NULL, err, sizeof err) == DM_EINTERRUPTED &&
            dm_totals_get(s)->collisions < 3000,
        "a raised flag stops a run without checkpoints at once");
  dm_free(s);
}

/* d is refused with DM_EINVAL, a message containing `says`, and nothing run. */
static void refused(dm_sim *s, const dm_drive_spec *d, const char *says, const char *what) {
  char err[512] = "";
  uint64_t fp = dm_fingerprint(s);
  dm_sim *t = s;
  dm_status rc = dm_drive(&t, d, NULL, err, sizeof err);
  CHECK(rc == DM_EINVAL && strstr(err, says) && t == s && dm_fingerprint(s) == fp,
        "%s: refused (%s: %s), nothing run", what, dm_status_string(rc), err);
}

static void bad_specs(void) {
  dm_sim *s = paper();
  log_book b = {0};
  dm_drive_spec d = by_collisions(-1, 0, NULL);
  refused(s, &d, "collisions: expected a whole number", "negative amount");
  d = by_collisions(2.5, 0, NULL);
  refused(s, &d, "collisions: expected a whole number", "half a collision");
  d.unit = DM_RUN_TIME;
  d.amount = NAN;
  refused(s, &d, "time: expected a finite number >= 0", "NaN time");
  d = by_collisions(100, 10, &b);
  d.call = NULL;
  refused(s, &d, "every needs call", "every without call");
  d = by_collisions(100, 0, &b);
  d.call = note;
  refused(s, &d, "call needs every", "call without every");
  d = by_collisions(100, 0, NULL);
  d.checkpoint_every = 10;
  refused(s, &d, "checkpoint_every needs checkpoint", "checkpoint_every alone");
  d.checkpoint_every = 0;
  d.resume = 1;
  refused(s, &d, "resume needs checkpoint", "resume alone");
  d = by_collisions(1e13, 1, &b);
  refused(s, &d, "every is too small: 10000000000000.0 chunks", "10^13 chunks");
  CHECK(check_run_collisions(s, 10) == DM_OK, "10 collisions");
  d = by_collisions(9007199254740992.0, 0, NULL);   /* 2^53 more than 10 */
  refused(s, &d, "collisions: too many collisions", "past 2^53 collisions");
  d = by_collisions(3, 0, NULL);
  d.unit = 7;
  refused(s, &d, "unit: expected", "no such unit");

  FILE *f = fopen(ckpt, "w");
  fputs("my notes\n", f);
  fclose(f);
  d = by_collisions(100, 0, NULL);
  d.checkpoint = ckpt;
  refused(s, &d, "is not a demon checkpoint", "a file that is no checkpoint, replaced");
  unlink(ckpt);
  dm_free(s);

  check_setup u;
  check_setup_gas(&u, 1, 0.01, 1);
  dm_sim *one = check_make(&u);
  d = by_collisions(10, 0, NULL);
  refused(one, &d, "collisions: collisions need at least 2 particles, and there is 1; run by time",
          "collisions of one particle");
  dm_free(one);
}

int main(void) {
  chunked_is_one_run();
  units_honoured();
  resume_is_uninterrupted();
  interrupt_without_checkpoint();
  bad_specs();
  return check_done();
}
