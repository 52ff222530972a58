/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** box_from_packing.c — the box of N disks at packing fraction eta and
** aspect ratio L/S (dm_box_from_packing), and separators in fractions of
** the box.
**
** By definition eta = sum_k N_k pi d_k^2 / 4 / (S L): the area S L is the
** disks' area over eta, and L / S is the aspect, each to a few rounding
** errors of the square root and the products (a relative 4 x 2^-52).
*/
#include <float.h>
#include <math.h>
#include "check.h"

#define ROUNDING (4 * DBL_EPSILON)

static int close_to(double got, double want) { return fabs(got - want) <= ROUNDING * fabs(want); }

static void one_species(void) {
  check_setup u;
  check_setup_gas(&u, 1000, 0.1, 0);
  for (double aspect = 0.25; aspect <= 4; aspect *= 2)
    for (double eta = 0.01; eta < 0.9; eta *= 3) {
      char err[DM_ERR_MAX];
      CHECK(dm_box_from_packing(&u.c, eta, aspect, err, sizeof err) == DM_OK, "eta %g: %s", eta, err);
      double area = 1000 * DM_PI / 4 / eta;
      CHECK(close_to(u.c.width * u.c.height, area), "S L = N pi/4 / eta at eta %g, aspect %g: %.17g vs %.17g",
            eta, aspect, u.c.width * u.c.height, area);
      CHECK(close_to(u.c.height / u.c.width, aspect), "L / S = aspect %g: %.17g", aspect,
            u.c.height / u.c.width);
    }
}

/* Two sizes: the area of the disks counts each species' own diameter. */
static void mixture(void) {
  check_setup u;
  check_setup_paper(&u, 300, 2, 1, 1);
  u.sp[1].diameter = 3;
  u.c.nseparators = 0;                        /* it stood in the old box */
  char err[DM_ERR_MAX];
  CHECK(dm_box_from_packing(&u.c, 0.2, 2, err, sizeof err) == DM_OK, "a mixture: %s", err);
  double disks = 150 * DM_PI / 4 + 150 * DM_PI * 9 / 4;
  CHECK(close_to(u.c.width * u.c.height, disks / 0.2), "S L = sum N pi d^2/4 / eta: %.17g vs %.17g",
        u.c.width * u.c.height, disks / 0.2);
  dm_sim *s = check_make(&u);
  if (!s) return;
  double w, h;
  dm_box(s, &w, &h);
  CHECK(w == u.c.width && h == u.c.height, "the simulation has the box it was given");
  dm_free(s);
}

static void refused(void) {
  check_setup u;
  check_setup_gas(&u, 0, 0.1, 0);
  char err[DM_ERR_MAX] = "";
  double w = u.c.width;
  CHECK(dm_box_from_packing(&u.c, 0.1, 1, err, sizeof err) == DM_EINVAL && strstr(err, "no particles"),
        "no particles: refused, saying so (%s)", err);
  CHECK(u.c.width == w, "a refused box leaves the configuration as it was");
  check_setup_gas(&u, 10, 0.1, 0);
  CHECK(dm_box_from_packing(&u.c, 0, 1, err, sizeof err) == DM_EINVAL, "packing 0 refused");
  CHECK(dm_box_from_packing(&u.c, 1, 1, err, sizeof err) == DM_EINVAL, "packing 1 refused");
  CHECK(dm_box_from_packing(&u.c, 0.1, -1, err, sizeof err) == DM_EINVAL, "a negative aspect refused");
  CHECK(dm_box_from_packing(&u.c, NAN, 1, err, sizeof err) == DM_EINVAL, "packing NaN refused");
}

/* Fractions of the box and back: x S, y L, then / S, / L. */
static void separator_fractions(void) {
  check_setup u;
  check_setup_paper(&u, 100, 1, 1, 1);
  double S = u.c.width, L = u.c.height;
  u.sep[0] = dm_separator_from_fractions(S, L, 0.5, 0.4, 1);
  CHECK(u.sep[0].x == 0.5 * S && u.sep[0].y_from == 0.4 * L && u.sep[0].y_to == L,
        "x = S/2 from 0.4 L to L");
  dm_sim *s = check_make(&u);
  if (!s) return;
  double x, from, to;
  dm_separator_fractions(s, 0, &x, &from, &to);
  CHECK(x == 0.5 && to == 1 && close_to(from, 0.4), "back in fractions: %g %g %g", x, from, to);
  dm_free(s);
}

int main(void) {
  one_species();
  mixture();
  refused();
  separator_fractions();
  return check_done();
}
