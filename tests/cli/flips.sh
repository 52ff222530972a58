# SPDX-License-Identifier: GPL-3.0-or-later
# flips.sh — forward flux sampling (lua/flips.lua, scenarios/paper/flips.lua
# quick) gives the brute-force mean time between flips of the demon:
#   * at N = 750 (m1/m2 = 3, alpha = 0.9) with wells eps <= -0.03 and
#     eps >= 0.03, where brute force sees tens of flips in 2 x 2e4
#     collisions per particle, the FFS estimate of each perturbation size
#     (angles 1e-9 and 1e-4, two runs each) agrees with the brute-force one
#     within 3 combined standard errors (|z| <= 3: a false alarm about once
#     in 370 with Gaussian errors; the seeds are fixed, so the run is the
#     same every time), and the two sizes agree with each other within 3;
#   * brute force saw at least 20 flips (else the comparison says little),
#     and every FFS run reached the other well;
#   * the tables hold no NaN or inf, the stage table's probabilities lie in
#     [0, 1] and its products fall from 1;
#   * the figure script run again finds every run done (the sweeps' tasks
#     skipped) and writes the same flips.dat.
# About 1-2 minutes of one core; no step waits on a duration.
# Usage: bash flips.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"

out=$tmp/flips
if timeout 1800 "$demon" "$src/scenarios/paper/flips.lua" quick "$out" jobs=2 >"$tmp/log" 2>"$tmp/err"; then ok
else fail "flips.lua quick: exit status $?"; tail -20 "$tmp/err"; fi

# flips.dat: N h angle runs tau err err_formula stages ffs_collisions brute_equivalent cost_ratio brute z
awk '!/^#/ && NF { rows++; if ($12 != 1) bad = "no brute force at N = " $1;
                   else if ($13 > 3 || $13 < -3) bad = "angle " $3 ": z = " $13 " (tau " $5 " +- " $6 ")" }
     END { if (rows != 2) bad = bad " rows " rows; if (bad) { print bad; exit 1 } }' "$out/flips.dat" >"$tmp/why" &&
  ok || fail "FFS against brute force: $(cat "$tmp/why")"
awk '!/^#/ && NF { n++; tau[n] = $5; err[n] = $6 }
     END { z = (tau[1] - tau[2]) / sqrt(err[1]^2 + err[2]^2); print z; exit !(n == 2 && z <= 3 && z >= -3) }' \
  "$out/flips.dat" >"$tmp/why" && ok || fail "the two perturbation sizes disagree: z = $(cat "$tmp/why")"
awk '!/^#/ && NF { if ($5 < 20) { print $5; exit 1 } }' "$out/flips_brute.dat" >"$tmp/why" &&
  ok || fail "brute force saw only $(cat "$tmp/why") flips"
grep -qiE '(^|[^a-z])(nan|inf)' "$out/flips.dat" "$out/flips_brute.dat" "$out/flips_stages.dat" &&
  fail "a NaN or inf in a table" || ok
awk '!/^#/ && NF { if ($10 < 0 || $10 > 1 || $11 > prev + 1e-12 && $4 > 0) bad = 1; prev = $11 }
     END { exit bad }' "$out/flips_stages.dat" && ok || fail "flips_stages.dat: a p outside [0, 1] or a P that grows"
for f in "$out"/ffs/N=750/*.dat; do
  grep -q '^# complete = 1$' "$f" && ok || fail "$(basename "$f"): the run did not reach the other well"
done

cp "$out/flips.dat" "$tmp/first.dat"
if timeout 600 "$demon" "$src/scenarios/paper/flips.lua" quick "$out" jobs=2 >"$tmp/log2" 2>"$tmp/err2"; then ok
else fail "flips.lua quick again: exit status $?"; tail -5 "$tmp/err2"; fi
grep -q "0 to run" "$tmp/err2" && ! grep -q "[1-9][0-9]* to run" "$tmp/err2" && ok ||
  fail "run again, the figure ran tasks: $(grep 'to run' "$tmp/err2")"
cmp -s "$tmp/first.dat" "$out/flips.dat" && ok || fail "run again, flips.dat changed"
finish flips
