/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** watch.h — `demon watch`, the live terminal view of a simulation.
**
**   demon watch [OPTIONS] SCRIPT.lua [ARGS...]
**
** The script builds a simulation and returns it (or a table with the
** sim, a title and keys of its own); the view shows the box, the
** compartments, ε(t) and its histogram, refreshed several times a
** second while the simulation advances between frames.
*/
#ifndef DEMON_WATCH_H
#define DEMON_WATCH_H

/* argv[0] = "watch", then the options, the script and its arguments.
   Returns the exit status: 0 after q (or --frames), 1 if the script
   failed, 2 for a bad command line or no usable terminal, 128 + the
   signal after SIGINT, SIGTERM or SIGHUP. */
int demon_watch(int argc, char **argv);

#endif
