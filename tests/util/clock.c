/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** clock.c — src/util/clock.c: the monotonic clock never goes back, and
** counts at least the time a sleep takes (nanosleep sleeps no less than
** asked), to within its nanosecond resolution.
*/
#define _POSIX_C_SOURCE 200809L
#include <time.h>
#include <math.h>
#include "check.h"
#include "util/clock.h"

int main(void) {
  double last = util_monotonic_seconds(), back = 0;
  for (int i = 0; i < 100000; i++) {
    double now = util_monotonic_seconds();
    if (now < last && last - now > back) back = last - now;
    last = now;
  }
  CHECK(back == 0, "the clock went back by %g s", back);
  double t0 = util_monotonic_seconds();
  struct timespec ts = {0, 20000000};
  nanosleep(&ts, NULL);
  double slept = util_monotonic_seconds() - t0;
  CHECK(slept >= 0.02 - 1e-9, "a 20 ms sleep measured %g s", slept);
  return check_done();
}
