/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** clock.h — the monotonic clock, for deadlines and for measuring how long
** something took: it never jumps when the wall clock is set.
*/
#ifndef DEMON_UTIL_CLOCK_H
#define DEMON_UTIL_CLOCK_H

/* Seconds since an arbitrary moment fixed at boot (CLOCK_MONOTONIC). */
double util_monotonic_seconds(void);

#endif
