/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** config.c — a configuration in the model's words: the box from the mean
** packing fraction and the aspect ratio, separators in fractions of the
** box.
**
** The papers give a system as N disks at a packing fraction in a box of
** a given shape, and a separator as "a wall at S/2 from 0.4 L up"; the
** engine works in absolute lengths.  The conversion is a rule of the
** model, so it lives here, once, for every front end.
*/
#include <math.h>
#include <stdio.h>
#include "sim.h"

/* eta = sum_k N_k pi d_k^2 / 4 / (S L) with L = aspect S:
   S = sqrt(sum N pi d^2 / 4 / eta / aspect). */
dm_status dm_box_from_packing(dm_config *cfg, double packing, double aspect, char *err,
                              size_t errlen) {
  if (!(packing > 0 && packing < 1) || !(aspect > 0 && isfinite(aspect))) {
    if (errlen) snprintf(err, errlen, "packing must be in (0, 1) and aspect positive, got %g and %g",
                         packing, aspect);
    return DM_EINVAL;
  }
  double disks = 0;
  long n = 0;
  for (int k = 0; k < cfg->nspecies; k++) {
    const dm_species *sp = &cfg->species[k];
    disks += sp->count * DM_PI * sp->diameter * sp->diameter / 4;
    n += sp->count;
  }
  if (n == 0) {
    if (errlen) snprintf(err, errlen, "packing: there are no particles (every count is 0), so the "
                                      "box cannot follow from the packing fraction; give width and height");
    return DM_EINVAL;
  }
  double width = sqrt(disks / packing / aspect), height = aspect * width;
  if (!isfinite(width) || !isfinite(height) || width <= 0 || height <= 0) {
    if (errlen) snprintf(err, errlen, "packing and aspect give an impossible box (%f x %f)", width,
                         height);
    return DM_EINVAL;
  }
  cfg->width = width;
  cfg->height = height;
  return DM_OK;
}

dm_separator dm_separator_from_fractions(double width, double height, double x, double from,
                                         double to) {
  dm_separator sep = {x * width, from * height, to * height};
  return sep;
}

void dm_separator_fractions(const dm_sim *s, int k, double *x, double *from, double *to) {
  const separator *sp = &s->sep[k];
  *x = sp->x / s->width;
  *from = sp->y_from / s->height;
  *to = sp->y_to / s->height;
}
