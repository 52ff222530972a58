/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** bench.h — `demon bench`: the engine's speed, measured.
*/
#ifndef DEMON_BENCH_H
#define DEMON_BENCH_H

/* argv[0] is "bench"; returns the process exit status. */
int demon_bench(int argc, char **argv);

#endif
