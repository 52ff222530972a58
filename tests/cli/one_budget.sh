# SPDX-License-Identifier: GPL-3.0-or-later
# one_budget.sh — the engine, the analysis and the utilities below them call
# no allocator but the memory budget's (util/budget.h), so that
# --max-memory refuses a block before it is made, whatever the block
# (issue 22: the cell grid's edges, a checkpoint's image during sim:set and
# the sort keys of a large system were plain malloc, charged after the fact
# or not at all).  The two huge-page arrays (particles, cells) are taken
# from the budget by their owners around big_alloc, the one posix_memalign;
# GSL's generator around gsl_rng_alloc (sim_rng_new).
# Usage: bash one_budget.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

# Every call of the C library's allocators in the pure-C layers, less
# util/budget.c itself (which wraps them).
grep -nE '\b(malloc|calloc|realloc|aligned_alloc|strdup|strndup)[[:space:]]*\(' \
  "$src"/src/engine/*.c "$src"/src/analysis/*.c "$src"/src/util/*.c 2>/dev/null \
  | grep -v '/src/util/budget\.c:' | grep -vE ':[0-9]+:[[:space:]]*(\*|/\*|\*\*)' >"$tmp/calls"
if [ -s "$tmp/calls" ]; then
  fail "allocations outside the memory budget (use util_alloc, util_realloc):
$(cat "$tmp/calls")"
else ok; fi

# posix_memalign once, in big_alloc, and every big_alloc with its owner's take.
grep -nE '\bposix_memalign[[:space:]]*\(' "$src"/src/engine/*.c | grep -vc 'particles\.c' >"$tmp/n" || true
[ "$(cat "$tmp/n")" = 0 ] && ok || fail "posix_memalign outside particles.c's big_alloc"
for f in $(grep -lE '\bbig_alloc[[:space:]]*\(|\bbig_grow[[:space:]]*\(' "$src"/src/engine/*.c); do
  grep -q 'util_budget_take' "$f" && ok || fail "$f calls big_alloc without taking from the budget"
done
grep -nE '\bgsl_rng_alloc[[:space:]]*\(' "$src"/src/engine/*.c | grep -v 'sim_rng_new\|gsl_rng \*r = gsl_rng_alloc' >"$tmp/rng" || true
[ ! -s "$tmp/rng" ] && ok || fail "a generator allocated outside sim_rng_new: $(cat "$tmp/rng")"

# The refusal itself (an image that does not fit, the sim left as it was)
# is tests/engine/calendar_budget.c.
finish one_budget
