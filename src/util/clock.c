/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** clock.c — the monotonic clock (clock.h).
*/
#define _POSIX_C_SOURCE 200809L  /* clock_gettime */
#include "clock.h"
#include <time.h>

double util_monotonic_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
