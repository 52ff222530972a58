/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** budget.h — the engine's side of the memory budget (util/budget.h).
**
** The engine's tables are allocated with util_alloc and freed with
** util_free, so each is taken from the budget before it exists.  The
** per-particle arrays are aligned to huge pages and carry no header:
** body_reserve (particles.c) takes their bytes by capacity, and
** body_release frees them and gives the same bytes back.  (sim.h is
** being rewritten elsewhere; this declaration can move there.)
*/
#ifndef DEMON_ENGINE_BUDGET_H
#define DEMON_ENGINE_BUDGET_H

#include "sim.h"
#include "util/budget.h"

void body_release(dm_sim *s);

#endif
