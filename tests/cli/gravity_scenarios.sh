# SPDX-License-Identifier: GPL-3.0-or-later
# gravity_scenarios.sh — the gravity scenarios run (in their smoke
# mode, a few seconds each) and write what they say: data files under a
# `#` header naming the seed and demon's version, rows as wide as the
# column names, the gnuplot script, and the figures when gnuplot is there.
# Usage: bash gravity_scenarios.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
scenarios=$(cd "$(dirname "$0")/../../scenarios" && pwd)


# A data file: header with seed and version, then rows with as many
# columns as the last header line names.
check_data() {
  local file=$1
  if [ ! -s "$file" ]; then fail "$file missing or empty"; return; fi
  grep -q '^# demon = ' "$file" || { fail "$file: no '# demon = ' in the header"; return; }
  grep -q '^# seed = ' "$file" || { fail "$file: no '# seed = ' in the header"; return; }
  local bad
  bad=$(awk '/^#/ { names = NF - 1; next } NF > 0 && NF != names { print NR; exit }' "$file")
  if [ -n "$bad" ]; then fail "$file: line $bad does not have one value per column"; return; fi
  [ "$(grep -vc '^#' "$file")" -gt 0 ] || { fail "$file: no rows"; return; }
  ok
}

have_gnuplot=0
command -v gnuplot >/dev/null 2>&1 && have_gnuplot=1

run() {
  local name=$1; shift
  local out="$tmp/$name"
  if ! timeout 60 "$demon" "$scenarios/$name.lua" smoke "$@" "$out" >"$tmp/$name.out" 2>"$tmp/$name.err"; then
    fail "$name smoke: exit status $?"; sed 's/^/    /' "$tmp/$name.err"; return 1
  fi
  ok
  if grep -q 'gnuplot failed' "$tmp/$name.err"; then fail "$name: gnuplot failed"; sed 's/^/    /' "$tmp/$name.err"; fi
  [ -s "$out/$name.gp" ] && ok || fail "$name: no $name.gp"
  return 0
}

if run eggers; then
  for f in eggers_flux eggers_pdf eggers_fits eggers_pitchfork; do check_data "$tmp/eggers/$f.dat"; done
  if [ $have_gnuplot = 1 ]; then
    for f in eggers_flux eggers_bifurcation; do [ -s "$tmp/eggers/$f.png" ] && ok || fail "no $f.png"; done
  fi
  # one line per v0 in the fits, each with a finite B
  awk '!/^#/ && NF { n++; if ($2 != $2 + 0) bad = 1 } END { exit !(n == 2 && !bad) }' "$tmp/eggers/eggers_fits.dat" \
    && ok || fail "eggers_fits.dat: expected two v0 with a fitted B"
fi

if run compartments; then
  for f in compartments_stages compartments_series; do check_data "$tmp/compartments/$f.dat"; done
  [ $have_gnuplot = 1 ] && { [ -s "$tmp/compartments/compartments.png" ] && ok || fail "no compartments.png"; }
  # the fullest compartment holds between 1/k and all of the grains
  awk '!/^#/ && NF { if ($4 < 0.2 - 1e-9 || $4 > 1 + 1e-9) bad = 1 } END { exit bad }' \
    "$tmp/compartments/compartments_stages.dat" && ok || fail "compartments: a max fraction outside [1/k, 1]"
fi

if run bidisperse; then
  for f in bidisperse_runs bidisperse_summary bidisperse_series; do check_data "$tmp/bidisperse/$f.dat"; done
  [ $have_gnuplot = 1 ] && { [ -s "$tmp/bidisperse/bidisperse.png" ] && ok || fail "no bidisperse.png"; }
fi

if run shaken; then
  for f in shaken_fits shaken_flux; do check_data "$tmp/shaken/$f.dat"; done
  [ $have_gnuplot = 1 ] && { [ -s "$tmp/shaken/shaken.png" ] && ok || fail "no shaken.png"; }
  # the saw-tooth floor's speed as its force sees it is its v0, exactly
  # (floor 1, v_eff in column 5 equal to U in column 2, to the file's 6 digits)
  awk '!/^#/ && NF && $1 == 1 { n++; if ($5 - $2 > 1e-5 * $2 || $2 - $5 > 1e-5 * $2) bad = 1 } END { exit !(n == 2 && !bad) }' \
    "$tmp/shaken/shaken_fits.dat" && ok || fail "shaken_fits.dat: the saw-tooth's v_eff is not its v0"
  # the sine plate's is below its peak speed U (every hit pushes, at u <= U)
  awk '!/^#/ && NF && $1 == 0 { n++; if (!($5 > 0 && $5 < $2)) bad = 1 } END { exit !(n == 2 && !bad) }' \
    "$tmp/shaken/shaken_fits.dat" && ok || fail "shaken_fits.dat: the sine's v_eff is not in (0, U)"
fi

# the ring variant of the compartments
if timeout 60 "$demon" "$scenarios/compartments.lua" smoke ring "$tmp/ring" >"$tmp/ring.out" 2>&1 \
   && grep -q '^# layout = ring' "$tmp/ring/compartments_stages.dat"; then ok
else fail "compartments smoke ring"; sed 's/^/    /' "$tmp/ring.out"; fi

# a word it does not know is an error that says what it expected
if "$demon" "$scenarios/eggers.lua" --fast "$tmp/x" >"$tmp/bad.out" 2>&1; then fail "eggers --fast should fail"
elif grep -q "unknown argument '--fast'" "$tmp/bad.out"; then ok
else fail "eggers --fast: unexpected message"; sed 's/^/    /' "$tmp/bad.out"; fi

# running again into the same folder says that it replaces files
DEMON_NO_GNUPLOT=1 "$demon" "$scenarios/bidisperse.lua" smoke "$tmp/bidisperse" >/dev/null 2>"$tmp/again.err"
grep -q "exists" "$tmp/again.err" && ok || fail "no note when the folder exists"

finish gravity_scenarios
