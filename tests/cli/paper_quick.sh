# SPDX-License-Identifier: GPL-3.0-or-later
# paper_quick.sh — every figure script of scenarios/paper/ (theory.lua too), the flux
# function, point.lua and scenarios/cascade.lua run and write their files,
# well formed: every .dat has a `#` header with the demon version and a
# last comment line naming as many columns as every data row has; the
# gnuplot scripts render when gnuplot is installed.
# By default the scripts run in their `smoke` mode (seconds each, the
# same outputs from tiny systems); DEMON_PAPER_MODE=quick runs the quick
# mode instead (about 3 minutes on 2 cores).
# Usage: bash paper_quick.sh path/to/demon
source "$(dirname "${BASH_SOURCE[0]}")/cli_lib.bash"
mode=${DEMON_PAPER_MODE:-smoke}
have_gnuplot=0
command -v gnuplot >/dev/null && have_gnuplot=1

# well_formed FILE: a header with "# demon = ", column names, rows that match.
well_formed() {
  awk '
    /^#/ { if ($0 ~ /^# demon = /) version = 1; if ($0 !~ / = /) { n = NF - 1 }; next }
    NF == 0 { next }
    { rows++; if (NF != n) { bad = 1; exit } }
    END { exit !(version && n > 0 && rows > 0 && !bad) }' "$1"
}

check_dir() {     # check_dir NAME DIR FILE...: every FILE exists in DIR, .dat well formed, .png when gnuplot
  local name=$1 dir=$2
  shift 2
  for f in "$@"; do
    case $f in
      *.png) [ $have_gnuplot -eq 0 ] && continue ;;
    esac
    if [ ! -s "$dir/$f" ]; then fail "$name: $f missing"; continue; fi
    case $f in
      *.dat) well_formed "$dir/$f" && ok || fail "$name: $f is not well formed" ;;
      *) ok ;;
    esac
  done
}

runs=$tmp/runs
start=$(date +%s)
for fig in fig1 fig2 fig3 fig4 fig5 fig6 fig7 fig8 flux theory isolated; do
  out=$tmp/$fig
  shared=()                            # the scripts that read point.lua's runs share them
  case $fig in fig2|fig3|fig4|flux|theory) shared=(runs="$runs") ;; esac
  if timeout 600 "$demon" "$src/scenarios/paper/$fig.lua" "$mode" "$out" "${shared[@]}" >"$tmp/$fig.log" 2>&1; then
    ok
  else
    fail "$fig.lua $mode: exit status $?"
    tail -20 "$tmp/$fig.log"
    continue
  fi
  # gnuplot's errors name a line of the script; its warnings are fine
  # (one log per gnuplot script: fig8.log, fig8b.log)
  cat "$out"/*.log 2>/dev/null | grep -vi "warning" | grep -qi "error\|line [0-9]*:" &&
    { fail "$fig: gnuplot complained"; cat "$out"/*.log; }
  # every file the script says it wrote
  files=$(sed -n "s/^# $fig ($mode): [0-9]* s; files in [^:]*: //p" "$tmp/$fig.log")
  [ -n "$files" ] && ok || fail "$fig: no closing line naming its files"
  # shellcheck disable=SC2086
  check_dir "$fig" "$out" $files
done
# the series of fig3 and the snapshots of fig5 in particular
ls "$tmp"/fig3/fig3a_N=*.dat >/dev/null 2>&1 && ok || fail "fig3: no series"
ls "$tmp"/fig5/*.xyz >/dev/null 2>&1 && ok || fail "fig5: no XYZ frames"
head -2 "$(ls "$tmp"/fig5/*.xyz | head -1)" | tail -1 | grep -q '^Lattice="' && ok || fail "fig5: XYZ comment line"

# the sweep's worker alone
"$demon" "$src/scenarios/paper/point.lua" N=40 ratio=3 cpp=50 warm=5 out="$tmp/point.dat" >/dev/null 2>&1 && ok ||
  fail "point.lua"
well_formed "$tmp/point.dat" && ok || fail "point.lua: result not well formed"
[ "$(grep -vc '^#' "$tmp/point.dat")" -eq 41 ] && ok || fail "point.lua: 41 rows (n = 0..40)"
# its side file of joint tallies: well formed, named in the main header,
# and adding up to the main file's columns (times to the %.10g they are
# printed with, departures exactly)
well_formed "$tmp/point.joint" && ok || fail "point.lua: joint tallies not well formed"
cat >"$tmp/joint.lua" <<'EOF'
local paper, columns = require "demon.paper", require "demon.columns"
local main, joint = columns.read(arg[1]), paper.point_joint(arg[1])
local function sum(t) local s = 0 for _, v in ipairs(t) do s = s + v end return s end
local m, j = main.columns, joint.columns
assert(joint.params.N_heavy + joint.params.N_light == main.params.N, "N")
assert(math.abs(sum(j.time) - sum(m.time)) <= 1e-9 * sum(m.time), "time")
assert(sum(j.out_left_1) == sum(m.out_left_heavy) and sum(j.out_left_2) == sum(m.out_left_light), "left")
assert(sum(j.out_right_1) == sum(m.out_right_heavy) and sum(j.out_right_2) == sum(m.out_right_light), "right")
EOF
"$demon" "$tmp/joint.lua" "$tmp/point.dat" && ok || fail "point.lua: joint tallies do not add up to the main file's"

# the cascade, short
"$demon" "$src/scenarios/cascade.lua" quick N=120 stages=2 warm=20 length=40 out="$tmp/cascade" >"$tmp/cascade.log" 2>&1 &&
  ok || { fail "cascade.lua"; cat "$tmp/cascade.log"; }
well_formed "$tmp/cascade/cascade.dat" && [ "$(grep -vc '^#' "$tmp/cascade/cascade.dat")" -eq 2 ] && ok ||
  fail "cascade.dat: 2 stages"
grep -q "^# stage" "$tmp/cascade.log" && ok || fail "cascade prints its table"

finish "paper ($mode, in $(( $(date +%s) - start )) s)"
