#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# instructions.sh — instructions per disk-disk collision, per workload of
# `demon bench`, counted by valgrind's callgrind (exact and repeatable,
# unlike a timing on a busy machine).  Not part of CTest.
#
# Each workload runs twice, for a short and a long number of timed
# collisions (`demon bench --one --collisions K WORKLOAD`, after the same
# warm-up); the difference cancels the start-up, the warm-up and the
# exit, so what is left is the cost of the extra collisions alone:
#     (Ir(long) - Ir(short)) / (collisions(long) - collisions(short))
# The same difference, function by function (callgrind_annotate), gives
# each function's share per collision, self and inclusive.
#
# Usage: tests/perf/instructions.sh [--large] [--top N] [--keep DIR] [path/to/demon]
#   --large     also the N = 10^6 gas (several minutes more)
#   --top N     functions listed per workload (default 15)
#   --keep DIR  keep the callgrind files in DIR (default: a temporary directory)
# The search path counted is AVX2 (valgrind cannot run AVX-512), or the
# one DEMON_SIMD names.
# A Release build inlines most of the engine's small functions; for a
# finer breakdown give it a build made with
#   cmake -B build-prof -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_C_FLAGS="-g -fno-inline-functions-called-once" && cmake --build build-prof -j2
# (with -g the functions are shown with their source file, and only the
# engine's are listed).
set -u
export LC_ALL=C
large=0 top=15 keep= demon=
while [ $# -gt 0 ]; do
  case $1 in
    --large) large=1 ;;
    --top) top=${2:?--top needs a number}; shift ;;
    --keep) keep=${2:?--keep needs a directory}; shift ;;
    -h|--help) sed -n '2,/^set -u/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "instructions.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) demon=$1 ;;
  esac
  shift
done
# valgrind runs no AVX-512: the counts are those of the AVX2 path of the
# search unless DEMON_SIMD names another (scalar, to count the portable one).
export DEMON_SIMD=${DEMON_SIMD:-avx2}
echo "instructions.sh: counting the search path DEMON_SIMD=$DEMON_SIMD" >&2
here=$(cd "$(dirname "$0")" && pwd)
demon=${demon:-$here/../../build/demon}
if [ ! -x "$demon" ]; then
  echo "instructions.sh: $demon: not an executable; expected a demon build (default build/demon)" >&2
  exit 2
fi
for tool in valgrind callgrind_annotate; do
  command -v $tool >/dev/null || { echo "instructions.sh: $tool not found (apt-get install valgrind)" >&2; exit 2; }
done
if [ -n "$keep" ]; then mkdir -p "$keep" && out=$keep; else out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi

# Short and long run lengths, in collisions: long enough that the
# difference is a large sample of the trajectory, short enough for
# callgrind (about 10^7 instructions per second).
declare -A short=([paper]=10000 [dilute]=10000 [dense]=20000 [large]=20000)
declare -A long=([paper]=50000 [dilute]=50000 [dense]=120000 [large]=100000)
workloads="paper dilute dense"
[ $large -eq 1 ] && workloads="$workloads large"

# run WORKLOAD K: callgrind file $out/WORKLOAD.K; prints the collisions run.
run() {
  local w=$1 k=$2 line
  line=$(valgrind --tool=callgrind --callgrind-out-file="$out/$w.$k" "$demon" bench --one \
           --collisions "$k" "$w" 2>"$out/$w.$k.log") || {
    echo "instructions.sh: $demon bench --one --collisions $k $w failed under valgrind:" >&2
    tail -5 "$out/$w.$k.log" >&2
    exit 1
  }
  case $line in
    "bench-one 1 "*) ;;
    *) echo "instructions.sh: $demon bench --one printed '$line'; expected a line 'bench-one 1 ...'" \
            "(is it a build older than --one?)" >&2; exit 1 ;;
  esac
  echo "$line" | sed -n 's/.* collisions=\([0-9]*\) .*/\1/p'
}

total() { sed -n 's/^summary: //p' "$1"; }

# Per function: "IR<TAB>function" from callgrind_annotate (self, or with
# --inclusive=yes inclusive), every function however small.  With debug
# information a function shows once per source file its code comes from
# (sim.h's inline helpers): their self costs are added up, but each
# part's inclusive cost already holds the whole function's, so for those
# the largest is kept.  Only the engine's files are kept.  The command's own functions (main, the bench
# driver) are left out either way: their inclusive cost is the engine's.
functions() {
  callgrind_annotate --auto=no --threshold=100 "$@" 2>/dev/null |
    sed -n 's/^ *\([0-9,]*\) *( *[0-9.]*%) *\(.*\)$/\1\t\2/p' | sed 's/ \[[^]]*\]$//; s/,//g' |
    awk -F'\t' -v inclusive="$([ "$1" = --inclusive=yes ] && echo 1 || echo 0)" '
      $2 == "PROGRAM TOTALS" { next }
      { file = $2; sub(/:[^:]*$/, "", file); fn = substr($2, length(file) + 2) }
      file != "???" && file !~ /src\/engine\// { next }
      fn ~ /^0x[0-9a-f]+$/ || fn ~ /^(main|demon_bench|report_one|measure|run_timed|\(below main\)|_start)$/ { next }
      inclusive { if ($1 > ir[fn]) ir[fn] = $1; next }
      { ir[fn] += $1 }
      END { for (fn in ir) printf "%s\t%s\n", ir[fn], fn }'
}

# breakdown SHORT LONG DCOLL MODE: the top functions by the difference.
breakdown() {
  local a=$1 b=$2 dc=$3 mode=$4
  join -t $'\t' -1 2 -2 2 -a 2 -e 0 -o 0,1.1,2.1 \
    <(functions $mode "$a" | sort -t $'\t' -k2,2) <(functions $mode "$b" | sort -t $'\t' -k2,2) |
    awk -F'\t' -v dc="$dc" '{ d = ($3 - $2) / dc; if (d >= 0.5) printf "%12.1f  %s\n", d, $1 }' |
    sort -rn | head -n "$top"
}

printf "%-8s %12s %12s %14s\n" workload collisions Ir/collision "(short, long)"
declare -A perc
for w in $workloads; do
  c1=$(run "$w" "${short[$w]}") && c2=$(run "$w" "${long[$w]}") || exit 1
  i1=$(total "$out/$w.${short[$w]}") i2=$(total "$out/$w.${long[$w]}")
  perc[$w]=$(awk -v a="$i1" -v b="$i2" -v c="$c1" -v d="$c2" 'BEGIN { printf "%.1f", (b - a) / (d - c) }')
  printf "%-8s %12d %12s %14s\n" "$w" $((c2 - c1)) "${perc[$w]}" "(${short[$w]}, ${long[$w]})"
done

for w in $workloads; do
  dc=$((long[$w] - short[$w]))
  echo
  echo "$w: instructions per collision by function, self (top $top)"
  breakdown "$out/$w.${short[$w]}" "$out/$w.${long[$w]}" "$dc" --inclusive=no
  echo "$w: inclusive (top $top)"
  breakdown "$out/$w.${short[$w]}" "$out/$w.${long[$w]}" "$dc" --inclusive=yes
done
